"""Batched rotations between vectors, and bone depths: every function works on whole
``(..., 3)`` or ``(frames, joints)`` arrays at once."""

from __future__ import annotations

import numpy as np

ROUNDING = 1e-9  # a bone in the image plane can come out a hair longer than itself


def normalise(vectors: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Unit vectors (zero vectors stay zero).

    >>> normalise(np.array([3.0, 0.0, 4.0]))
    array([0.6, 0. , 0.8])
    """
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.maximum(norm, eps)


def cross_matrix(v: np.ndarray) -> np.ndarray:
    """``[v]x``: the matrix with ``[v]x @ w == cross(v, w)``."""
    m = np.zeros(v.shape[:-1] + (3, 3))
    m[..., 0, 1], m[..., 0, 2], m[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    m[..., 1, 0], m[..., 2, 0], m[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return m


def axis_angle_matrix(axis: np.ndarray, radians: np.ndarray) -> np.ndarray:
    """Rotation about unit ``axis`` by ``radians`` (Rodrigues).

    >>> np.round(axis_angle_matrix(np.array([0.0, 0.0, 1.0]), np.array(np.pi / 2)) @ [1, 0, 0], 6)
    array([0., 1., 0.])
    """
    k = cross_matrix(axis)
    s = np.sin(radians)[..., None, None]
    c = np.cos(radians)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def minimal_rotation(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The smallest rotation turning the direction of ``source`` into that of ``target``.

    >>> np.round(minimal_rotation(np.array([1.0, 0, 0]), np.array([0, 2.0, 0])) @ [1, 0, 0], 6)
    array([0., 1., 0.])
    """
    a, b = normalise(source), normalise(target)
    v = np.cross(a, b)
    c = np.sum(a * b, axis=-1)
    k = cross_matrix(v)
    opposite = c < -1 + 1e-9
    factor = np.where(opposite, 0.0, 1.0 / np.maximum(1.0 + c, 1e-9))[..., None, None]
    result = np.eye(3) + k + (k @ k) * factor
    if np.any(opposite):
        # Half a turn about any axis perpendicular to the source.
        helper = np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        axis = normalise(np.cross(a, helper))
        half_turn = 2 * axis[..., :, None] * axis[..., None, :] - np.eye(3)
        result = np.where(opposite[..., None, None], half_turn, result)
    return result


def kabsch(rest: np.ndarray, current: np.ndarray, weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Rotations best taking ``rest`` vectors ``(..., n, 3)`` onto ``current`` (least squares),
    and the remaining sum of squared distances ``(...)``.

    >>> r = axis_angle_matrix(np.array([0.0, 1.0, 0.0]), np.array(0.3))
    >>> rest = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    >>> fit, residual = kabsch(rest, rest @ r.T)
    >>> bool(np.allclose(fit, r)), bool(residual < 1e-12)
    (True, True)
    """
    w = np.ones(current.shape[:-1]) if weights is None else weights
    correlation = np.einsum("...n,...ni,...nj->...ij", w, current, np.broadcast_to(rest, current.shape))
    u, singular, vt = np.linalg.svd(correlation)
    det = np.sign(np.linalg.det(u @ vt))
    det = np.where(det == 0, 1.0, det)
    d = np.ones(singular.shape)
    d[..., 2] = det
    rotation = (u * d[..., None, :]) @ vt
    total = np.einsum("...n,...ni,...ni->...", w, current, current) + np.einsum(
        "...n,...ni,...ni->...", w, np.broadcast_to(rest, current.shape), np.broadcast_to(rest, current.shape))
    residual = np.maximum(total - 2 * np.sum(singular * d, axis=-1), 0.0)
    return rotation, residual


def twist_angle(axis: np.ndarray, source: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angle about unit ``axis`` from ``source`` to ``target`` (both projected off the axis),
    and how well defined it is (0..1: the smaller of the two vectors' sines to the axis).

    >>> angle, defined = twist_angle(np.array([0.0, 0, 1]), np.array([1.0, 0, 0]), np.array([0.0, 1, 1]))
    >>> round(float(np.degrees(angle)), 6), round(float(defined), 6)
    (90.0, 0.707107)
    """
    s = source - np.sum(source * axis, axis=-1, keepdims=True) * axis
    t = target - np.sum(target * axis, axis=-1, keepdims=True) * axis
    angle = np.arctan2(np.sum(np.cross(s, t) * axis, axis=-1), np.sum(s * t, axis=-1))
    sine_s = np.linalg.norm(s, axis=-1) / np.maximum(np.linalg.norm(source, axis=-1), 1e-12)
    sine_t = np.linalg.norm(t, axis=-1) / np.maximum(np.linalg.norm(target, axis=-1), 1e-12)
    return angle, np.minimum(sine_s, sine_t)


def determinant_3x3(m: np.ndarray) -> np.ndarray:
    """Determinants of ``(..., 3, 3)`` matrices, written out (cheaper than a batched LU)."""
    return (m[..., 0, 0] * (m[..., 1, 1] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 1])
            - m[..., 0, 1] * (m[..., 1, 0] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 0])
            + m[..., 0, 2] * (m[..., 1, 0] * m[..., 2, 1] - m[..., 1, 1] * m[..., 2, 0]))


def symmetric_eigenvalues_3x3(a: np.ndarray) -> np.ndarray:
    """Eigenvalues ``(..., 3)``, largest first, of symmetric ``(..., 3, 3)`` matrices in
    closed form (the trigonometric solution of the characteristic cubic).

    >>> symmetric_eigenvalues_3x3(np.diag([1.0, 3.0, 2.0])).round(9).tolist()
    [3.0, 2.0, 1.0]
    """
    q = np.trace(a, axis1=-2, axis2=-1) / 3
    off = a[..., 0, 1] ** 2 + a[..., 0, 2] ** 2 + a[..., 1, 2] ** 2
    p = np.sqrt(((a[..., 0, 0] - q) ** 2 + (a[..., 1, 1] - q) ** 2 + (a[..., 2, 2] - q) ** 2 + 2 * off) / 6)
    safe = np.where(p > 0, p, 1.0)
    b = (a - q[..., None, None] * np.eye(3)) / safe[..., None, None]
    phi = np.arccos(np.clip(determinant_3x3(b) / 2, -1.0, 1.0)) / 3
    largest = q + 2 * p * np.cos(phi)
    smallest = q + 2 * p * np.cos(phi + 2 * np.pi / 3)
    return np.stack([largest, 3 * q - largest - smallest, smallest], axis=-1)


def kabsch_residual(rest: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The remaining sum of squared distances of :func:`kabsch`, without the rotation:
    singular values from the closed-form eigenvalues of ``MᵀM``, several times cheaper
    than a batched SVD.

    >>> rest = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    >>> r = axis_angle_matrix(np.array([0.0, 1.0, 0.0]), np.array(0.3))
    >>> bool(kabsch_residual(rest, rest @ r.T) < 1e-9), bool(kabsch_residual(rest, rest * [1, 1, -1]) > 1.0)
    (True, True)
    """
    rest = np.broadcast_to(rest, current.shape)
    correlation = np.einsum("...ni,...nj->...ij", current, rest)
    gram = np.swapaxes(correlation, -1, -2) @ correlation
    singular = np.sqrt(np.maximum(symmetric_eigenvalues_3x3(gram), 0.0))
    # A reflection cannot be undone by a rotation: the smallest singular value counts against.
    sign = np.where(determinant_3x3(correlation) < 0, -1.0, 1.0)
    trace = singular[..., 0] + singular[..., 1] + sign * singular[..., 2]
    total = np.einsum("...ni,...ni->...", current, current) + np.einsum("...ni,...ni->...", rest, rest)
    return np.maximum(total - 2 * trace, 0.0)


def accumulate_depths(bone_depths: np.ndarray, parents: np.ndarray, root_depth: np.ndarray) -> np.ndarray:
    """Joint depths ``(frames, joints)`` from each bone's depth difference, root to leaves.

    >>> accumulate_depths(np.array([[0.0, 2.0, -1.0]]), np.array([-1, 0, 1]), np.array([[5.0]])).tolist()
    [[5.0, 7.0, 6.0]]
    """
    depth = np.zeros(bone_depths.shape)
    depth[:, parents < 0] = root_depth
    for joint in np.flatnonzero(parents >= 0):  # parents come first; each step covers every frame
        depth[:, joint] = depth[:, parents[joint]] + bone_depths[:, joint]
    return depth


def depth_magnitudes(bone_xy: np.ndarray, pixel_lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Taylor's ``|dZ| = sqrt(L² - |d|²)`` per bone ``(frames, joints)``, and where the
    radicand was negative (the bone drawn longer than its length: clamped to 0).

    >>> mag, clamped = depth_magnitudes(np.array([[[3.0, 0.0], [6.0, 0.0]]]), np.array([5.0, 5.0]))
    >>> mag.tolist(), clamped.tolist()
    ([[4.0, 0.0]], [[False, True]])
    """
    radicand = pixel_lengths**2 - np.sum(bone_xy**2, axis=-1)
    clamped = radicand < -ROUNDING * pixel_lengths**2
    return np.sqrt(np.maximum(radicand, 0.0)), clamped
