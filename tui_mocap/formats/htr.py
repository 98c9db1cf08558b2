"""Motion Analysis HTR (Hierarchical Translation-Rotation).

Sections in square brackets: ``[Header]`` (FileType, DataType, FileVersion, NumSegments,
NumFrames, DataFrameRate, EulerRotationOrder, CalibrationUnits, RotationUnits,
GlobalAxisofGravity, BoneLengthAxis, ScaleFactor), ``[SegmentNames&Hierarchy]`` (child and
parent, ``GLOBAL`` for a root), ``[BasePosition]`` (segment, Tx Ty Tz Rx Ry Rz, bone length),
then one ``[segment]`` block per segment with rows ``frame Tx Ty Tz Rx Ry Rz SF`` and
``[EndOfFile]``. ``#`` starts a comment anywhere on a line.

Composition, as we read the format: a segment's local translation is the base translation
plus the frame's (HTR adds translations rather than composing them), its local rotation is
the base rotation followed by the frame's, R = R(base)·R(frame), each built from Rx Ry Rz in
``EulerRotationOrder`` with the BVH convention (``ZYX`` means Rz·Ry·Rx); lengths are
multiplied by ScaleFactor. A leaf segment's bone (BoneLength·SF along BoneLengthAxis) is
drawn as an End Site.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import HtrError
from ..motion import Motion
from ..rotations import euler_to_matrix, matrix_to_euler_continuous
from ..skeleton import EndSite, Joint, Skeleton
from .text import (
    MAX_FRAME_TIME, MAX_ROW_CHARS, MIN_FRAME_TIME, describe_bad_number, floats_or_none, is_frame_time, is_number,
    overlong_line_message, read_text, tokens_with_columns, whole_number, whole_number_expected,
)

_ORDERS = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}
_REQUIRED = ("NumSegments", "NumFrames", "DataFrameRate", "EulerRotationOrder", "RotationUnits", "BoneLengthAxis")


@dataclass
class _Line:
    number: int
    tokens: list[tuple[str, int]]


@dataclass
class _Sections:
    header: list[_Line] = field(default_factory=list)
    hierarchy: list[_Line] = field(default_factory=list)
    base: list[_Line] = field(default_factory=list)
    segments: dict[str, tuple[_Line, list[_Line]]] = field(default_factory=dict)  # name -> (title line, rows)


class _Source:
    def __init__(self, path: str | Path, text: str) -> None:
        self.path = path
        self.line_count = max(len(text.rstrip("\n").split("\n")), 1)
        self.lines = []
        for number, line in enumerate(text.split("\n"), start=1):
            if len(line) > MAX_ROW_CHARS:  # before splitting: a megabyte row would be a million tokens
                raise self.error(number, MAX_ROW_CHARS + 1, overlong_line_message(len(line), MAX_ROW_CHARS),
                                 expected=f"a line of at most {MAX_ROW_CHARS:,} characters")
            tokens = tokens_with_columns(line.split("#", 1)[0])
            if tokens:
                self.lines.append(_Line(number, tokens))

    def error(self, line: int, column: int, message: str, found: str | None = None, expected: str | None = None) -> HtrError:
        return HtrError(self.path, line, column, message, found=found, expected=expected)


def _split_sections(src: _Source) -> _Sections:
    sections = _Sections()
    current: list[_Line] | None = None
    ended = False
    for line in src.lines:
        text, column = line.tokens[0]
        if text.startswith("["):
            title = " ".join(t for t, _ in line.tokens)
            if not title.endswith("]"):
                raise src.error(line.number, column, "section title without ']'", found=title, expected="[Section]")
            name = title[1:-1].strip()
            key = name.lower()
            if key == "header":
                current = sections.header
            elif key == "segmentnames&hierarchy":
                current = sections.hierarchy
            elif key == "baseposition":
                current = sections.base
            elif key == "endoffile":
                ended = True
                current = None
            else:
                if name in sections.segments:
                    raise src.error(line.number, column, f"segment block [{name}] appears twice", found=title, expected="one block per segment")
                rows: list[_Line] = []
                sections.segments[name] = (line, rows)
                current = rows
            continue
        if current is None:
            where = "after [EndOfFile]" if ended else "before [Header]"
            raise src.error(line.number, column, f"data {where}", found=text, expected="a [Section] title")
        current.append(line)
    if not sections.header:
        raise src.error(1, 1, "no [Header] section", expected="[Header]")
    return sections


def _header(src: _Sections, source: _Source) -> dict[str, tuple[str, _Line]]:
    values: dict[str, tuple[str, _Line]] = {}
    for line in src.header:
        key = line.tokens[0][0]
        if len(line.tokens) < 2:
            raise source.error(line.number, line.tokens[0][1], f"header field {key} has no value", found=key, expected=f"{key} VALUE")
        values[key.lower()] = (line.tokens[1][0], line)
    for key in _REQUIRED:
        if key.lower() not in values:
            raise source.error(src.header[0].number, 1, f"the header has no {key}", expected=key)
    return values


def _whole(header: dict[str, tuple[str, _Line]], key: str, source: _Source) -> int:
    text, line = header[key.lower()]
    value = whole_number(text)
    if value is None:
        raise source.error(line.number, line.tokens[1][1], f"expected a whole number for {key}", found=text, expected=whole_number_expected())
    return value


def _numbers(line: _Line, start: int, count: int, what: str, source: _Source) -> list[float]:
    if len(line.tokens) != start + count:
        column = line.tokens[start + count][1] if len(line.tokens) > start + count else line.tokens[-1][1]
        raise source.error(line.number, column, f"expected {count} numbers for {what}", found=f"{len(line.tokens) - start} values", expected=f"{count} values")
    values = []
    for text, column in line.tokens[start:]:
        if not is_number(text):
            raise source.error(line.number, column, f"{describe_bad_number(text)}, expected a number for {what}", found=text, expected="a number")
        values.append(float(text))
    return values


def parse_htr(text: str, path: str | Path = "<string>") -> Motion:
    """Parse HTR text into the common model (see the module notes for the composition)."""
    source = _Source(path, text)
    sections = _split_sections(source)
    header = _header(sections, source)
    segment_count = _whole(header, "NumSegments", source)
    frame_count = _whole(header, "NumFrames", source)
    rate_text, rate_line = header["dataframerate"]
    rate = float(rate_text) if is_number(rate_text) else 0.0
    if not (rate > 0 and is_frame_time(1.0 / rate)):
        raise source.error(rate_line.number, rate_line.tokens[1][1], "expected a positive frame rate", found=rate_text,
                           expected=f"frames per second from {1 / MAX_FRAME_TIME:.3g} to {1 / MIN_FRAME_TIME:g}")
    order_text, order_line = header["eulerrotationorder"]
    order = order_text.upper()
    if order not in _ORDERS:
        raise source.error(order_line.number, order_line.tokens[1][1], "unknown Euler rotation order", found=order_text, expected=", ".join(sorted(_ORDERS)))
    units_text, units_line = header["rotationunits"]
    if units_text.lower() not in ("degrees", "radians"):
        raise source.error(units_line.number, units_line.tokens[1][1], "unknown rotation unit", found=units_text, expected="Degrees or Radians")
    to_degrees = np.degrees if units_text.lower() == "radians" else (lambda a: a)
    axis_text, axis_line = header["bonelengthaxis"]
    if axis_text.upper() not in ("X", "Y", "Z"):
        raise source.error(axis_line.number, axis_line.tokens[1][1], "expected the bone length axis", found=axis_text, expected="X, Y or Z")
    scale = 1.0
    if "scalefactor" in header:
        scale_text, scale_line = header["scalefactor"]
        if not is_number(scale_text):
            raise source.error(scale_line.number, scale_line.tokens[1][1], "expected a number for ScaleFactor", found=scale_text, expected="a number")
        scale = float(scale_text)

    # Hierarchy: order segments parents first, whatever order the file lists them in.
    parent_of: dict[str, str] = {}
    listed: list[str] = []
    for line in sections.hierarchy:
        if len(line.tokens) != 2:
            raise source.error(line.number, line.tokens[0][1], "expected a child and its parent", found=" ".join(t for t, _ in line.tokens), expected="CHILD PARENT")
        (child, child_column), (parent, _) = line.tokens
        if child in parent_of:
            raise source.error(line.number, child_column, f"segment {child!r} is listed twice", found=child, expected="each segment once")
        parent_of[child] = parent
        listed.append(child)
    for line in sections.hierarchy:
        (child, _), (parent, column) = line.tokens
        if parent != "GLOBAL" and parent not in parent_of:
            raise source.error(line.number, column, "unknown parent segment", found=parent, expected="GLOBAL or a listed segment")
    if len(listed) != segment_count:
        _, count_line = header["numsegments"]
        raise source.error(count_line.number, count_line.tokens[1][1], f"NumSegments says {segment_count} but the hierarchy lists {len(listed)}",
                           found=str(segment_count), expected=str(len(listed)))
    order_of = _parents_first(listed, parent_of)
    if order_of is None:
        first = sections.hierarchy[0]
        raise source.error(first.number, 1, "the hierarchy has a cycle (a segment is its own ancestor)", expected="a tree below GLOBAL")

    if not sections.base:
        raise source.error(source.line_count, 1, "no [BasePosition] section", expected="[BasePosition]")
    base: dict[str, list[float]] = {}
    for line in sections.base:
        name, column = line.tokens[0]
        if name not in parent_of:
            raise source.error(line.number, column, "base position of an unknown segment", found=name, expected="a segment from the hierarchy")
        base[name] = _numbers(line, 1, 7, f"the base position of {name}", source)
    for name in listed:
        if name not in base:
            raise source.error(sections.base[0].number, 1, f"no base position for segment {name!r}", expected=f"a [BasePosition] line for {name}")

    frames: dict[str, np.ndarray] = {}
    for name in listed:
        if name not in sections.segments:
            raise source.error(source.line_count, 1, f"no motion block for segment {name!r}", expected=f"[{name}]")
        title, rows = sections.segments[name]
        frames[name] = _frame_block(title, rows, frame_count, name, source)
    for name, (title, _) in sections.segments.items():
        if name not in parent_of:
            raise source.error(title.number, title.tokens[0][1], "motion block of an unknown segment", found=f"[{name}]", expected="a segment from the hierarchy")

    return _to_motion(order_of, parent_of, base, frames, order, to_degrees, "XYZ".index(axis_text.upper()), scale, rate, Path(path))


def _parents_first(listed: list[str], parent_of: dict[str, str]) -> list[str] | None:
    children: dict[str, list[str]] = {}
    for name in listed:
        children.setdefault(parent_of[name], []).append(name)
    order: list[str] = []
    stack = list(reversed(children.get("GLOBAL", [])))
    while stack:
        name = stack.pop()
        order.append(name)
        stack.extend(reversed(children.get(name, [])))
    return order if len(order) == len(listed) else None


def _frame_block(title: _Line, rows: list[_Line], frame_count: int, name: str, source: _Source) -> np.ndarray:
    if len(rows) != frame_count:
        raise source.error(title.number, title.tokens[0][1], f"segment {name!r} has {len(rows)} frames but NumFrames is {frame_count}",
                           found=f"{len(rows)} rows", expected=f"{frame_count} rows")
    block = "\n".join(" ".join(t for t, _ in row.tokens) for row in rows)
    values = floats_or_none(block)
    if values is None or values.size != frame_count * 8:
        for row in rows:
            _numbers(row, 0, 8, f"a frame of {name} (Fr Tx Ty Tz Rx Ry Rz SF)", source)
        raise source.error(title.number, title.tokens[0][1], f"the frames of segment {name!r} could not be read", expected="numbers")
    return values.reshape(frame_count, 8) if frame_count else np.zeros((0, 8))


def _to_motion(order_of: list[str], parent_of: dict[str, str], base: dict[str, list[float]], frames: dict[str, np.ndarray],
               order: str, to_degrees, length_axis: int, scale: float, rate: float, path: Path) -> Motion:
    index = {name: n for n, name in enumerate(order_of)}
    frame_count = next(iter(frames.values())).shape[0] if frames else 0
    joints: list[Joint] = []
    end_sites: list[EndSite] = []
    columns: list[np.ndarray] = []
    warnings: list[str] = []
    rotation_channels = tuple(f"{axis}rotation" for axis in order)
    xyz_to_order = ["XYZ".index(axis) for axis in order]
    turned = _with_base_rotations(order_of, base, frames, order, to_degrees, xyz_to_order)
    for name in order_of:
        base_values = np.array(base[name])
        block = frames[name]
        base_translation = base_values[:3] * scale
        translation = base_translation + block[:, 1:4] * scale
        is_root = parent_of[name] == "GLOBAL"
        moves = is_root or bool(np.any(block[:, 1:4]))
        angles = turned[name] if name in turned else to_degrees(block[:, 4:7])[:, xyz_to_order]
        channels = (("Xposition", "Yposition", "Zposition") if moves else ()) + rotation_channels
        joints.append(Joint(name, -1 if is_root else index[parent_of[name]], base_translation, channels))
        if moves:
            columns.extend(translation.T)
        columns.extend(angles.T)
    parents = set(parent_of.values())
    for name in order_of:
        if name not in parents:
            length = base[name][6] * scale
            bone_scale = frames[name][:, 7] if frame_count else np.ones(1)
            tip = np.zeros(3)
            tip[length_axis] = length * float(bone_scale[0])
            end_sites.append(EndSite(index[name], tip))
            if np.ptp(bone_scale) > 1e-9:
                warnings.append(f"segment {name!r}: its bone scale factor changes over time; its End Site uses the first frame's")
    values = np.stack(columns, axis=1) if columns else np.zeros((frame_count, 0))
    return Motion(Skeleton(joints, end_sites), values, 1.0 / rate, warnings, path, "htr")


def _with_base_rotations(order_of: list[str], base: dict[str, list[float]], frames: dict[str, np.ndarray], order: str,
                         to_degrees, xyz_to_order: list[int]) -> dict[str, np.ndarray]:
    """Angles of R(base)·R(frame) for every segment with a base rotation, all segments in one numpy pass."""
    turned = [name for name in order_of if np.any(to_degrees(np.array(base[name][3:6])))]
    if not turned:
        return {}
    base_angles = np.stack([to_degrees(np.array(base[name][3:6]))[xyz_to_order] for name in turned])  # (S, 3)
    frame_angles = np.stack([to_degrees(frames[name][:, 4:7])[:, xyz_to_order] for name in turned], axis=1)  # (F, S, 3)
    local = euler_to_matrix(base_angles, order) @ euler_to_matrix(frame_angles, order)
    angles = matrix_to_euler_continuous(local, order)
    return {name: angles[:, slot] for slot, name in enumerate(turned)}


def read_htr(path: str | Path) -> Motion:
    path = Path(path)
    text = read_text(path, HtrError)
    return parse_htr(text, path)
