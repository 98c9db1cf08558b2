"""The depth signs the user set, carried forward over the clip (the "kept" depth setting),
and the frames where a bone passes near the image plane.

A bone's sign (+1 towards the camera, -1 away) is the user's. A sign the user sets is kept
on later frames until the user sets another. The children of a branching joint (a pelvis
with hips, spine and tail) instead get, on every frame the user has not pinned, the
combination of signs that keeps their configuration closest to the rest pose, so rigid
parts stay rigid when the body turns.
"""

from __future__ import annotations

from itertools import product

import numpy as np

from .geometry import kabsch_residual

MAX_RIGID_CHILDREN = 8  # 2**8 sign combinations per frame is still cheap


def kept_signs(user_signs: np.ndarray) -> np.ndarray:
    """Each bone's sign on every frame: the last sign the user set on or before that frame;
    before the first one, that first one; +1 if the user never set one.

    >>> kept_signs(np.array([[0], [0], [-1], [0], [1], [0]]))[:, 0].tolist()
    [-1, -1, -1, -1, 1, 1]
    """
    user_signs = np.asarray(user_signs, dtype=np.int8)
    frames = np.arange(user_signs.shape[0])[:, None]
    is_set = user_signs != 0
    last_set = np.maximum.accumulate(np.where(is_set, frames, -1), axis=0)
    first_set = np.where(is_set.any(axis=0), np.argmax(is_set, axis=0), 0)
    source = np.where(last_set >= 0, last_set, first_set[None, :])
    signs = np.take_along_axis(user_signs, source, axis=0)
    return np.where(signs == 0, 1, signs).astype(np.int8)


def rigid_child_signs(bone_xy: np.ndarray, magnitudes: np.ndarray, rest_bones: np.ndarray,
                      fixed: np.ndarray) -> np.ndarray:
    """Signs ``(frames, k)`` for the ``k`` child bones of one branching joint that best fit
    the rest configuration ``rest_bones (k, 3)`` by a rotation; ``fixed (frames, k)`` holds
    signs the user set (0 where free).
    """
    k = rest_bones.shape[0]
    signs = np.where(fixed != 0, fixed, 1).astype(np.int8)
    free = np.flatnonzero((fixed == 0).any(axis=1))  # frames the user pinned fully need no search
    if free.size == 0:
        return signs
    combos = np.array(list(product((1, -1), repeat=k)), dtype=np.float64)  # (C, k)
    z = combos[None, :, :] * magnitudes[free, None, :]  # (F, C, k)
    xy = np.broadcast_to(bone_xy[free, None], z.shape + (2,))
    candidates = np.concatenate([xy, z[..., None]], axis=-1)  # (F, C, k, 3)
    residual = kabsch_residual(rest_bones, candidates)
    allowed = np.all((fixed[free, None, :] == 0) | (fixed[free, None, :] == combos[None]), axis=-1)
    residual = np.where(allowed, residual, np.inf)
    signs[free] = combos[np.argmin(residual, axis=1)].astype(np.int8)
    return signs


def near_plane_passes(magnitudes: np.ndarray, pixel_lengths: np.ndarray, fraction: float) -> np.ndarray:
    """Frames where a bone passes close to the image plane: local minima of ``|dZ|`` below
    ``fraction * L``, or so steep that the plane is within one frame's change of ``|dZ|``
    (a fast bone can cross between two frames that both look far from it). A bone may
    cross the plane there, flipping its sign unnoticed, so the user should look.

    >>> m = np.array([[5.0], [1.0], [0.5], [2.0], [1.5], [1.8], [5.0]])
    >>> near_plane_passes(m, np.array([5.0]), 0.5)[:, 0].tolist()
    [False, False, True, False, True, False, False]
    """
    padded = np.pad(magnitudes, ((1, 1), (0, 0)), mode="edge")
    before, after = padded[:-2], padded[2:]
    # Strict on one side so a plateau of equal values counts once per frame at most.
    minimum = (magnitudes < before) & (magnitudes <= after) | (magnitudes <= before) & (magnitudes < after)
    steep = magnitudes < np.maximum(before - magnitudes, after - magnitudes)
    return minimum & ((magnitudes < fraction * pixel_lengths) | steep)


def resolve_signs(bone_xy: np.ndarray, magnitudes: np.ndarray, parents: np.ndarray, user_signs: np.ndarray,
                  rest_frame: int) -> tuple[np.ndarray, np.ndarray]:
    """Signs ``(frames, joints)`` for every bone (0 for the root) and which bones' signs were
    chosen for rigidity (children of branching joints) rather than kept.
    """
    user_signs = np.asarray(user_signs, dtype=np.int8)
    signs = kept_signs(user_signs)
    signs[:, parents < 0] = 0
    rigid = np.zeros(parents.shape[0], dtype=bool)
    for joint in range(parents.shape[0]):
        children = np.flatnonzero(parents == joint)
        if not 2 <= children.size <= MAX_RIGID_CHILDREN:
            continue
        rest = np.concatenate([bone_xy[rest_frame, children], (signs[rest_frame, children] * magnitudes[rest_frame, children])[:, None]], axis=1)
        signs[:, children] = rigid_child_signs(bone_xy[:, children], magnitudes[:, children], rest, user_signs[:, children])
        rigid[children] = True
    return signs, rigid
