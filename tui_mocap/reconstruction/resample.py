"""A motion reconstructed from irregularly grabbed frames, written at the source's frame rate.

Frames grabbed by k-means (source frames 20, 24, 25, 27, ...) are not evenly spaced; a BVH
has one frame time. The motion is laid on the source's timeline at the largest step that
holds every grabbed frame (the greatest common divisor of the gaps: every k-th frame stays
every k-th frame, irregular grabs give the source rate), and the frames in between are
interpolated, and flagged so.

The interpolation is done on the reconstructed rotations, not on the 2D points: a straight
line between two drawings of a turning bone is shorter than the bone, and the depth solver
would read the shortening as the bone turning towards the camera. Each joint's rotation is
interpolated as a quaternion (slerp, the shortest way round; Euler angles interpolated one
by one take detours and break at gimbal lock), positions linearly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import reduce
from math import gcd

import numpy as np

from ..motion import Motion
from ..rotations import euler_to_matrix, matrix_to_euler_continuous


@dataclass(frozen=True)
class Resampled:
    motion: Motion
    source_frames: np.ndarray  # (frames,) the source frame index of each frame written
    interpolated: np.ndarray  # (frames,) bool: not a grabbed frame, interpolated between two
    notes: list[str] = field(default_factory=list)

    @property
    def interpolated_count(self) -> int:
        return int(self.interpolated.sum())


def timeline_step(source_indices: Sequence[int]) -> int:
    """The largest step between source frames that lands on every grabbed frame.

    >>> timeline_step([20, 24, 25, 27]), timeline_step([0, 4, 8, 16]), timeline_step([7])
    (1, 4, 1)
    """
    gaps = np.diff(np.asarray(source_indices, np.int64))
    return int(reduce(gcd, gaps.tolist(), 0)) or 1


def matrix_to_quaternion(matrices: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` rotation matrices to unit quaternions ``(..., 4)`` as (w, x, y, z).

    >>> matrix_to_quaternion(np.eye(3)).tolist()
    [1.0, 0.0, 0.0, 0.0]
    """
    m = np.asarray(matrices, np.float64)
    trace = np.stack([1 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2], 1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
                      1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2], 1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2]], -1)
    q = np.sqrt(np.maximum(trace, 0.0)) / 2
    signs = np.stack([np.ones(m.shape[:-2]), np.sign(m[..., 2, 1] - m[..., 1, 2]), np.sign(m[..., 0, 2] - m[..., 2, 0]),
                      np.sign(m[..., 1, 0] - m[..., 0, 1])], -1)
    q = q * np.where(signs == 0, 1.0, signs)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` (w, x, y, z) to ``(..., 3, 3)`` matrices."""
    w, x, y, z = np.moveaxis(np.asarray(q, np.float64), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical interpolation ``(..., 4)`` from ``q0`` to ``q1`` the short way round,
    ``t (...)`` in 0..1.

    >>> half = slerp(np.array([1.0, 0, 0, 0]), np.array([0.0, 0, 0, 1]), np.array(0.5))
    >>> np.round(half, 6).tolist()  # half of 180 degrees about Z
    [0.707107, 0.0, 0.0, 0.707107]
    """
    dot = np.sum(q0 * q1, axis=-1)
    q1 = np.where(dot[..., None] < 0, -q1, q1)
    dot = np.clip(np.abs(dot), -1.0, 1.0)
    angle = np.arccos(dot)
    t = np.asarray(t, np.float64)[..., None]
    sine = np.sin(angle)[..., None]
    close = sine < 1e-6  # nearly the same rotation: a straight blend is exact enough
    safe = np.where(close, 1.0, sine)
    a = np.where(close, 1 - t, np.sin((1 - t) * angle[..., None]) / safe)
    b = np.where(close, t, np.sin(t * angle[..., None]) / safe)
    blended = a * q0 + b * q1
    return blended / np.linalg.norm(blended, axis=-1, keepdims=True)


def _brackets(known: np.ndarray, wanted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each wanted index: the known row at or before it, and how far towards the next (0..1)."""
    after = np.clip(np.searchsorted(known, wanted, side="right"), 1, known.size - 1) if known.size > 1 else np.zeros(wanted.size, int)
    if known.size == 1:
        return np.zeros(wanted.size, int), np.zeros(wanted.size)
    before = after - 1
    t = np.clip((wanted - known[before]) / (known[after] - known[before]), 0.0, 1.0)
    last = t == 1.0  # on the later known frame itself: take it as it is
    before, t = np.where(last, after, before), np.where(last, 0.0, t)
    return before, t


def _rotation_groups(motion: Motion) -> tuple[dict[str, list[list[int]]], list[int]]:
    """Columns of each joint's three rotation channels by Euler order, and all other columns."""
    groups: dict[str, list[list[int]]] = {}
    others: list[int] = []
    starts = motion.skeleton.channel_starts
    for joint, spec in enumerate(motion.skeleton.joints):
        columns = [int(starts[joint]) + k for k in range(len(spec.channels))]
        rotation = [(c, name[0].upper()) for c, name in zip(columns, spec.channels) if name.lower().endswith("rotation")]
        if len(rotation) == 3:
            groups.setdefault("".join(axis for _, axis in rotation), []).append([c for c, _ in rotation])
        else:
            others.extend(c for c, _ in rotation)
        others.extend(c for c, name in zip(columns, spec.channels) if not name.lower().endswith("rotation"))
    return groups, others


def resample_motion(motion: Motion, at: Sequence[int], wanted: Sequence[int]) -> Motion:
    """``motion``'s frames, taken at source frames ``at`` (increasing), interpolated to the
    source frames ``wanted``: rotations by slerp, everything else linearly."""
    known = np.asarray(at, np.float64)
    target = np.asarray(wanted, np.float64)
    before, t = _brackets(known, target)
    after = np.minimum(before + 1, known.size - 1)
    values = motion.values
    result = np.empty((target.size, values.shape[1]))
    groups, others = _rotation_groups(motion)
    if others:
        result[:, others] = (1 - t[:, None]) * values[before][:, others] + t[:, None] * values[after][:, others]
    for order, joints in groups.items():
        columns = np.asarray(joints)  # (joints, 3)
        quaternions = matrix_to_quaternion(euler_to_matrix(values[:, columns], order))  # (frames, joints, 4)
        blended = slerp(quaternions[before], quaternions[after], np.broadcast_to(t[:, None], (target.size, len(joints))))
        angles = matrix_to_euler_continuous(quaternion_to_matrix(blended), order)
        exact = t == 0  # grabbed frames keep their own numbers (and their own Euler branch)
        angles[exact] = values[before[exact]][:, columns]
        for slot, cols in enumerate(joints):
            result[:, cols] = angles[:, slot]
    return Motion(motion.skeleton, result, motion.frame_time, list(motion.warnings), motion.source, motion.format)


def at_source_rate(motion: Motion, source_indices: Sequence[int], source_fps: float | None) -> Resampled:
    """``motion`` (one frame per grabbed frame, at ``source_indices``) on the source's
    timeline: regular grabs stay as they are (frame time = step / fps), irregular ones get
    the frames between them interpolated and a note saying how many.

    >>> from tui_mocap.skeleton import Joint, Skeleton
    >>> skeleton = Skeleton([Joint("root", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"))], [])
    >>> grabbed = Motion(skeleton, np.array([[0, 0, 0, 0, 0, 0], [3.0, 0, 0, 90, 0, 0], [4.0, 0, 0, 90, 0, 0]]))
    >>> out = at_source_rate(grabbed, [20, 23, 24], 30.0)
    >>> out.source_frames.tolist(), out.interpolated.tolist()
    ([20, 21, 22, 23, 24], [False, True, True, False, False])
    >>> out.motion.values[:, [0, 3]].round(3).tolist()
    [[0.0, 0.0], [1.0, 30.0], [2.0, 60.0], [3.0, 90.0], [4.0, 90.0]]
    """
    indices = np.asarray(source_indices, np.int64)
    if indices.size != motion.frame_count:
        raise ValueError(f"{motion.frame_count} frames but {indices.size} source frame indices")
    if indices.size and np.any(np.diff(indices) <= 0):
        raise ValueError("source frame indices must increase")
    fps = source_fps if source_fps and source_fps > 0 else None
    step = timeline_step(indices.tolist())
    if indices.size < 2 or np.all(np.diff(indices) == step):
        frame_time = step / fps if fps else motion.frame_time
        same = Motion(motion.skeleton, motion.values, frame_time, list(motion.warnings), motion.source, motion.format)
        return Resampled(same, indices, np.zeros(indices.size, bool))
    wanted = np.arange(indices[0], indices[-1] + 1, step)
    resampled = resample_motion(motion, indices, wanted)
    resampled.frame_time = step / fps if fps else motion.frame_time
    interpolated = ~np.isin(wanted, indices)
    rate = f"{1 / resampled.frame_time:.4g} fps" + (" (the source's rate)" if step == 1 else f" (every {step}th source frame)")
    note = (f"{int(interpolated.sum())} of {wanted.size} frames interpolated between the grabbed frames "
            f"(rotations by slerp), to write the irregularly grabbed frames at {rate}")
    resampled.warnings.append(note)
    return Resampled(resampled, wanted, interpolated, [note])
