"""The motion as glTF animation tracks: each joint's local rotation as unit quaternions
(from the forward kinematics' rotation matrices, all frames at once) and the local
translation of every joint with position channels (the root's, usually), in metres.

A track that holds one value over the whole take is written as one key, which a LINEAR
sampler holds for the whole animation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...kinematics import local_transforms
from ...motion import Motion
from ...skeleton import POSITION_CHANNELS, ROTATION_CHANNELS


@dataclass(frozen=True)
class Track:
    node: int  # the joint's node (joints come first, in the skeleton's order)
    path: str  # "rotation" (x, y, z, w) or "translation"
    values: np.ndarray  # (keys, 4 | 3) float32; keys = the frame count, or 1 for a constant track


def matrices_to_quaternions(matrices: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` rotation matrices to ``(..., 4)`` unit quaternions ``(x, y, z, w)``,
    each from its largest component (no loss of precision near 180 degrees).

    >>> half_turn_about_z = np.diag([-1.0, -1.0, 1.0])
    >>> matrices_to_quaternions(np.stack([np.eye(3), half_turn_about_z])).round(6).tolist()
    [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0]]
    """
    m = np.asarray(matrices, dtype=np.float64)
    entries = np.ascontiguousarray(m.reshape(-1, 9).T)  # entry-major: each of the 9 entries one contiguous row
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = entries
    trace = m00 + m11 + m22
    # 4 q_k^2 - 1 for k = x, y, z, w.
    squares = np.stack([2 * m00 - trace, 2 * m11 - trace, 2 * m22 - trace, trace])
    largest = np.argmax(squares, axis=0)
    out = np.empty((4, entries.shape[1]))
    for k in range(4):  # each matrix read off from its largest component
        rows = np.flatnonzero(largest == k)
        if rows.size:
            out[:, rows] = _read_off(entries[:, rows], k, np.sqrt(1 + squares[k, rows]))
    out /= np.sqrt(np.einsum("kn,kn->n", out, out))
    return out.T.reshape(m.shape[:-2] + (4,))


def _read_off(entries: np.ndarray, k: int, twice: np.ndarray) -> np.ndarray:
    """``(4, n)`` quaternion components (x, y, z, w) of matrices given entry-major ``(9, n)``,
    read off from component ``k`` (``twice``: ``2 |q_k|``): the others are sums or
    differences of opposite entries divided by ``4 |q_k|``."""
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = entries
    square = twice * twice
    components = ([square, m01 + m10, m02 + m20, m21 - m12], [m01 + m10, square, m12 + m21, m02 - m20],
                  [m02 + m20, m12 + m21, square, m10 - m01], [m21 - m12, m02 - m20, m10 - m01, square])[k]
    return np.stack(components) / (2 * twice)


def continuous(quaternions: np.ndarray) -> np.ndarray:
    """``(frames, ..., 4)`` quaternions with signs flipped so each is in the hemisphere of
    the frame before (q and -q are one rotation; interpolating across the flip would spin
    the long way round), the first frame with ``w >= 0``.

    >>> continuous(np.array([[0.0, 0, 0, 1], [0, 0, 0.6, -0.8], [0, 0, -1, 0]]))[:, 2:].tolist()
    [[0.0, 1.0], [-0.6, 0.8], [-1.0, 0.0]]
    """
    q = np.asarray(quaternions, dtype=np.float64)
    if not len(q):
        return q
    first = np.where(q[:1, ..., 3:] < 0, -1.0, 1.0)
    steps = np.where(np.sum(q[1:] * q[:-1], axis=-1, keepdims=True) < 0, -1.0, 1.0)
    return q * np.concatenate([first, first * np.cumprod(steps, axis=0)])


def frame_times(frame_count: int, frame_time: float) -> np.ndarray:
    """Key times in seconds, float32 as glTF stores them.

    >>> frame_times(3, 0.5).tolist()
    [0.0, 0.5, 1.0]
    """
    return (np.arange(frame_count, dtype=np.float64) * frame_time).astype(np.float32)


def held(values: np.ndarray) -> np.ndarray:
    """``(frames, ...)`` values, or their first frame alone when every frame holds it.

    >>> held(np.ones((5, 3))).shape, held(np.arange(6.0).reshape(2, 3)).shape
    ((1, 3), (2, 3))
    """
    return values[:1] if (values == values[:1]).all() else values


def tracks(motion: Motion, metres_per_unit: float) -> list[Track]:
    """A rotation track for every joint with rotation channels and a translation track for
    every joint with position channels (a position channel replaces its OFFSET axis)."""
    skeleton = motion.skeleton
    if motion.frame_count == 0:
        return []
    rotations, translations = local_transforms(skeleton, motion.values)
    rotating = [j for j, joint in enumerate(skeleton.joints) if any(c in ROTATION_CHANNELS for c in joint.channels)]
    moving = [j for j, joint in enumerate(skeleton.joints) if any(c in POSITION_CHANNELS for c in joint.channels)]
    quaternions = continuous(matrices_to_quaternions(rotations[:, rotating])).astype(np.float32)
    metres = (translations[:, moving] * metres_per_unit).astype(np.float32)
    found = [Track(joint, "rotation", held(quaternions[:, n])) for n, joint in enumerate(rotating)]
    found += [Track(joint, "translation", held(metres[:, n])) for n, joint in enumerate(moving)]
    return sorted(found, key=lambda track: (track.node, track.path))
