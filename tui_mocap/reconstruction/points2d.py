"""Preparing 2D points for reconstruction: filling gaps, light smoothing in time, and the
image's rows-down pixels to X right, Y up."""

from __future__ import annotations

import numpy as np


def fill_absent(points: np.ndarray, present: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Absent points ``(frames, joints)`` filled by linear interpolation over frames (held
    constant before the first and after the last present frame); also returns which points
    were filled. A joint never present stays NaN.

    >>> pts = np.array([[[0.0, 0.0]], [[np.nan, np.nan]], [[2.0, 4.0]]])
    >>> filled, was_filled = fill_absent(pts, ~np.isnan(pts[..., 0]))
    >>> filled[1, 0].tolist(), was_filled[:, 0].tolist()
    ([1.0, 2.0], [False, True, False])
    """
    points = np.array(points, dtype=np.float64)
    present = np.asarray(present, dtype=bool) & np.isfinite(points).all(axis=-1)
    filled = ~present
    frames = np.arange(points.shape[0])
    for joint in np.flatnonzero(filled.any(axis=0) & present.any(axis=0)):
        known = present[:, joint]
        for axis in range(2):
            points[~known, joint, axis] = np.interp(frames[~known], frames[known], points[known, joint, axis])
    points[:, ~present.any(axis=0)] = np.nan
    return points, filled


def smooth_points(points: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over ``window`` frames (odd; 0 or 1 leaves points unchanged);
    near the ends the window shrinks symmetrically so the ends are not pulled inwards.

    >>> smooth_points(np.array([[[0.0, 0.0]], [[3.0, 0.0]], [[0.0, 0.0]]]), 3)[:, 0, 0].tolist()
    [0.0, 1.0, 0.0]
    """
    if window <= 1:
        return np.array(points, dtype=np.float64)
    frames = points.shape[0]
    half = window // 2
    cumulative = np.concatenate([np.zeros((1,) + points.shape[1:]), np.cumsum(points, axis=0)])
    index = np.arange(frames)
    reach = np.minimum(half, np.minimum(index, frames - 1 - index))
    total = cumulative[index + reach + 1] - cumulative[index - reach]
    return total / (2 * reach + 1)[:, None, None]


def image_to_world(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Image pixels ``(..., 2)`` (rows grow downwards) to X right, Y up.

    >>> image_to_world(np.array([12.0, 30.0]), np.array([10.0, 50.0])).tolist()
    [2.0, 20.0]
    """
    return np.stack([points[..., 0] - origin[0], origin[1] - points[..., 1]], axis=-1)


def world_to_image(positions: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Orthographic projection of positions ``(..., 3)`` back to image pixels.

    >>> world_to_image(np.array([2.0, 20.0, 7.0]), np.array([10.0, 50.0])).tolist()
    [12.0, 30.0]
    """
    return np.stack([positions[..., 0] + origin[0], origin[1] - positions[..., 1]], axis=-1)


def first_complete_frame(present: np.ndarray) -> int | None:
    """The first frame with every joint present, or None.

    >>> first_complete_frame(np.array([[True, False], [True, True]]))
    1
    """
    complete = np.flatnonzero(present.all(axis=1))
    return int(complete[0]) if complete.size else None
