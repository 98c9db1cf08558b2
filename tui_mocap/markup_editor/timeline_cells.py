"""The state of every frame of the mark-up, one glyph per timeline column.

When there are more frames than columns, a column stands for several frames and shows
the one that most needs attention (review before partly marked before done).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class FrameState(IntEnum):
    """Ordered by how much a frame asks for attention."""

    EMPTY = 0  # no point yet
    DONE = 1  # every joint has a point
    KEYFRAME = 2  # done, and the user marked it as a keyframe
    PARTIAL = 3  # some joints have points
    REVIEW = 4  # a point is flagged for review (low tracking confidence, near the image plane)
    KEYFRAME_REVIEW = 5  # a keyframe that needs review: it must not vanish from the timeline


GLYPHS = {
    FrameState.EMPTY: "·",
    FrameState.DONE: "■",
    FrameState.KEYFRAME: "◆",
    FrameState.PARTIAL: "▫",
    FrameState.REVIEW: "!",
    FrameState.KEYFRAME_REVIEW: "◈",
}

LEGEND = "■ done ◆ keyframe ▫ partial ! review ◈ both · empty"  # ◈: a keyframe to review


def frame_states(present: np.ndarray, keyframes: np.ndarray, review: np.ndarray) -> np.ndarray:
    """(frames,) FrameState from ``present (frames, joints)``, ``keyframes (frames,)`` and
    ``review (frames, joints)``.

    >>> present = np.array([[True, True], [True, False], [False, False]])
    >>> frame_states(present, np.array([True, False, False]), np.zeros((3, 2), bool)).tolist()
    [2, 3, 0]
    >>> frame_states(present, np.array([True, True, False]), np.ones((3, 2), bool)).tolist()
    [5, 5, 4]
    """
    frames = present.shape[0]
    states = np.full(frames, int(FrameState.EMPTY), np.int8)
    if present.size:
        done = present.all(axis=1)
        some = present.any(axis=1)
        states[some] = FrameState.PARTIAL
        states[done] = FrameState.DONE
        states[done & keyframes] = FrameState.KEYFRAME
        states[keyframes & ~done & some] = FrameState.PARTIAL
        needs_review = review.any(axis=1)
        states[needs_review] = FrameState.REVIEW
        states[needs_review & keyframes] = FrameState.KEYFRAME_REVIEW
    return states


MAX_COLUMNS_PER_FRAME = 3


def column_frames(frame_count: int, width: int) -> list[range]:
    """The frames each column stands for: a few frames get up to three columns each (so
    they are easy to click), many frames share columns.

    >>> [list(r) for r in column_frames(5, 3)]
    [[0, 1], [2, 3], [4]]
    >>> [list(r) for r in column_frames(2, 4)]
    [[0], [0], [1], [1]]
    """
    if frame_count <= 0 or width <= 0:
        return []
    if frame_count <= width:
        repeat = max(1, min(MAX_COLUMNS_PER_FRAME, width // frame_count))
        return [range(f, f + 1) for f in range(frame_count) for _ in range(repeat)]
    per_column = -(-frame_count // width)
    return [range(start, min(start + per_column, frame_count)) for start in range(0, frame_count, per_column)]


def timeline_cells(states: np.ndarray, width: int, current: int) -> list[tuple[str, FrameState, bool]]:
    """(glyph, state, is_current) per column.

    >>> [g for g, _, _ in timeline_cells(np.array([1, 2, 3, 4, 5, 0]), 6, 0)]
    ['■', '◆', '▫', '!', '◈', '·']
    """
    cells = []
    for frames in column_frames(len(states), width):
        state = FrameState(int(states[frames.start:frames.stop].max()))
        cells.append((GLYPHS[state], state, current in frames))
    return cells


def frame_at_column(column: int, frame_count: int, width: int) -> int | None:
    """The frame a click on ``column`` selects, or None past the last column in use."""
    columns = column_frames(frame_count, width)
    if 0 <= column < len(columns):
        return columns[column].start
    return None
