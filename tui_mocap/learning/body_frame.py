"""The body's own frame: the picture turned so that the body's heading points along +x,
centred on the body and scaled, optionally mirrored across the heading (a mirror image's
left and right parts trade places). Parts are learnt and matched in this frame, so that
one labelled heading serves every heading the animal turns to."""

from __future__ import annotations

import cv2
import numpy as np


def body_poses(points: np.ndarray, heading: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each frame's body centre (the midpoint of the heading's two parts), heading angle (from
    the first part to the second) and whether both parts are there: ``(frames, parts, 2)``
    labels in, ``(frames, 2)``, ``(frames,)`` and ``(frames,)`` bool out.

    >>> centres, angles, known = body_poses(np.array([[[0.0, 0.0], [0.0, 4.0]]]), (0, 1))
    >>> centres.tolist(), round(float(np.degrees(angles[0]))), known.tolist()
    ([[0.0, 2.0]], 90, [True])
    """
    first, second = points[:, heading[0]], points[:, heading[1]]
    known = np.isfinite(first).all(axis=1) & np.isfinite(second).all(axis=1)
    d = np.where(known[:, None], second - first, 0.0)
    return np.where(known[:, None], 0.5 * (first + second), 0.0), np.arctan2(d[:, 1], d[:, 0]), known


def turn(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def body_affine(centre: np.ndarray, angle: float, scale: float, origin: np.ndarray, mirrored: bool = False,
                heading: float = 0.0) -> np.ndarray:
    """The (2, 3) affine taking picture pixels into a crop in which the body centred at
    ``centre`` with heading ``angle`` lies at ``origin``, scaled by ``scale``, its heading
    along ``heading`` (0: +x) and, if ``mirrored``, reflected across its heading.

    >>> m = body_affine(np.array([10.0, 10.0]), np.pi / 2, 2.0, np.array([5.0, 5.0]))
    >>> (m @ [10.0, 13.0, 1.0]).round(6).tolist()
    [11.0, 5.0]
    """
    flip = np.diag([1.0, -1.0 if mirrored else 1.0])
    linear = scale * turn(heading) @ flip @ turn(-angle)
    return np.hstack([linear, (np.asarray(origin, float) - linear @ np.asarray(centre, float))[:, None]])


def apply_affine(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``(..., 2)`` points taken through a (2, 3) affine.

    >>> apply_affine(np.array([[2.0, 0, 1], [0, 2.0, 0]]), np.array([[1.0, 1.0]])).tolist()
    [[3.0, 2.0]]
    """
    return points @ matrix[:, :2].T + matrix[:, 2]


def inverse_affine(matrix: np.ndarray) -> np.ndarray:
    """The (2, 3) affine undoing ``matrix``.

    >>> m = np.array([[0.0, -2.0, 3.0], [2.0, 0.0, 1.0]])
    >>> apply_affine(inverse_affine(m), apply_affine(m, np.array([4.0, 5.0]))).round(9).tolist()
    [4.0, 5.0]
    """
    linear = np.linalg.inv(matrix[:, :2])
    return np.hstack([linear, (-linear @ matrix[:, 2])[:, None]])


def warp(image: np.ndarray, matrix: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``image`` through ``matrix`` into a ``(height, width)`` crop, its edge pixels repeated
    outwards so that a body at the frame's edge still fills the crop.

    >>> warp(np.arange(4, dtype=np.float32).reshape(2, 2), np.array([[1.0, 0, 1], [0, 1.0, 0]]), (2, 3)).tolist()
    [[0.0, 0.0, 1.0], [2.0, 2.0, 3.0]]
    """
    return cv2.warpAffine(image, matrix, (size[1], size[0]), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def mirrored_parts(points: np.ndarray, partners: np.ndarray) -> np.ndarray:
    """``(..., parts, 2)`` body-frame points of the mirror image: y negated, each left part
    taking its right partner's place.

    >>> mirrored_parts(np.array([[1.0, 2.0], [3.0, -4.0]]), np.array([1, 0])).tolist()
    [[3.0, 4.0], [1.0, -2.0]]
    """
    flipped = points[..., partners, :].copy()
    flipped[..., 1] *= -1.0
    return flipped
