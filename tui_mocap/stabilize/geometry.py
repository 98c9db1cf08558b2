"""Image-plane geometry of the camera models: pinhole intrinsics, mapping points, fitting
a model to matched points by least squares, and blending two estimates of one frame.

All matrices are 3x3 and map pixels of one frame into another's: ``(u', v', w) = M (u, v, 1)``.
"""

from __future__ import annotations

import cv2
import numpy as np


def intrinsics(width: int, height: int, fov_degrees: float) -> np.ndarray:
    """A pinhole camera matrix K for an image ``width`` x ``height`` whose horizontal field
    of view is ``fov_degrees``, principal point at the centre.

    >>> intrinsics(200, 100, 90.0).round(3).tolist()
    [[100.0, 0.0, 100.0], [0.0, 100.0, 50.0], [0.0, 0.0, 1.0]]
    """
    focal = (width / 2) / np.tan(np.radians(fov_degrees) / 2)
    return np.array([[focal, 0.0, width / 2], [0.0, focal, height / 2], [0.0, 0.0, 1.0]])


def apply_homography(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points ``(..., 2)`` mapped by one 3x3 matrix.

    >>> apply_homography(np.array([[2.0, 0, 1], [0, 2, 0], [0, 0, 1]]), np.array([[1.0, 1.0]])).tolist()
    [[3.0, 2.0]]
    """
    points = np.asarray(points, np.float64)
    mapped = points @ matrix[:2, :2].T + matrix[:2, 2]
    w = points @ matrix[2, :2] + matrix[2, 2]
    return mapped / w[..., None]


def rotation_homography(source: np.ndarray, target: np.ndarray, camera: np.ndarray) -> np.ndarray:
    """The homography ``K R K^-1`` of a camera that only turned, fitted to points
    ``source (n, 2)`` and ``target (n, 2)`` (already free of outliers) by Kabsch on the rays.

    >>> K = intrinsics(640, 360, 60.0)
    >>> c, s = np.cos(0.05), np.sin(0.05)
    >>> R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    >>> pts = np.array([[100.0, 50.0], [500.0, 80.0], [320.0, 300.0], [40.0, 200.0]])
    >>> moved = apply_homography(K @ R @ np.linalg.inv(K), pts)
    >>> bool(np.allclose(rotation_homography(pts, moved, K), K @ R @ np.linalg.inv(K), atol=1e-9))
    True
    """
    inverse = np.linalg.inv(camera)

    def rays(points: np.ndarray) -> np.ndarray:
        homogeneous = np.column_stack([points, np.ones(len(points))]) @ inverse.T
        return homogeneous / np.linalg.norm(homogeneous, axis=1, keepdims=True)

    a, b = rays(np.asarray(source, np.float64)), rays(np.asarray(target, np.float64))
    u, _, vt = np.linalg.svd(b.T @ a)
    d = np.sign(np.linalg.det(u @ vt))
    rotation = u @ np.diag([1.0, 1.0, d]) @ vt
    return camera @ rotation @ inverse


def similarity_least_squares(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The similarity (scale, roll, shift) that maps ``source (n, 2)`` onto ``target (n, 2)``
    with the least squared misfit (n >= 2).

    >>> turn = np.array([[0.0, -2.0, 1.0], [2.0, 0.0, -3.0], [0.0, 0.0, 1.0]])
    >>> pts = np.array([[0.0, 0.0], [4.0, 1.0], [2.0, 5.0]])
    >>> bool(np.allclose(similarity_least_squares(pts, apply_homography(turn, pts)), turn))
    True
    """
    source, target = np.asarray(source, np.float64), np.asarray(target, np.float64)
    source_mean, target_mean = source.mean(axis=0), target.mean(axis=0)
    s, t = source - source_mean, target - target_mean
    norm = float((s ** 2).sum())
    if norm <= 1e-12:
        a, b = 1.0, 0.0
    else:
        a = float((s * t).sum()) / norm
        b = float((s[:, 0] * t[:, 1] - s[:, 1] * t[:, 0]).sum()) / norm
    linear = np.array([[a, -b], [b, a]])
    matrix = np.eye(3)
    matrix[:2, :2] = linear
    matrix[:2, 2] = target_mean - linear @ source_mean
    return matrix


def homography_least_squares(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The homography mapping ``source (n, 2)`` onto ``target (n, 2)`` (n >= 4) by the
    normalised direct linear transform, ``h33 = 1``.

    >>> h = np.array([[1.1, 0.05, 3.0], [-0.02, 0.95, -2.0], [1e-4, 2e-4, 1.0]])
    >>> pts = np.array([[0.0, 0.0], [100.0, 0.0], [0.0, 80.0], [100.0, 80.0], [50.0, 40.0]])
    >>> bool(np.allclose(homography_least_squares(pts, apply_homography(h, pts)), h, atol=1e-8))
    True
    """
    def normaliser(points: np.ndarray) -> np.ndarray:
        centre = points.mean(axis=0)
        spread = float(np.sqrt(((points - centre) ** 2).sum(axis=1).mean())) or 1.0
        k = np.sqrt(2.0) / spread
        return np.array([[k, 0.0, -k * centre[0]], [0.0, k, -k * centre[1]], [0.0, 0.0, 1.0]])

    source, target = np.asarray(source, np.float64), np.asarray(target, np.float64)
    ns, nt = normaliser(source), normaliser(target)
    x, y = apply_homography(ns, source).T
    u, v = apply_homography(nt, target).T
    zero, one = np.zeros_like(x), np.ones_like(x)
    rows = np.concatenate([np.stack([-x, -y, -one, zero, zero, zero, u * x, u * y, u], axis=1),
                           np.stack([zero, zero, zero, -x, -y, -one, v * x, v * y, v], axis=1)])
    matrix = np.linalg.svd(rows)[2][-1].reshape(3, 3)
    matrix = np.linalg.inv(nt) @ matrix @ ns
    return matrix / matrix[2, 2]


def fit_least_squares(model: str, source: np.ndarray, target: np.ndarray, camera: np.ndarray | None) -> np.ndarray:
    """The ``model``'s matrix mapping ``source`` onto ``target`` (points free of outliers).

    >>> pts = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    >>> fit_least_squares("similarity", pts, pts + [2.0, -1.0], None)[:2, 2].round(6).tolist()
    [2.0, -1.0]
    """
    if model == "similarity":
        return similarity_least_squares(source, target)
    if model == "rotation":
        return rotation_homography(source, target, camera)
    return homography_least_squares(source, target)


STEP_TOLERANCE = 0.5  # pixels: points further than this from a one-frame step move on their own


def fit_step(model: str, current: np.ndarray, previous: np.ndarray, camera: np.ndarray | None) -> np.ndarray:
    """The one-frame step of the ``model`` mapping ``current (n, 2)`` points onto where they
    were in the ``previous`` frame: RANSAC within ``STEP_TOLERANCE``, then least squares on
    the points that agree, so points moving on their own (a subject, parallax) do not bend it.

    >>> rng = np.random.default_rng(0)
    >>> pts = rng.uniform(0, 300, (60, 2))
    >>> before = pts + [1.5, -0.5]
    >>> before[:15] += [0.8, 0.0]  # a quarter of the points on a subject that moves
    >>> fit_step("similarity", pts, before, None)[:2, 2].round(3).tolist()
    [1.5, -0.5]
    """
    current, previous = np.asarray(current, np.float32), np.asarray(previous, np.float32)
    if model == "similarity":
        matrix, inliers = cv2.estimateAffinePartial2D(current, previous, method=cv2.RANSAC,
                                                      ransacReprojThreshold=STEP_TOLERANCE, refineIters=10)
        if matrix is not None and inliers.sum() >= 4:
            return np.vstack([matrix, [0.0, 0.0, 1.0]])  # already refined on its inliers
    else:
        _, inliers = cv2.findHomography(current, previous, cv2.RANSAC, STEP_TOLERANCE)
    keep = np.ones(len(current), bool) if inliers is None or inliers.sum() < 4 else inliers.ravel().astype(bool)
    return fit_least_squares(model, current[keep], previous[keep], camera)


def blend(model: str, first: np.ndarray, second: np.ndarray, weight: float, size: tuple[int, int],
          camera: np.ndarray | None) -> np.ndarray:
    """The transform between ``first`` and ``second`` (``weight`` 0 gives ``first``, 1
    ``second``), as the ``model`` fitted to where each maps the picture's corners and centre
    of a ``size`` (width, height) frame, blended point by point.

    >>> shift = lambda x: np.array([[1.0, 0, x], [0, 1, 0], [0, 0, 1]])
    >>> bool(np.allclose(blend("similarity", shift(0.0), shift(10.0), 0.25, (64, 36), None), shift(2.5)))
    True
    >>> bool(np.allclose(blend("homography", shift(0.0), shift(10.0), 0.25, (64, 36), None), shift(2.5)))
    True
    """
    if model == "similarity":
        return (1.0 - weight) * first + weight * second  # a similarity's points move linearly with its entries
    width, height = size
    points = np.array([[0.0, 0.0], [width, 0.0], [0.0, height], [width, height], [width / 2, height / 2]])
    mixed = (1.0 - weight) * apply_homography(first, points) + weight * apply_homography(second, points)
    return fit_least_squares(model, points, mixed, camera)
