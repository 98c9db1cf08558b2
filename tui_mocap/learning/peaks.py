"""Peaks of score maps: the strongest local maxima as candidates, refined below a pixel."""

from __future__ import annotations

import cv2
import numpy as np


def peak_candidates(response: np.ndarray, count: int, spacing: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` highest local maxima of a response map, none within ``spacing`` pixels
    (a square) of a higher one: ``(k, 2)`` integer x, y and their values.

    >>> r = np.zeros((5, 5), np.float32); r[1, 3] = 2; r[4, 0] = 1
    >>> xy, v = peak_candidates(r, 2); xy.tolist(), v.tolist()
    ([[3, 1], [0, 4]], [2.0, 1.0])
    """
    dilated = cv2.dilate(response, np.ones((2 * spacing + 1, 2 * spacing + 1), np.uint8))
    ys, xs = np.nonzero(response >= dilated)
    values = response[ys, xs]
    top = np.argsort(-values, kind="stable")[:count]
    return np.stack([xs[top], ys[top]], axis=1), values[top]


def subpixel(response: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """``(k, 2)`` integer peaks refined by a parabola through each axis's neighbours.

    >>> r = np.array([[0, 0, 0], [1, 3, 2], [0, 0, 0]], np.float32)
    >>> subpixel(r, np.array([[1, 1]])).tolist()
    [[1.1666666666666667, 1.0]]
    """
    height, width = response.shape
    x, y = xy[:, 0].astype(np.int64), xy[:, 1].astype(np.int64)
    refined = xy.astype(np.float64)
    for axis, (limit, step) in enumerate(((width, (0, 1)), (height, (1, 0)))):
        inside = (xy[:, axis] > 0) & (xy[:, axis] < limit - 1)
        xi, yi = x[inside], y[inside]
        before = response[yi - step[0], xi - step[1]].astype(np.float64)
        middle = response[yi, xi].astype(np.float64)
        after = response[yi + step[0], xi + step[1]].astype(np.float64)
        bend = before - 2 * middle + after
        with np.errstate(divide="ignore", invalid="ignore"):
            shift = np.where(bend < 0, np.clip(0.5 * (before - after) / bend, -0.5, 0.5), 0.0)
        refined[inside, axis] += shift
    return refined
