"""Rotation matrices and Euler angles in any axis order (intrinsic, column vectors).

An order ``"ZXY"`` means ``R = Rz(a) @ Rx(b) @ Ry(c)``, as BVH's
``CHANNELS 3 Zrotation Xrotation Yrotation`` does.
"""

from __future__ import annotations

import numpy as np

AXES = "XYZ"


def axis_matrices(axis: np.ndarray | int, radians: np.ndarray) -> np.ndarray:
    """Rotation matrices about coordinate axes; broadcasting ``axis`` against ``radians``.

    >>> np.round(axis_matrices(2, np.array(np.pi / 2)) @ [1, 0, 0], 6)
    array([0., 1., 0.])
    """
    radians = np.asarray(radians, dtype=np.float64)
    e = np.eye(3)[np.asarray(axis)]  # unit axis, (..., 3)
    c = np.cos(radians)[..., None, None]
    s = np.sin(radians)[..., None, None]
    cross = np.zeros(e.shape[:-1] + (3, 3))
    cross[..., 0, 1], cross[..., 0, 2], cross[..., 1, 2] = -e[..., 2], e[..., 1], -e[..., 0]
    cross[..., 1, 0], cross[..., 2, 0], cross[..., 2, 1] = e[..., 2], -e[..., 1], e[..., 0]
    outer = e[..., :, None] * e[..., None, :]
    # Rodrigues' formula with a coordinate axis.
    return c * np.eye(3) + s * cross + (1 - c) * outer


def euler_to_matrix(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """``(..., len(order))`` angles in degrees to ``(..., 3, 3)`` matrices.

    >>> m = euler_to_matrix(np.array([90.0, 0.0, 0.0]), "ZXY")
    >>> np.round(m @ [1, 0, 0], 6)
    array([0., 1., 0.])
    """
    angles = np.radians(np.asarray(angles_deg, dtype=np.float64))
    result = np.broadcast_to(np.eye(3), angles.shape[:-1] + (3, 3)).copy()
    for slot, axis_name in enumerate(order):
        result = result @ axis_matrices(AXES.index(axis_name), angles[..., slot])
    return result


def _decompose(matrices: np.ndarray, order: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Principal Tait-Bryan angles (radians) and a gimbal-lock mask."""
    i, j, k = (AXES.index(a) for a in order)
    parity = 1.0 if (j - i) % 3 == 1 else -1.0
    sin_b = np.clip(parity * matrices[..., i, k], -1.0, 1.0)
    b = np.arcsin(sin_b)
    locked = np.abs(sin_b) > 1 - 1e-12
    a = np.arctan2(-parity * matrices[..., j, k], matrices[..., k, k])
    c = np.arctan2(-parity * matrices[..., i, j], matrices[..., i, i])
    # At gimbal lock only a combination of a and c is defined: put it all in a, c = 0.
    a_locked = np.arctan2(parity * matrices[..., k, j], matrices[..., j, j])
    a = np.where(locked, a_locked, a)
    c = np.where(locked, 0.0, c)
    return a, b, c, locked


def _follow_two_state_maps(after_0: np.ndarray, after_1: np.ndarray, start: np.ndarray) -> np.ndarray:
    """States 1.. of chains where state ``t`` is ``after_0[t]`` if state ``t - 1`` is 0, else ``after_1[t]``.

    Each step is one of four maps of {0, 1}: a constant, the identity or a flip. So a state is
    the value of the last constant map before it (or ``start``), flipped once for every flip
    since: a running maximum and a running count instead of a scan.

    >>> _follow_two_state_maps(np.array([1, 0, 1, 0], bool), np.array([0, 0, 1, 1], bool), np.array(False)).tolist()
    [True, False, True, True]
    """
    constant = after_0 == after_1
    flips = np.cumsum(after_0 & ~after_1, axis=0)
    steps = np.arange(after_0.shape[0]).reshape((-1,) + (1,) * (after_0.ndim - 1))
    last_constant = np.maximum.accumulate(np.where(constant, steps, -1), axis=0)
    at = np.maximum(last_constant, 0)
    known = last_constant >= 0
    base = np.where(known, np.take_along_axis(after_0, at, axis=0), start)
    flips_before = np.where(known, np.take_along_axis(flips, at, axis=0), 0)
    return base ^ ((flips - flips_before) % 2 == 1)


def matrix_to_euler_continuous(matrices: np.ndarray, order: str) -> np.ndarray:
    """``(frames, joints, 3, 3)`` matrices to ``(frames, joints, 3)`` degrees in ``order``.

    Each frame takes, of the two equivalent triples and their 360-degree turns, the one
    nearest the previous frame, so curves stay continuous (at gimbal lock the last angle
    is 0). This is done without a Python step per frame:

    Which of the two equivalent triples is nearest the previous frame depends only on which
    one the previous frame took (distances are taken modulo 360), so the choice is a chain of
    two-state maps, followed by :func:`_follow_two_state_maps` in a few numpy passes. The
    360-degree turns are then np.unwrap's.

    >>> angles = np.array([[[30.0, 10.0, 170.0]], [[30.0, 12.0, -170.0]]])  # (frames, joints, 3)
    >>> m = euler_to_matrix(angles, "ZXY")
    >>> np.round(matrix_to_euler_continuous(m, "ZXY")[:, 0], 6)  # -170 continues as 190
    array([[ 30.,  10., 170.],
           [ 30.,  12., 190.]])
    """
    if len(order) != 3 or len(set(order)) != 3:
        raise ValueError(f"rotation order must name three distinct axes, got {order!r}")
    a, b, c, _ = _decompose(np.asarray(matrices, dtype=np.float64), order)
    first = np.degrees(np.stack([a, b, c], axis=-1))
    second = np.degrees(np.stack([a + np.pi, np.pi - b, c + np.pi], axis=-1))
    frames = first.shape[0]
    if frames == 0:
        return first

    def wrapped(angles: np.ndarray) -> np.ndarray:
        return angles - 360.0 * np.rint(angles / 360.0)  # into [-180, 180]; rint is cheaper than %

    start_second = np.abs(wrapped(second[0])).sum(-1) < np.abs(wrapped(first[0])).sum(-1) - 1e-9
    states = np.empty(first.shape[:-1], dtype=bool)  # True: the second triple
    states[0] = start_second
    if frames > 1:
        # The four distances between consecutive frames' triples need only four wrapped
        # differences: with |w(x + 180)| = 180 - |w(x)|, the second triple (a+180, 180-b,
        # c+180) is as far from the previous second as the first from the previous first
        # ("same"), and either is as far from the other kind ("crossed").
        turn_a = np.abs(wrapped(np.diff(first[..., 0], axis=0)))
        turn_b = np.abs(wrapped(np.diff(first[..., 1], axis=0)))
        turn_c = np.abs(wrapped(np.diff(first[..., 2], axis=0)))
        sum_b = np.abs(wrapped(first[1:, ..., 1] + first[:-1, ..., 1]))
        same = turn_a + turn_b + turn_c
        crossed = 540.0 - turn_a - turn_c - sum_b
        after_first = crossed < same - 1e-9  # take the second triple after a first one
        if not start_second.any() and not after_first.any():
            states[1:] = False  # every frame keeps the principal triple: no scan needed
        else:
            states[1:] = _follow_two_state_maps(after_first, same < crossed - 1e-9, start_second)
    chosen = np.where(states[..., None], second, first)
    chosen[0] = wrapped(chosen[0])
    if frames < 2:
        return chosen
    # np.unwrap changes only curves with a step of 180 degrees or more: unwrap just those.
    curves = chosen.reshape(frames, -1)
    jumps = np.flatnonzero((np.abs(np.diff(curves, axis=0)) >= 180.0).any(axis=0) | ~np.isfinite(curves).all(axis=0))
    if jumps.size:
        curves[:, jumps] = np.unwrap(curves[:, jumps], period=360.0, axis=0)
    return chosen
