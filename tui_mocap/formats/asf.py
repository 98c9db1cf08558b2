"""Acclaim Skeleton File (ASF): reader and writer of the skeleton half of ASF/AMC.

Follows the Acclaim ASF definition v1.10 (M. Schafer): ``#`` starts a comment, commas and
parentheses count as white space, keywords start with ``:``; ``:bonedata`` holds
``begin``/``end`` blocks, ``:hierarchy`` lines name a parent and then its children.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import AsfError
from ..motion import Motion
from .acclaim import AcclaimConversionError, acclaim_to_motion, motion_to_acclaim
from ..atomic import atomic_write_text
from .acclaim_model import BONE_DOFS, ROOT_NAME, ROOT_TOKENS, AsfBone, AsfSkeleton
from .text import MAX_LINE_CHARS, describe_bad_number, is_number, overlong_line_message, read_text, tokens_with_columns, whole_number

_SEPARATORS = str.maketrans({",": " ", "(": " ", ")": " "})
_AXIS_ORDERS = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}
_IGNORED_BONE_FIELDS = {"bodymass", "cofmass"}


@dataclass
class _Line:
    number: int  # 1-based
    tokens: list[tuple[str, int]]  # (text, 1-based column)

    @property
    def keyword(self) -> str:
        return self.tokens[0][0].lower()


class _Reader:
    """Meaningful lines of an ASF file (comments and blank lines dropped), with located errors."""

    def __init__(self, path: str | Path, text: str) -> None:
        self.path = path
        self.lines: list[_Line] = []
        self.raw = text.split("\n")
        for number, line in enumerate(self.raw, start=1):
            if len(line) > MAX_LINE_CHARS:  # before splitting (a hierarchy line of many children stays far below)
                raise self.error(number, MAX_LINE_CHARS + 1, overlong_line_message(len(line)),
                                 expected=f"a line of at most {MAX_LINE_CHARS:,} characters")
            code = line.split("#", 1)[0].translate(_SEPARATORS)
            tokens = tokens_with_columns(code)
            if tokens:
                self.lines.append(_Line(number, tokens))
        self.position = 0

    def error(self, line: int, column: int, message: str, found: str | None = None, expected: str | None = None) -> AsfError:
        return AsfError(self.path, line, column, message, found=found, expected=expected)

    def peek(self) -> _Line | None:
        return self.lines[self.position] if self.position < len(self.lines) else None

    def take(self) -> _Line | None:
        line = self.peek()
        if line is not None:
            self.position += 1
        return line

    def end_line(self) -> int:
        return len(self.raw)

    def numbers(self, line: _Line, start: int, count: int, what: str) -> np.ndarray:
        values = []
        for index in range(start, start + count):
            if index >= len(line.tokens):
                last_text, last_column = line.tokens[-1]
                raise self.error(line.number, last_column + len(last_text), f"expected {count} numbers for {what}", expected=f"{count} numbers")
            text, column = line.tokens[index]
            if not is_number(text):
                raise self.error(line.number, column, f"{describe_bad_number(text)}, expected a number for {what}", found=text, expected="a number")
            values.append(float(text))
        return np.array(values)

    def no_more(self, line: _Line, used: int, what: str) -> None:
        if len(line.tokens) > used:
            text, column = line.tokens[used]
            raise self.error(line.number, column, f"unexpected value after {what}", found=text, expected="end of line")


def _is_keyword(line: _Line) -> bool:
    return line.tokens[0][0].startswith(":")


def _parse_units(src: _Reader, skeleton: AsfSkeleton, warnings: list[str]) -> None:
    while (line := src.peek()) is not None and not _is_keyword(line):
        src.take()
        key = line.keyword
        if key in ("mass", "length"):
            value = float(src.numbers(line, 1, 1, f"the {key} unit")[0])
            if key == "mass":
                skeleton.mass_unit = value
            else:
                skeleton.length_unit = value
        elif key == "angle":
            if len(line.tokens) < 2 or line.tokens[1][0].lower() not in ("deg", "rad"):
                found = line.tokens[1][0] if len(line.tokens) > 1 else None
                column = line.tokens[1][1] if len(line.tokens) > 1 else line.tokens[0][1] + 5
                raise src.error(line.number, column, "expected the angle unit", found=found, expected="deg or rad")
            skeleton.angle_unit = line.tokens[1][0].lower()
        else:
            warnings.append(f"line {line.number}: unknown unit {line.tokens[0][0]!r} ignored")


def _parse_root(src: _Reader, skeleton: AsfSkeleton) -> None:
    while (line := src.peek()) is not None and not _is_keyword(line):
        src.take()
        key = line.keyword
        if key == "order":
            tokens = tuple(text.upper() for text, _ in line.tokens[1:])
            for (text, column), upper in zip(line.tokens[1:], tokens):
                if upper not in ROOT_TOKENS:
                    raise src.error(line.number, column, "unknown root channel", found=text, expected=" ".join(ROOT_TOKENS))
            if len(set(tokens)) != len(tokens):
                raise src.error(line.number, line.tokens[0][1], "a root channel is listed twice", found=" ".join(tokens), expected="distinct channels")
            skeleton.root_order = tokens
        elif key == "axis":
            skeleton.root_axis = _axis_order(src, line, 1)
            src.no_more(line, 2, "the root axis order")
        elif key == "position":
            skeleton.root_position = src.numbers(line, 1, 3, "the root position")
            src.no_more(line, 4, "the root position")
        elif key == "orientation":
            skeleton.root_orientation = src.numbers(line, 1, 3, "the root orientation")
            src.no_more(line, 4, "the root orientation")
        else:
            text, column = line.tokens[0]
            raise src.error(line.number, column, "unknown :root field", found=text, expected="order, axis, position or orientation")


def _axis_order(src: _Reader, line: _Line, index: int) -> str:
    if index >= len(line.tokens):
        text, column = line.tokens[-1]
        raise src.error(line.number, column + len(text) + 1, "expected an axis order", expected="XYZ, XZY, YXZ, YZX, ZXY or ZYX")
    text, column = line.tokens[index]
    if text.upper() not in _AXIS_ORDERS:
        raise src.error(line.number, column, "expected an axis order", found=text, expected="XYZ, XZY, YXZ, YZX, ZXY or ZYX")
    return text.upper()


def _parse_bone(src: _Reader, begin: _Line, warnings: list[str]) -> AsfBone:
    fields: dict[str, object] = {}
    limits: list[tuple[float, float]] = []
    limits_line: _Line | None = None
    while True:
        line = src.take()
        if line is None:
            raise src.error(begin.number, begin.tokens[0][1], "bone block is not closed", found="begin", expected="end")
        key = line.keyword
        if key == "end":
            break
        if _is_keyword(line) or key == "begin":
            raise src.error(line.number, line.tokens[0][1], "bone block is not closed", found=line.tokens[0][0], expected="end")
        if key == "id":
            fields["id"] = line.tokens[1][0] if len(line.tokens) > 1 else None
        elif key == "name":
            if len(line.tokens) < 2:
                raise src.error(line.number, line.tokens[0][1] + 4, "expected a bone name", expected="a name")
            fields["name"] = line.tokens[1][0]
            src.no_more(line, 2, "the bone name (names cannot contain spaces)")
        elif key == "direction":
            fields["direction"] = src.numbers(line, 1, 3, "the bone direction")
            src.no_more(line, 4, "the bone direction")
        elif key == "length":
            fields["length"] = float(src.numbers(line, 1, 1, "the bone length")[0])
            src.no_more(line, 2, "the bone length")
        elif key == "axis":
            fields["axis"] = src.numbers(line, 1, 3, "the bone axis")
            fields["axis_order"] = _axis_order(src, line, 4)
            src.no_more(line, 5, "the axis order")
        elif key == "dof":
            dof = []
            for text, column in line.tokens[1:]:
                if text.lower() not in BONE_DOFS:
                    raise src.error(line.number, column, "unknown degree of freedom", found=text, expected=" ".join(BONE_DOFS))
                dof.append(text.lower())
            if len(set(dof)) != len(dof):
                raise src.error(line.number, line.tokens[0][1], "a degree of freedom is listed twice", found=" ".join(dof), expected="distinct dofs")
            fields["dof"] = tuple(dof)
        elif key == "limits":
            limits_line = line
            limits.extend(_limit_pairs(src, line, 1))
            # Continuation lines carry only numbers (or inf) until the next field.
            while (more := src.peek()) is not None and _is_limit_value(more.tokens[0][0]):
                src.take()
                limits.extend(_limit_pairs(src, more, 0))
        elif key in _IGNORED_BONE_FIELDS:
            continue
        else:
            warnings.append(f"line {line.number}: unknown bone field {line.tokens[0][0]!r} ignored")
    where = (begin.number, begin.tokens[0][1])
    for required in ("name", "direction", "length"):
        if required not in fields:
            raise src.error(*where, f"bone block has no {required}", expected=f"a '{required}' line before 'end'")
    dof = fields.get("dof", ())
    if limits_line is not None and len(limits) != len(dof):
        raise src.error(limits_line.number, limits_line.tokens[0][1], f"{len(limits)} limits for {len(dof)} degrees of freedom", found=f"{len(limits)} limits", expected=f"{len(dof)} (min max) pairs")
    direction = np.asarray(fields["direction"], dtype=np.float64)
    norm = float(np.linalg.norm(direction))
    length = float(fields["length"])
    if norm < 1e-12 and length > 0:
        raise src.error(*where, f"bone {fields['name']!r} has length {length:g} but a zero direction", expected="a non-zero direction")
    bone_id = fields.get("id")
    return AsfBone(
        name=str(fields["name"]),
        direction=direction / norm if norm >= 1e-12 else direction,
        length=length,
        axis=np.asarray(fields.get("axis", np.zeros(3)), dtype=np.float64),
        axis_order=str(fields.get("axis_order", "XYZ")),
        dof=tuple(dof),
        limits=limits,
        bone_id=whole_number(bone_id) if isinstance(bone_id, str) else None,
        line=begin.number,
    )


def _is_limit_value(text: str) -> bool:
    return is_number(text) or text.lower().lstrip("+-") == "inf"


def _limit_pairs(src: _Reader, line: _Line, start: int) -> list[tuple[float, float]]:
    values = []
    for text, column in line.tokens[start:]:
        if not _is_limit_value(text):
            raise src.error(line.number, column, "expected a limit value", found=text, expected="a number or inf")
        values.append(float(text))
    if len(values) % 2:
        raise src.error(line.number, line.tokens[-1][1], "limits come in (min max) pairs", found=line.tokens[-1][0], expected="a max value")
    return [(values[i], values[i + 1]) for i in range(0, len(values), 2)]


def _parse_hierarchy(src: _Reader, keyword: _Line, names: set[str]) -> dict[str, list[str]]:
    children: dict[str, list[str]] = {}
    parent_of: dict[str, str] = {}
    opened = False
    while (line := src.peek()) is not None and not _is_keyword(line):
        src.take()
        if line.keyword == "begin" and len(line.tokens) == 1:
            opened = True
            continue
        if line.keyword == "end" and len(line.tokens) == 1:
            break
        (parent, parent_column), *kids = line.tokens
        if parent != ROOT_NAME and parent not in names:
            raise src.error(line.number, parent_column, "unknown bone in :hierarchy", found=parent, expected="root or a bone from :bonedata")
        for child, column in kids:
            if child not in names:
                raise src.error(line.number, column, "unknown bone in :hierarchy", found=child, expected="a bone from :bonedata")
            if child in parent_of:
                raise src.error(line.number, column, f"bone {child!r} already has parent {parent_of[child]!r}", found=child, expected="each bone listed once as a child")
            parent_of[child] = parent
            children.setdefault(parent, []).append(child)
    if not opened:
        raise src.error(keyword.number, keyword.tokens[0][1], ":hierarchy has no 'begin'", expected="begin")
    return children


def parse_asf(text: str, path: str | Path = "<string>", warnings: list[str] | None = None) -> AsfSkeleton:
    """Parse ASF text; raise :class:`AsfError` at the first problem."""
    warnings = [] if warnings is None else warnings
    src = _Reader(path, text)
    skeleton = AsfSkeleton(bones=[], children={})
    seen_sections: set[str] = set()
    hierarchy_line: _Line | None = None
    bone_names: set[str] = set()
    if src.peek() is None:
        raise src.error(1, 1, "empty file, expected ASF keywords", expected=":version, :name, :root, :bonedata, :hierarchy")
    while (line := src.take()) is not None:
        keyword = line.keyword
        if not _is_keyword(line):
            raise src.error(line.number, line.tokens[0][1], "expected a keyword", found=line.tokens[0][0], expected="a line starting with ':'")
        seen_sections.add(keyword)
        if keyword == ":version":
            skeleton.version = line.tokens[1][0] if len(line.tokens) > 1 else ""
        elif keyword == ":name":
            skeleton.name = " ".join(t for t, _ in line.tokens[1:])
        elif keyword == ":units":
            _parse_units(src, skeleton, warnings)
        elif keyword == ":documentation":
            notes = []
            while (more := src.peek()) is not None and not _is_keyword(more):
                src.take()
                notes.append(src.raw[more.number - 1].strip())
            skeleton.documentation = "\n".join(notes)
        elif keyword == ":root":
            _parse_root(src, skeleton)
        elif keyword == ":bonedata":
            while (more := src.peek()) is not None and not _is_keyword(more):
                src.take()
                if more.keyword != "begin":
                    raise src.error(more.number, more.tokens[0][1], "expected 'begin' of a bone", found=more.tokens[0][0], expected="begin")
                bone = _parse_bone(src, more, warnings)
                if bone.name == ROOT_NAME or bone.name in bone_names:
                    raise src.error(more.number, more.tokens[0][1], f"bone name {bone.name!r} is used twice", found=bone.name, expected="a unique bone name")
                skeleton.bones.append(bone)
                bone_names.add(bone.name)
        elif keyword == ":hierarchy":
            hierarchy_line = line
            skeleton.children = _parse_hierarchy(src, line, bone_names)
        else:
            warnings.append(f"line {line.number}: unknown section {line.tokens[0][0]!r} skipped")
            while (more := src.peek()) is not None and not _is_keyword(more):
                src.take()
    if ":root" not in seen_sections:
        raise src.error(src.end_line(), 1, "no :root section", expected=":root")
    if skeleton.bones and hierarchy_line is None:
        raise src.error(src.end_line(), 1, "no :hierarchy section", expected=":hierarchy")
    placed = set(skeleton.depth_first())
    for bone in skeleton.bones:
        if bone.name not in placed:
            at = hierarchy_line.number if hierarchy_line else bone.line
            raise src.error(bone.line, 1, f"bone {bone.name!r} is not connected to the root in :hierarchy (line {at})", found=bone.name, expected="a chain of parents up to root")
    return skeleton


def read_asf_skeleton(path: str | Path, warnings: list[str] | None = None) -> AsfSkeleton:
    path = Path(path)
    text = read_text(path, AsfError, "skeleton file")
    return parse_asf(text, path, warnings)


# ---------------------------------------------------------------- writing


def _number(value: float, precision: int) -> str:
    text = f"{value:.{precision}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "", "-") else text


def format_asf(skeleton: AsfSkeleton, precision: int = 6) -> str:
    """ASF text for ``skeleton``; angles are written in degrees."""
    vec = lambda values: " ".join(_number(v, precision) for v in values)  # noqa: E731
    # Directions are unit vectors scaled by lengths, so they need more decimals than lengths.
    unit = lambda values: " ".join(_number(v, precision + 4) for v in values)  # noqa: E731
    out = [
        "# ASF file written by tui-mocap",
        f":version {skeleton.version or '1.10'}",
        f":name {skeleton.name or 'skeleton'}",
        ":units",
        f"  mass {_number(skeleton.mass_unit, precision)}",
        f"  length {_number(skeleton.length_unit, precision)}",
        "  angle deg",
        ":documentation",
    ]
    out.extend(f"  {line}" for line in (skeleton.documentation or "").splitlines() if line.strip() and not line.lstrip().startswith(":"))
    out += [
        ":root",
        "  order " + " ".join(skeleton.root_order),
        f"  axis {skeleton.root_axis}",
        f"  position {vec(skeleton.root_position)}",
        f"  orientation {vec(skeleton.root_orientation)}",
        ":bonedata",
    ]
    for number, bone in enumerate(skeleton.bones, start=1):
        out += [
            "  begin",
            f"    id {bone.bone_id if bone.bone_id is not None else number}",
            f"    name {bone.name}",
            f"    direction {unit(bone.direction)}",
            f"    length {_number(bone.length, precision)}",
            f"    axis {vec(bone.axis)} {bone.axis_order}",
        ]
        if bone.dof:
            out.append("    dof " + " ".join(bone.dof))
            if len(bone.limits) == len(bone.dof):
                pairs = [f"({_number(lo, precision)} {_number(hi, precision)})" for lo, hi in bone.limits]
                out.append("    limits " + pairs[0])
                out.extend("           " + pair for pair in pairs[1:])
        out.append("  end")
    out += [":hierarchy", "  begin"]
    for parent in [ROOT_NAME] + skeleton.depth_first():
        kids = skeleton.children.get(parent, [])
        if kids:
            out.append(f"    {parent} " + " ".join(kids))
    out.append("  end")
    return "\n".join(out) + "\n"


def read_asf(path: str | Path) -> Motion:
    """An ASF alone: its skeleton in the base pose (one frame, every value zero)."""
    path = Path(path)
    warnings: list[str] = []
    skeleton = read_asf_skeleton(path, warnings)
    motion = acclaim_to_motion(skeleton, None, warnings=warnings)
    motion.source = path
    motion.format = "asf"
    return motion


def write_asf(motion: Motion, path: str | Path, precision: int = 6) -> None:
    """Write the motion's skeleton as an ASF (the frames are not part of an ASF)."""
    path = Path(path)
    try:
        skeleton, _ = motion_to_acclaim(motion, name=path.stem)
    except AcclaimConversionError as exc:
        raise AsfError(path, 0, 0, f"cannot write ASF: {exc}") from None
    atomic_write_text(path, format_asf(skeleton, precision))
