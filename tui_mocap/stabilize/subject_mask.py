"""Where the subject is in every source frame, so the background's features exclude it.

The subject's points come from the grabbed frames (marked or tracked); the frames between
them are not marked, so their points are interpolated and the mask also covers the
points of the two grabbed frames either side: a subject moving between them stays inside.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

Rectangle = tuple[float, float, float, float]  # x, y, width, height in source pixels


@dataclass(frozen=True)
class SubjectMask:
    """Points of the subject at some source frames, grown by ``margin`` pixels, plus
    rectangles the user painted out (the same on every frame)."""

    frames: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # (keys,) sorted source indices
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))  # (keys, joints, 2), NaN where absent
    margin: float = 25.0
    rectangles: tuple[Rectangle, ...] = ()

    @property
    def empty(self) -> bool:
        return not self.rectangles and not np.isfinite(self.points).any()

    def points_near(self, frame: int) -> np.ndarray:
        """``(n, 2)`` points that bound the subject at ``frame``: the interpolated pose and
        the poses of the grabbed frames either side.

        >>> mask = SubjectMask(np.array([0, 10]), np.array([[[0.0, 0.0]], [[10.0, 0.0]]]))
        >>> mask.points_near(5).tolist()
        [[0.0, 0.0], [10.0, 0.0], [5.0, 0.0]]
        """
        if self.frames.size == 0:
            return np.zeros((0, 2))
        after = int(np.searchsorted(self.frames, frame))
        if after < self.frames.size and self.frames[after] == frame:
            chosen = [self.points[after]]
        else:
            before = max(after - 1, 0)
            after = min(after, self.frames.size - 1)
            chosen = [self.points[before], self.points[after]]
            if before != after:
                span = self.frames[after] - self.frames[before]
                weight = (frame - self.frames[before]) / span
                chosen.append(self.points[before] * (1 - weight) + self.points[after] * weight)
        stacked = np.concatenate(chosen, axis=0)
        return stacked[np.isfinite(stacked).all(axis=1)]

    def image(self, frame: int, size: tuple[int, int], scale: float = 1.0) -> np.ndarray | None:
        """A uint8 mask (255 where features may be taken) of ``size`` (width, height) at
        ``scale`` times the source's resolution; None when nothing is masked."""
        if self.empty:
            return None
        width, height = size
        allowed = np.full((height, width), 255, np.uint8)
        points = self.points_near(frame) * scale
        if len(points):
            hull = cv2.convexHull(np.round(points).astype(np.int32).reshape(-1, 1, 2))
            cv2.fillConvexPoly(allowed, hull, 0)
            # A thick outline round a filled convex polygon is the polygon grown by half the thickness.
            thickness = max(int(round(2 * self.margin * scale)), 1)
            cv2.polylines(allowed, [hull], True, 0, thickness=thickness)
        for x, y, w, h in self.rectangles:
            x0, y0 = int(np.floor(x * scale)), int(np.floor(y * scale))
            x1, y1 = int(np.ceil((x + w) * scale)), int(np.ceil((y + h) * scale))
            allowed[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)] = 0
        return allowed


def subject_mask_from_points(frames: np.ndarray, points: np.ndarray, margin: float | None = None,
                             rectangles: tuple[Rectangle, ...] = ()) -> SubjectMask:
    """A mask from the subject's points ``(keys, joints, 2)`` at source ``frames``; the
    margin defaults to 25 px plus 5% of the subject's size (its median bounding-box diagonal),
    since a body is drawn wider than the line through its joints.

    >>> mask = subject_mask_from_points(np.array([3]), np.array([[[0.0, 0.0], [300.0, 400.0]]]))
    >>> round(mask.margin, 1)
    50.0
    """
    frames = np.asarray(frames, np.int64)
    points = np.asarray(points, np.float64)
    order = np.argsort(frames, kind="stable")
    frames, points = frames[order], points[order]
    if margin is None:
        margin = 25.0 + 0.05 * subject_size(points)
    return SubjectMask(frames, points, float(margin), tuple(rectangles))


def subject_size(points: np.ndarray) -> float:
    """The median over frames of the diagonal of the points' bounding box (0 if none).

    >>> subject_size(np.array([[[0.0, 0.0], [3.0, 4.0]], [[0.0, 0.0], [np.nan, np.nan]]]))
    5.0
    """
    points = np.asarray(points, np.float64)
    if points.size == 0:
        return 0.0
    finite = np.isfinite(points).all(axis=-1, keepdims=True)
    low = np.where(finite, points, np.inf).min(axis=1)
    high = np.where(finite, points, -np.inf).max(axis=1)
    with np.errstate(invalid="ignore"):
        extent = high - low
    diagonal = np.hypot(extent[:, 0], extent[:, 1])
    diagonal = diagonal[np.isfinite(diagonal) & (diagonal > 0)]
    return float(np.median(diagonal)) if diagonal.size else 0.0
