"""BioVision Hierarchy (BVH): a tolerant reader and a faithful writer.

The reader accepts what real exporters write (tabs, CR/CRLF, ``End site``, a root
written ``JOINT``, extra data lines) and refuses the rest with a located
:class:`~tui_mocap.errors.BvhError`. The MOTION block is read a block of lines at a time
(:mod:`.bvh_motion`), so a file needs little more memory than the values it holds.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from ..atomic import atomic_write_text
from ..errors import BvhError
from ..motion import Motion
from ..skeleton import CHANNEL_NAMES, EndSite, Joint, Skeleton
from ..bounded_input import open_regular_file
from .text import (
    FRAME_TIME_RANGE, MAX_ABS_VALUE, decode, describe_bad_number, end_of_lines, is_number, parse_frame_time, whole_number,
    whole_number_expected,
)
from .fixed_point import format_rows_ascii
from . import bvh_motion
from .bvh_header import first_keyword_line, plain_hierarchy
from .bvh_motion import Block, byte_blocks, read_motion_rows, text_blocks

_TOKEN = re.compile(r"[{}]|[^\s{}]+")


@dataclass
class _Token:
    text: str
    line: int
    column: int


class _Lines:
    """The file's lines (CR, LF or CRLF), with a way to tokenise the hierarchy."""

    def __init__(self, path: str | Path, text: str, head: str) -> None:
        self.path = path
        self.text = text
        self.lines = head.split("\n")  # the hierarchy's lines

    def error(self, line: int, column: int, message: str, found: str | None = None, expected: str | None = None) -> BvhError:
        return BvhError(self.path, line, column, message, found=found, expected=expected)


def _tokens(lines: list[str], start: int, stop: int):
    for number in range(start, stop):
        for match in _TOKEN.finditer(lines[number]):
            yield _Token(match.group(), number + 1, match.start() + 1)


def _number(src: _Lines, token: _Token | None, what: str) -> float:
    if token is None:
        line, column = end_of_lines(src.lines)
        raise src.error(line, column, f"unexpected end of file, expected {what}", expected=what)
    if not is_number(token.text):
        raise src.error(token.line, token.column, f"{describe_bad_number(token.text)}, expected {what}", found=token.text, expected=what)
    return float(token.text)


def _parse_hierarchy(src: _Lines, stop: int, warnings: list[str], ends_file: bool = False) -> Skeleton:
    plain = plain_hierarchy(src.lines[:stop])  # the usual one statement a line, read fast
    return plain if plain is not None else hierarchy_from_tokens(src, stop, warnings, ends_file)


def hierarchy_from_tokens(src: _Lines, stop: int, warnings: list[str], ends_file: bool = False) -> Skeleton:
    """The hierarchy read token by token: any layout, every warning, located errors;
    ``ends_file`` when no MOTION follows, so that running out of tokens is a file cut
    short, told at its last character with what was expected."""
    tokens = _tokens(src.lines, 0, stop)

    def cut_short(what: str, expected: str, found: str | None = None) -> BvhError:
        line, column = end_of_lines(src.lines[:stop])
        return src.error(line, column, f"unexpected end of file, expected {what}", found=found, expected=expected)

    def next_token(what: str) -> _Token:
        token = next(tokens, None)
        if token is None:
            if ends_file:
                raise cut_short(what, what)
            raise src.error(stop + 1, 1, f"unexpected end of hierarchy, expected {what}", expected=what)
        return token

    first = next(tokens, None)
    if first is None:
        raise src.error(1, 1, "empty file, expected HIERARCHY", expected="HIERARCHY")
    if first.text.upper() != "HIERARCHY":
        raise src.error(first.line, first.column, "expected HIERARCHY", found=first.text, expected="HIERARCHY")

    joints: list[Joint] = []
    end_sites: list[EndSite] = []
    # Each open brace: (kind, joint index, token) with kind "joint" or "end".
    stack: list[tuple[str, int, _Token]] = []
    pending: tuple[str, int, _Token] | None = None  # a header waiting for its "{"
    token = next(tokens, None)
    if token is None:
        if ends_file:
            raise cut_short("ROOT after HIERARCHY", "ROOT")
        raise src.error(first.line + 1, 1, "no ROOT in the hierarchy", expected="ROOT")
    while token is not None:
        word = token.text
        upper = word.upper()
        if upper in ("ROOT", "JOINT"):
            keyword = token
            if pending is not None:
                raise src.error(token.line, token.column, "expected '{'", found=word, expected="{")
            if upper == "JOINT" and not stack:
                if joints:
                    warnings.append(f"line {token.line}: a second root written JOINT, read as ROOT")
                else:
                    warnings.append(f"line {token.line}: the root is written JOINT, read as ROOT")
            if upper == "ROOT" and stack:
                raise src.error(token.line, token.column, "ROOT inside another joint", found=word, expected="JOINT")
            name_parts = []
            token = next(tokens, None)
            keyword_line = keyword.line
            while token is not None and token.line == keyword_line and token.text != "{":
                name_parts.append(token)
                token = next(tokens, None)
            if not name_parts and token is None and ends_file:
                raise cut_short(f"a joint name after {keyword.text}", "a name")
            if not name_parts:
                at = token or _Token("", stop, 1)
                raise src.error(at.line, at.column, "expected a joint name", found=at.text or None, expected="a name")
            name = " ".join(part.text for part in name_parts)
            parent = stack[-1][1] if stack else -1
            if stack and stack[-1][0] == "end":
                raise src.error(name_parts[0].line, name_parts[0].column, "a joint inside an End Site", found=name, expected="}")
            joints.append(Joint(name=name, parent=parent, offset=np.zeros(3), channels=()))
            pending = ("joint", len(joints) - 1, name_parts[0])
            continue
        if upper == "END":
            site_word = next_token("Site")
            if site_word.text.lower() != "site":
                raise src.error(site_word.line, site_word.column, "expected 'Site' after 'End'", found=site_word.text, expected="Site")
            if not stack or stack[-1][0] == "end":
                raise src.error(token.line, token.column, "End Site outside a joint", found="End Site", expected="JOINT or }")
            end_sites.append(EndSite(parent=stack[-1][1], offset=np.zeros(3)))
            pending = ("end", len(end_sites) - 1, token)
            token = next(tokens, None)
            continue
        if word == "{":
            if pending is None:
                raise src.error(token.line, token.column, "unexpected '{'", found="{", expected="ROOT, JOINT, End Site, OFFSET, CHANNELS or }")
            stack.append(pending)
            pending = None
            token = next(tokens, None)
            continue
        if pending is not None:
            raise src.error(token.line, token.column, "expected '{'", found=word, expected="{")
        if word == "}":
            if not stack:
                raise src.error(token.line, token.column, "unbalanced braces: '}' without a matching '{'", found="}", expected="ROOT or MOTION")
            stack.pop()
            token = next(tokens, None)
            continue
        if upper == "OFFSET":
            if not stack:
                raise src.error(token.line, token.column, "OFFSET outside a joint", found=word, expected="ROOT")
            offset = np.array([_number(src, next(tokens, None), "an OFFSET value") for _ in range(3)])
            kind, index, _ = stack[-1]
            if kind == "end":
                end_sites[index].offset = offset
            else:
                joints[index].offset = offset
            token = next(tokens, None)
            continue
        if upper == "CHANNELS":
            if not stack or stack[-1][0] == "end":
                raise src.error(token.line, token.column, "CHANNELS outside a joint", found=word, expected="OFFSET or }")
            count_token = next_token("a channel count")
            count = whole_number(count_token.text)
            if count is None:
                raise src.error(count_token.line, count_token.column, "expected a channel count", found=count_token.text, expected="a whole number 0-6")
            channels: list[str] = []
            token = next(tokens, None)
            while token is not None and (token.text in CHANNEL_NAMES or _looks_like_channel(token.text)):
                if token.text not in CHANNEL_NAMES:
                    raise src.error(token.line, token.column, "unknown channel name", found=token.text, expected=" | ".join(CHANNEL_NAMES))
                channels.append(token.text)
                token = next(tokens, None)
            if len(channels) < count and token is None and ends_file:
                raise cut_short(f"{count - len(channels)} more channel names (CHANNELS says {count})", f"{count} channel names")
            if len(channels) != count:
                at = token if len(channels) < count and token is not None else count_token
                raise src.error(
                    at.line, at.column,
                    f"CHANNELS says {count} but {len(channels)} channel names follow",
                    found=at.text if at is token else count_token.text,
                    expected=f"{count} channel names" if len(channels) < count else f"CHANNELS {len(channels)}",
                )
            if len(set(channels)) != len(channels):
                raise src.error(count_token.line, count_token.column, "a channel is listed twice", found=" ".join(channels), expected="distinct channels")
            joints[stack[-1][1]].channels = tuple(channels)
            continue
        expected = "OFFSET, CHANNELS, JOINT, End Site or }" if stack else "ROOT or MOTION"
        raise src.error(token.line, token.column, f"unexpected {word!r}", found=word, expected=expected)
    if pending is not None:
        _, _, at = pending
        if ends_file:
            raise cut_short(f"'{{' after {at.text!r} (line {at.line})", "{")
        raise src.error(at.line, at.column, "joint header without '{'", found=at.text, expected="{")
    if stack:
        _, _, at = stack[-1]
        if ends_file:
            raise cut_short(f"'}}' to close {at.text!r} (line {at.line}), {len(stack)} open in all, then MOTION", "} and MOTION")
        raise src.error(at.line, at.column, f"unbalanced braces: {len(stack)} '{{' not closed before MOTION", found=at.text, expected="}")
    if not joints:
        raise src.error(first.line, first.column, "the hierarchy has no joints", expected="ROOT")
    return Skeleton(joints=joints, end_sites=end_sites)


def _looks_like_channel(text: str) -> bool:
    lower = text.lower()
    return lower.endswith("rotation") or lower.endswith("position")


_MOTION = re.compile(r"^[ \t]*MOTION[ \t\r]*$", re.MULTILINE | re.IGNORECASE)


class _LineCursor:
    """Walks the lines after MOTION one at a time, knowing each line's number and offset."""

    def __init__(self, text: str, offset: int, line: int) -> None:
        self.text, self.offset, self.line = text, offset, line  # line: 0-based number at offset

    def next_nonblank(self) -> tuple[str, int] | None:
        """The next non-blank line and its 0-based number; the cursor moves past it."""
        while self.offset < len(self.text):
            end = self.text.find("\n", self.offset)
            end = len(self.text) if end < 0 else end
            line, number = self.text[self.offset:end], self.line
            self.offset, self.line = end + 1, self.line + 1
            if line.strip():
                return line, number
        return None


def _header_value(src: _Lines, cursor: _LineCursor, label: str) -> tuple[str, int, int]:
    """The text after ``label:`` on the next non-blank line, its column and 0-based line."""
    found = cursor.next_nonblank()
    if found is None:
        raise src.error(cursor.line + 1, 1, f"unexpected end of file, expected '{label}:'", expected=f"{label}:")
    line, number = found
    match = re.match(r"\s*" + r"\s*".join(map(re.escape, label.split())) + r"\s*:\s*", line, re.IGNORECASE)
    if not match:
        raise src.error(number + 1, 1, f"expected '{label}:'", found=line.strip(), expected=f"{label}: ...")
    return line[match.end():].strip(), match.end() + 1, number


# The frame lines that follow the text parsed so far (given the offset they start at in it),
# and how many bytes the file holds beyond that text.
FrameLines = Callable[[int], Iterator[Block]]


def _parse_motion(src: _Lines, cursor: _LineCursor, channel_count: int, warnings: list[str],
                  frame_lines: FrameLines, bytes_after: int) -> tuple[np.ndarray, float]:
    """The frames after the ``Frames:`` and ``Frame Time:`` lines."""
    frames_text, frames_col, frames_line = _header_value(src, cursor, "Frames")
    declared = whole_number(frames_text)
    if declared is None:
        raise src.error(frames_line + 1, frames_col, "expected a frame count", found=frames_text or "nothing", expected=whole_number_expected())
    time_text, time_col, time_line = _header_value(src, cursor, "Frame Time")
    seconds = parse_frame_time(time_text)
    if seconds is None:
        raise src.error(time_line + 1, time_col, f"expected a positive frame time in {FRAME_TIME_RANGE}", found=time_text or "nothing",
                        expected=f"{FRAME_TIME_RANGE}")
    blocks = frame_lines(cursor.offset)
    if channel_count == 0:  # every frame is an empty line: nothing to read
        # ...but the lines must be there, or a huge count would size every later array.
        lines_left = sum(block.count(b"\n") for block, _ in blocks) + 1
        if declared > lines_left:
            raise src.error(frames_line + 1, frames_col, f"'Frames: {declared}' declared but only {lines_left} lines follow",
                            found=f"{lines_left} lines", expected=f"{declared} (empty) frame lines")
        return np.zeros((declared, 0)), seconds
    # A row of n values takes at least 2n bytes (digits, separators, its newline).
    capacity = (len(src.text) - cursor.offset + bytes_after) // (2 * channel_count) + 1
    values, trailing = read_motion_rows(blocks, declared, channel_count, cursor.line, capacity, src.error, (frames_line + 1, frames_col))
    warnings.extend(trailing)
    return values, seconds


def _start(text: str) -> str:
    text = text.lstrip("\ufeff")
    if "\r" in text and "\n" not in text:  # classic Mac line ends; CRLF needs no rewrite
        text = text.replace("\r", "\n")
    return text


def _parse(text: str, path: str | Path, frame_lines: FrameLines, bytes_after: int) -> Motion:
    """Parse the hierarchy and the MOTION header in ``text``, then the frames ``frame_lines`` gives."""
    if not text or text.isspace():
        raise BvhError(path, 1, 1, "empty file, expected HIERARCHY", expected="HIERARCHY")
    warnings: list[str] = []
    motion = first_keyword_line(_MOTION, text, "motion")
    head = text if motion is None else text[:motion.start()]
    src = _Lines(path, text, head)
    if motion is None:
        _parse_hierarchy(src, len(src.lines), warnings, ends_file=True)
        line, column = end_of_lines(src.lines)
        raise src.error(line, column, "unexpected end of file, expected MOTION after the hierarchy", expected="MOTION")
    skeleton = _parse_hierarchy(src, len(src.lines), warnings)
    cursor = _LineCursor(text, motion.end() + 1, head.count("\n") + 1)
    values, frame_time = _parse_motion(src, cursor, skeleton.channel_count, warnings, frame_lines, bytes_after)
    return Motion(skeleton=skeleton, values=values, frame_time=frame_time, warnings=warnings, source=Path(path), format="bvh")


def parse_bvh(text: str, path: str | Path = "<string>") -> Motion:
    """Parse BVH text; raise :class:`BvhError` with the location of the first problem."""
    text = _start(text)
    return _parse(text, path, lambda offset: text_blocks(text, offset), 0)


def read_bvh(path: str | Path) -> Motion:
    """Read a BVH file a block at a time: the peak is the values read plus a few blocks."""
    path = Path(path)
    with open_regular_file(path, BvhError) as read:
        buffer = b""
        while (end := _head_end(buffer)) is None:
            more = read(max(bvh_motion.BLOCK_BYTES, len(buffer)))  # doubling: a long header is read in linear time
            if not more:  # no MOTION header in the file: read as a whole, with every check
                return parse_bvh(decode(buffer), path)
            buffer += more
        head = _start(decode(buffer[:end]))
        rest = buffer[end:]
        del buffer

        def frame_lines(offset: int) -> Iterator[Block]:
            # Whatever of the head the MOTION header left (nothing, as a rule) comes first.
            return byte_blocks(head[offset:].encode("utf-8") + rest, read)

        return _parse(head, path, frame_lines, len(rest) + read.bytes_left())


_MOTION_LINE = re.compile(rb"^[ \t]*MOTION[ \t\r]*\n", re.MULTILINE | re.IGNORECASE)
_PLAIN_TEXT = re.compile(rb"[\t\n\r\x20-\x7e]*")


def _head_end(data: bytes) -> int | None:
    r"""Where the frame lines start: past the MOTION line and the two non-blank lines after it.

    None while that is not yet in ``data``, and when those lines hold anything but plain ASCII
    (where bytes and decoded text could disagree on what is blank: the whole file is read then).

    >>> _head_end(b"}\nMOTION\nFrames: 2\n\nFrame Time: 1\n1 2\n"), _head_end(b"MOTION\nFrames: 2\n")
    (34, None)
    """
    motion = first_keyword_line(_MOTION_LINE, data, b"motion")
    if motion is None:
        return None
    position = motion.end()
    found = 0
    while found < 2:
        newline = data.find(b"\n", position)
        if newline < 0:
            return None
        found += bool(data[position:newline].strip())
        position = newline + 1
    if _PLAIN_TEXT.fullmatch(data, motion.start(), position) is None:
        return None
    return position


# ---------------------------------------------------------------- writing


def _format_number(value: float, precision: int) -> str:
    text = f"{value:.{precision}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


# Indentation is cosmetic; capping it keeps files of very deep hierarchies linear in size.
_MAX_INDENT = 32


def format_bvh(motion: Motion, precision: int = 6) -> str:
    """BVH text for ``motion``; values are written with ``precision`` decimals."""
    head, rows = _bvh_text(motion, precision)
    return head + rows.decode("latin-1")


def _bvh_text(motion: Motion, precision: int) -> tuple[str, bytes]:
    """The hierarchy and MOTION header as text, the frames as ASCII bytes."""
    motion = in_file_order(motion)
    skeleton = motion.skeleton
    out: list[str] = ["HIERARCHY"]
    children: dict[int, list[int]] = {}
    for index, joint in enumerate(skeleton.joints):
        children.setdefault(joint.parent, []).append(index)
    sites: dict[int, list[int]] = {}
    for index, site in enumerate(skeleton.end_sites):
        sites.setdefault(site.parent, []).append(index)

    def offset_line(offset: np.ndarray, indent: str) -> str:
        return indent + "OFFSET " + " ".join(_format_number(v, precision) for v in offset)

    # Iterative depth-first walk: ("open", joint) / ("close", depth) items on a stack.
    stack: list[tuple[str, int, int]] = [("open", root, 0) for root in reversed(children.get(-1, []))]
    while stack:
        action, index, depth = stack.pop()
        indent = "\t" * min(depth, _MAX_INDENT)
        if action == "close":
            out.append(indent + "}")
            continue
        joint = skeleton.joints[index]
        out.append(f"{indent}{'ROOT' if joint.parent < 0 else 'JOINT'} {joint.name}")
        out.append(indent + "{")
        inner = indent + "\t"
        out.append(offset_line(joint.offset, inner))
        out.append(f"{inner}CHANNELS {len(joint.channels)}" + "".join(" " + c for c in joint.channels))
        for site_index in sites.get(index, []):
            out.append(inner + "End Site")
            out.append(inner + "{")
            out.append(offset_line(skeleton.end_sites[site_index].offset, inner + "\t"))
            out.append(inner + "}")
        stack.append(("close", index, depth))
        for child in reversed(children.get(index, [])):
            stack.append(("open", child, depth + 1))
    out.append("MOTION")
    out.append(f"Frames: {motion.frame_count}")
    out.append(f"Frame Time: {motion.frame_time:.7g}")
    # Each row is what "%.{precision}f" gives for np.round(value, precision) + 0.0 (no "-0").
    return "\n".join(out) + "\n", format_rows_ascii(motion.values.reshape(motion.frame_count, skeleton.channel_count), precision)


def depth_first_order(skeleton: Skeleton) -> list[int]:
    """Joint indices in the order a BVH file lists them (depth first, children in order)."""
    children: dict[int, list[int]] = {}
    for index, joint in enumerate(skeleton.joints):
        children.setdefault(joint.parent, []).append(index)
    order: list[int] = []
    stack = list(reversed(children.get(-1, [])))
    while stack:
        index = stack.pop()
        order.append(index)
        stack.extend(reversed(children.get(index, [])))
    return order


def in_file_order(motion: Motion) -> Motion:
    """``motion`` with joints (and their columns) and End Sites in the order BVH writes them."""
    skeleton = motion.skeleton
    order = depth_first_order(skeleton)
    rank = {old: new for new, old in enumerate(order)}
    site_order = sorted(range(len(skeleton.end_sites)), key=lambda i: rank[skeleton.end_sites[i].parent])
    if order == list(range(len(order))) and site_order == list(range(len(site_order))):
        return motion
    joints = [
        Joint(j.name, -1 if j.parent < 0 else rank[j.parent], j.offset.copy(), j.channels)
        for j in (skeleton.joints[i] for i in order)
    ]
    sites = [EndSite(rank[skeleton.end_sites[i].parent], skeleton.end_sites[i].offset.copy()) for i in site_order]
    starts = skeleton.channel_starts
    columns = [int(starts[i]) + n for i in order for n in range(len(skeleton.joints[i].channels))]
    return Motion(Skeleton(joints, sites), motion.values[:, columns], motion.frame_time, list(motion.warnings), motion.source, motion.format)


def write_bvh(motion: Motion, path: str | Path, precision: int = 6, channels: str = "portable") -> None:
    """Write atomically: a crash mid-write never leaves a half-written file.

    ``channels="portable"`` (the default) writes the layout every common importer reads
    (see :mod:`tui_mocap.formats.portable`); ``"exact"`` keeps the motion's own.
    """
    from .portable import with_channel_layout

    atomic_write_text(Path(path), format_bvh(with_channel_layout(motion, channels), precision))
