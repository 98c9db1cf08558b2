"""What the editor holds beside the document: suggestions tracked onto the frame the user
stepped to, and a drag in progress. Neither is written until it becomes an edit."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PendingSuggestion:
    """Points tracked onto an empty frame as the user stepped there. They are shown as
    suggestions and live in memory only: stepping never writes. Accepting them, or any
    edit of the frame, takes them into the document (one undo step with the edit)."""

    frame: int
    joints: int  # the skeleton's size when tracked: a skeleton edit makes them stale
    points: np.ndarray  # (joints, 2) NaN where the tracker lost the point
    confidence: np.ndarray  # (joints,)
    review: np.ndarray  # (joints,) below the tracker's confidence threshold
    carried: np.ndarray  # (joints,) the joint had a point on the previous frame

    @property
    def shown(self) -> np.ndarray:
        return np.isfinite(self.points).all(axis=-1)


@dataclass(frozen=True)
class Drag:
    """A joint grabbed with the mouse: the document changes only when it is let go.

    >>> drag = Drag(3, 1, np.array([1.0, 2.0]), np.array([1.0, 2.0]))
    >>> drag.moved_to(5.0, 2.0).moved
    True
    """

    frame: int
    joint: int
    start: np.ndarray  # (2,) where the joint was drawn when grabbed
    now: np.ndarray  # (2,) where the mouse is

    def moved_to(self, x: float, y: float) -> Drag:
        return Drag(self.frame, self.joint, self.start, np.array([x, y], np.float64))

    @property
    def moved(self) -> bool:
        return not np.allclose(self.start, self.now, equal_nan=True)
