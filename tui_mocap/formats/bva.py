"""Biovision BVA: independent segments, nine channels each, no hierarchy.

Each segment block is ``Segment: NAME``, ``Frames: N``, ``Frame Time: T``, a line of channel
labels (XTRAN YTRAN ZTRAN XROT YROT ZROT XSCALE YSCALE ZSCALE), a line of units and N rows of
values. Translations and rotations are in world coordinates; Biovision's description says to
translate first and then rotate in Z-X-Y order, i.e. the BVH channels
``Xposition Yposition Zposition Zrotation Xrotation Yrotation``. Each segment becomes a root
joint of its own, with an End Site YSCALE along its local Y axis to draw it as a bone.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import BvaError
from ..motion import Motion
from ..skeleton import EndSite, Joint, Skeleton
from .text import (
    FRAME_TIME_RANGE, MAX_ROW_CHARS, describe_bad_number, floats_or_none, parse_frame_time, is_number, overlong_line_message,
    read_text, tokens_with_columns, whole_number, whole_number_expected,
)

LABELS = ("XTRAN", "YTRAN", "ZTRAN", "XROT", "YROT", "ZROT", "XSCALE", "YSCALE", "ZSCALE")
CHANNELS = ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")
_CHANNEL_LABELS = ("XTRAN", "YTRAN", "ZTRAN", "ZROT", "XROT", "YROT")


class _Source:
    def __init__(self, path: str | Path, text: str) -> None:
        self.path = path
        self.lines = text.split("\n")
        self.cursor = 0

    def error(self, line: int, column: int, message: str, found: str | None = None, expected: str | None = None) -> BvaError:
        return BvaError(self.path, line, column, message, found=found, expected=expected)

    def next_line(self, what: str) -> tuple[int, str]:
        """The next non-blank line (1-based number, text); an error naming ``what`` at the end."""
        while self.cursor < len(self.lines) and not self.lines[self.cursor].strip():
            self.cursor += 1
        if self.cursor >= len(self.lines):
            raise self.error(len(self.lines), 1, f"unexpected end of file, expected {what}", expected=what)
        self.cursor += 1
        line = self.lines[self.cursor - 1]
        if len(line) > MAX_ROW_CHARS:  # before splitting: every BVA line is a name, labels or a row of nine values
            raise self.error(self.cursor, MAX_ROW_CHARS + 1, overlong_line_message(len(line), MAX_ROW_CHARS),
                             expected=f"a line of at most {MAX_ROW_CHARS:,} characters")
        return self.cursor, line

    def at_end(self) -> bool:
        return all(not line.strip() for line in self.lines[self.cursor:])

    def labelled(self, label: str, pattern: str | None = None) -> tuple[int, str, int]:
        """Line number, value text and its column of a ``Label: value`` line (``pattern`` matches the label)."""
        number, line = self.next_line(f"'{label}:'")
        pattern = pattern or r"\s*".join(map(re.escape, label.split()))
        match = re.match(r"\s*" + pattern + r"\s*:\s*", line, re.IGNORECASE)
        if not match:
            raise self.error(number, 1, f"expected '{label}:'", found=line.strip(), expected=f"{label}: ...")
        return number, line[match.end():].strip(), match.end() + 1


def parse_bva(text: str, path: str | Path = "<string>") -> Motion:
    """Parse BVA text into one root joint per segment."""
    src = _Source(path, text)
    names: list[str] = []
    blocks: list[np.ndarray] = []
    frame_count: int | None = None
    frame_time = 0.0
    warnings: list[str] = []
    if src.at_end():
        raise src.error(1, 1, "empty file, expected 'Segment:'", expected="Segment: NAME")
    while not src.at_end():
        number, name, column = src.labelled("Segment")
        if not name:
            raise src.error(number, column, "expected a segment name", expected="a name")
        if name in names:
            raise src.error(number, column, f"segment {name!r} appears twice", found=name, expected="a new segment name")
        frames_line, frames_text, frames_column = src.labelled("Frames")
        frames = whole_number(frames_text)
        if frames is None:
            raise src.error(frames_line, frames_column, "expected a frame count", found=frames_text or None, expected=whole_number_expected())
        if frame_count is not None and frames != frame_count:
            raise src.error(frames_line, frames_column, f"segment {name!r} has {frames} frames but the first segment has {frame_count}",
                            found=frames_text, expected=str(frame_count))
        # Biovision's own description spells it "Frames Time:".
        time_line, time_text, time_column = src.labelled("Frame Time", r"Frames?\s*Time")
        seconds = parse_frame_time(time_text)
        if seconds is None:
            raise src.error(time_line, time_column, f"expected a positive frame time in {FRAME_TIME_RANGE}", found=time_text or None,
                            expected=FRAME_TIME_RANGE)
        if frame_count is None:
            frame_count, frame_time = frames, seconds
        elif abs(seconds - frame_time) > 1e-9:
            warnings.append(f"line {time_line}: segment {name!r} has frame time {time_text}; the first segment's {frame_time:g} is used")
        columns = _channel_columns(src)
        radians = _rotation_in_radians(src)
        values = _rows(src, frames, name)[:, columns]
        if radians:
            values[:, 3:6] = np.degrees(values[:, 3:6])
        names.append(name)
        blocks.append(values)
    joints, end_sites, channels = [], [], []
    for index, (name, values) in enumerate(zip(names, blocks)):
        joints.append(Joint(name, -1, np.zeros(3), CHANNELS))
        y_scale = values[:, 7] if len(values) else np.zeros(1)
        end_sites.append(EndSite(index, np.array([0.0, float(y_scale[0]), 0.0])))
        if np.ptp(y_scale) > 1e-9 * max(1.0, float(np.abs(y_scale).max())):
            warnings.append(f"segment {name!r}: YSCALE changes over time; its bone is drawn with the first frame's length")
        channels.append(values[:, [LABELS.index(label) for label in _CHANNEL_LABELS]])
    values = np.concatenate(channels, axis=1) if channels else np.zeros((0, 0))
    return Motion(Skeleton(joints, end_sites), values, frame_time, warnings, Path(path), "bva")


def _channel_columns(src: _Source) -> list[int]:
    number, line = src.next_line("the channel labels")
    tokens = tokens_with_columns(line)
    labels = [text.upper() for text, _ in tokens]
    for (text, column), label in zip(tokens, labels):
        if label not in LABELS:
            raise src.error(number, column, "unknown BVA channel", found=text, expected=" ".join(LABELS))
    missing = [label for label in LABELS if label not in labels]
    if missing or len(labels) != len(LABELS):
        raise src.error(number, 1, "a BVA segment has the nine channels " + " ".join(LABELS), found=line.strip(), expected=" ".join(LABELS))
    return [labels.index(label) for label in LABELS]


def _rotation_in_radians(src: _Source) -> bool:
    number, line = src.next_line("the channel units")
    tokens = tokens_with_columns(line)
    if len(tokens) != len(LABELS):
        raise src.error(number, 1, "expected one unit per channel", found=line.strip(), expected="9 units, e.g. INCHES ... DEGREES ...")
    rotation_units = {tokens[i][0].upper() for i in range(3, 6)}
    for i in range(3, 6):
        if tokens[i][0].upper() not in ("DEGREES", "RADIANS"):
            raise src.error(number, tokens[i][1], "expected a rotation unit", found=tokens[i][0], expected="DEGREES or RADIANS")
    return rotation_units == {"RADIANS"}


def _rows(src: _Source, frames: int, name: str) -> np.ndarray:
    numbers = []
    for _ in range(frames):
        numbers.append(src.next_line(f"{frames} rows of values for segment {name!r}"))
    block = "\n".join(line for _, line in numbers)
    values = floats_or_none(block)
    if values is not None and values.size == frames * len(LABELS):
        return values.reshape(frames, len(LABELS))
    for number, line in numbers:
        tokens = tokens_with_columns(line)
        for text, column in tokens:
            if not is_number(text):
                what = "the next 'Segment:'" if text.lower().startswith("segment") else "a number"
                raise src.error(number, column, f"{describe_bad_number(text)}, expected {what}" if what == "a number" else
                                f"segment {name!r} has fewer than the {frames} rows its 'Frames:' declares", found=text, expected=what)
        if len(tokens) != len(LABELS):
            raise src.error(number, 1, f"expected {len(LABELS)} values per row", found=f"{len(tokens)} values", expected=f"{len(LABELS)} values")
    raise src.error(numbers[0][0], 1, "the values could not be read", expected="numbers")


def read_bva(path: str | Path) -> Motion:
    path = Path(path)
    text = read_text(path, BvaError)
    return parse_bva(text, path)
