"""The live 3D check of the mark-up: this frame's reconstruction, fast enough for every edit.

The whole clip is solved now and then (:func:`solve_clip`, the same reconstruction writing
the BVH runs, seconds on a long clip: run it in the background on a snapshot); between solves, :func:`frame_pose` rebuilds one frame from its marks
with the clip's scale, lengths and signs, the user's signs and typed depths on top, in
well under a millisecond, so a flipped bone moves at once.

The solve also keeps the root's path over the clip, from the points it was given: with the
camera's motion taken out, the root travels over the ground as the animal did; as filmed,
a subject the camera followed stays on the spot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..annotation.markup import Markup
from ..annotation.sides import sides_note
from ..reconstruction.from_points import Reconstruction
from ..workflows import ProjectSnapshot, ProjectWorkflowError, Stabilized, reconstruct_project


@dataclass(frozen=True)
class ClipDepth:
    """What the last whole-clip solve decided."""

    signs: np.ndarray  # (frames, joints) int8
    unsure: np.ndarray  # (frames, joints) bool: the other sign would cost little
    pixel_lengths: np.ndarray  # (joints,) bone lengths in image pixels (0 for the root)
    joints: int
    root_path: np.ndarray  # (frames, 3) the root's positions, axes as FramePose's
    steadied: bool = False  # root_path has the camera's motion taken out
    sides_note: str | None = None  # pairs of limbs with no known left and right, and how to set them


@dataclass(frozen=True)
class FramePose:
    positions: np.ndarray  # (joints, 3) X right, Y up, Z towards the camera, image pixels; NaN where unmarked
    unsure: np.ndarray  # (joints,) bool: the bone into this joint has an uncertain sign


@dataclass(frozen=True)
class ClipCheck:
    """A whole-clip solve for the 3D check and what the root's path is drawn from."""

    clip: ClipDepth | None  # None while the clip cannot be solved (no frame has every joint yet)
    subtitle: str  # a few words under the view
    note: str  # the whole story, for its tooltip


def clip_depth(result: Reconstruction, parents: np.ndarray, steadied: bool, names: list[str] | None = None) -> ClipDepth:
    """What the 3D check keeps of a whole-clip reconstruction; ``names`` (the skeleton's
    joints) for the sentence about pairs of limbs without a side."""
    lengths = np.nan_to_num(result.lengths) * result.scale
    root = int(np.flatnonzero(parents < 0)[0])
    note = None if result.body_model is None or names is None else sides_note(result.body_model.sides, names)
    return ClipDepth(result.signs.copy(), result.doubtful.copy(), lengths, len(parents), result.positions[:, root].copy(),
                     steadied, note)


def solve_inputs(markup: Markup, *project_state: object) -> bytes:
    """Everything a whole-clip solve reads from the mark-up and ``project_state`` (the
    project's settings, stabilisation and grabbed frames), as bytes: when
    they change, the 3D check solves the clip again. The skeleton counts whole (names,
    parents, lengths, bends, sides); ``source`` does too, since accepting a suggestion
    changes only it and brings the point into the solve."""
    arrays = (markup.points, markup.visibility, markup.source, markup.depth_signs, markup.typed_depth)
    return b"".join(array.tobytes() for array in arrays) + repr(
        (markup.skeleton, *project_state)).encode()


def solve_clip(snapshot: ProjectSnapshot) -> ClipCheck:
    """The whole clip solved as writing the BVH solves it, with the camera's motion from
    the cache only: following it reads the whole source, which writing the BVH does with a
    progress bar. Safe on any thread: it reads only the snapshot."""
    try:
        outcome = reconstruct_project(snapshot, follow_camera=False)
    except ProjectWorkflowError:
        return ClipCheck(None, "", "")
    steady = outcome.steady
    skeleton = snapshot.markup.skeleton
    return ClipCheck(clip_depth(outcome.result, skeleton.parents, steady.applied, skeleton.names), *path_note(steady))


def path_note(steady: Stabilized) -> tuple[str, str]:
    """The subtitle and tooltip saying what the root's path is drawn from.

    >>> path_note(Stabilized(np.zeros((1, 1, 2)), False, ["camera motion not taken out: not computed yet"], pending=True))[0]
    'path as filmed: camera not followed yet'
    """
    if steady.applied:
        subtitle = "root path steadied"
    elif steady.pending:
        subtitle = "path as filmed: camera not followed yet"
    else:
        subtitle = "root path as filmed"
    return subtitle, "; ".join(steady.notes) + ("; writing the BVH (w) follows the camera" if steady.pending else "")


def root_trail(clip: ClipDepth | None, frame: int, joints: int) -> np.ndarray | None:
    """The root's path over the whole clip ``(frames, 3)``, moved so that this frame's root
    sits at the origin as in :func:`frame_pose`; None before a solve of this skeleton.

    >>> clip = ClipDepth(np.zeros((3, 1), np.int8), np.zeros((3, 1), bool), np.zeros(1), 1,
    ...                  np.array([[0.0, 0, 0], [5, 1, 0], [10, 0, 0]]))
    >>> root_trail(clip, 1, 1)[:, 0].tolist()
    [-5.0, 0.0, 5.0]
    """
    if clip is None or clip.joints != joints or not 0 <= frame < len(clip.root_path):
        return None
    path = clip.root_path[np.isfinite(clip.root_path).all(axis=1)]
    if len(path) < 2 or not np.isfinite(clip.root_path[frame]).all():
        return None
    return path - clip.root_path[frame]


def _user_sign(markup: Markup, frame: int) -> np.ndarray:
    """Per joint the sign the user last set at or before ``frame`` (0: none)."""
    chosen = markup.depth_signs[: frame + 1]
    is_set = chosen != 0
    last = np.where(is_set.any(axis=0), chosen.shape[0] - 1 - np.argmax(is_set[::-1], axis=0), -1)
    return np.where(last >= 0, chosen[np.maximum(last, 0), np.arange(chosen.shape[1])], 0)


def frame_pose(markup: Markup, frame: int, clip: ClipDepth | None) -> FramePose:
    """One frame in 3D from its marks (see the module's description).

    >>> from tui_mocap.annotation.markup import empty_markup
    >>> from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
    >>> m = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a", 1.0))), 1)
    >>> m.points[0] = [[0, 0], [3, 0]]; m.visibility[0] = 1; m.depth_signs[0, 1] = -1
    >>> clip = ClipDepth(np.zeros((1, 2), np.int8), np.zeros((1, 2), bool), np.array([0.0, 5.0]), 2, np.zeros((1, 3)))
    >>> frame_pose(m, 0, clip).positions[1].tolist()
    [3.0, 0.0, -4.0]
    """
    definition = markup.skeleton
    parents = definition.parents
    points = np.where(markup.used[frame][:, None], markup.points[frame], np.nan)
    xy = np.stack([points[:, 0], -points[:, 1]], axis=-1)
    root = int(np.flatnonzero(parents < 0)[0])
    xy = xy - np.nan_to_num(xy[root])
    bone_xy = xy - xy[parents.clip(0)]
    projected = np.linalg.norm(bone_xy, axis=-1)
    usable = clip is not None and clip.joints == len(definition.joints) and frame < clip.signs.shape[0]
    if usable:
        lengths = clip.pixel_lengths
        signs = clip.signs[frame].astype(np.int8).copy()
        unsure = clip.unsure[frame].copy()
    else:
        # No solve yet: the frame's own scale (its longest bone for its relative length).
        relative = np.nan_to_num(definition.lengths, nan=0.0)
        ratios = np.where(relative > 0, projected / np.where(relative > 0, relative, 1.0), np.nan)
        scale = np.nanmax(ratios) if np.isfinite(ratios).any() else 1.0
        lengths = np.where(relative > 0, relative * scale, np.nan_to_num(projected))
        signs = np.ones(len(parents), np.int8)
        unsure = np.zeros(len(parents), bool)
    # The solve already carried the user's signs through the clip; before one exists, a sign
    # holds from the frame it was set on.
    user = markup.depth_signs[frame] if usable else _user_sign(markup, frame)
    signs = np.where(user != 0, user, np.where(signs == 0, 1, signs))
    unsure &= user == 0
    depth = signs * np.sqrt(np.maximum(lengths**2 - np.nan_to_num(projected) ** 2, 0.0))
    typed = markup.typed_depth[frame]
    scale = lengths / np.where(np.nan_to_num(definition.lengths) > 0, definition.lengths, np.nan)
    depth = np.where(np.isfinite(typed) & np.isfinite(scale), typed * np.nan_to_num(scale), depth)
    z = np.zeros(len(parents))
    for joint in np.flatnonzero(parents >= 0):  # one frame: a short loop over joints
        z[joint] = z[parents[joint]] + depth[joint]
    positions = np.concatenate([xy, z[:, None]], axis=-1)
    positions[~markup.used[frame]] = np.nan
    unsure &= (parents >= 0) & markup.used[frame]
    return FramePose(positions, unsure)


def shown_sign(markup: Markup, frame: int, joint: int, clip: ClipDepth | None) -> int:
    """The depth sign the 3D check shows for the bone into ``joint`` on ``frame``: +1 when
    the joint is nearer the camera than its parent, -1 farther, 0 when it cannot tell (the
    root, or an end without a point)."""
    parent = int(markup.skeleton.parents[joint])
    if parent < 0:
        return 0
    positions = frame_pose(markup, frame, clip).positions
    if not np.isfinite(positions[[joint, parent], 2]).all():
        return 0
    return 1 if positions[joint, 2] >= positions[parent, 2] else -1


def next_unsure(clip: ClipDepth | None, markup: Markup, frame: int, joint: int) -> tuple[int, int] | None:
    """The next (frame, joint), after the given one and wrapping round, whose bone's sign
    is uncertain and not set by the user: a spell checker's next word."""
    if clip is None or clip.joints != len(markup.skeleton.joints):
        return None
    candidates = clip.unsure & (markup.depth_signs == 0) & markup.used
    flat = np.flatnonzero(candidates.ravel())
    if flat.size == 0:
        return None
    here = frame * clip.joints + joint
    after = flat[flat > here]
    chosen = int(after[0] if after.size else flat[0])
    return divmod(chosen, clip.joints)
