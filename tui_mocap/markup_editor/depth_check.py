"""The live 3D check of the mark-up: this frame's reconstruction, fast enough for every edit.

Three answers of growing reach. :func:`frame_pose` rebuilds one frame from its marks with
the last solve's lengths and signs, the user's signs and typed depths on top, in well under
a millisecond, so a flipped bone moves at once. After an edit, :func:`solve_window` solves
the frames around the edited one (``WINDOW_HALF`` each side) with the same reconstruction,
started from the last whole-clip solve (its signs, lengths and scale, in one pass), and
splices them into the last solve; then
:func:`solve_clip` solves the whole clip as writing the BVH does (seconds on a long clip).
Both run in the background on a snapshot; ``ClipCheck.span`` says which the view shows.

The solve also keeps the root's path over the clip, from the points it was given: with the
camera's motion taken out, the root travels over the ground as the animal did; as filmed,
a subject the camera followed stays on the spot.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..annotation.markup import Markup
from ..annotation.sides import sides_note
from ..reconstruction.from_points import Reconstruction
from ..workflows import ProjectSnapshot, ProjectWorkflowError, Stabilized, reconstruct_project


WHOLE_CLIP = "whole clip"
WINDOW_HALF = 30  # frames solved each side of an edited frame before the whole clip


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
    scale: float | None = None  # pixels per unit of length the solve used (a window keeps the clip's)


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
    span: str = WHOLE_CLIP  # which frames were solved: "whole clip" or "window 31-91" (the app's 1-based frames)


def clip_depth(result: Reconstruction, parents: np.ndarray, steadied: bool, names: list[str] | None = None) -> ClipDepth:
    """What the 3D check keeps of a whole-clip reconstruction; ``names`` (the skeleton's
    joints) for the sentence about pairs of limbs without a side."""
    lengths = np.nan_to_num(result.lengths) * result.scale
    root = int(np.flatnonzero(parents < 0)[0])
    note = None if result.body_model is None or names is None else sides_note(result.body_model.sides, names)
    return ClipDepth(result.signs.copy(), result.doubtful.copy(), lengths, len(parents), result.positions[:, root].copy(),
                     steadied, note, float(result.scale))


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


def window_rows(frame: int, frames: int, half: int = WINDOW_HALF) -> slice:
    """The rows solved around ``frame``: ``half`` each side, shifted inwards at the clip's
    ends so the window keeps its width.

    >>> window_rows(60, 1000), window_rows(3, 1000), window_rows(990, 1000), window_rows(5, 20)
    (slice(30, 91, None), slice(0, 61, None), slice(939, 1000, None), slice(0, 20, None))
    """
    width = min(2 * half + 1, frames)
    start = min(max(frame - half, 0), frames - width)
    return slice(start, start + width)


def window_span(rows: slice) -> str:
    """What the view says it shows, in the app's 1-based frame numbers.

    >>> window_span(slice(30, 91))
    'window 31-91'
    """
    return f"window {rows.start + 1}-{rows.stop}"


def base_for(clip: ClipDepth | None, frames: int, joints: int) -> ClipDepth | None:
    """The last solve, when it is of this clip's frames and skeleton (else a window starts afresh)."""
    if clip is None or clip.joints != joints or clip.signs.shape[0] != frames:
        return None
    return clip


def spliced(base: ClipDepth | None, window: ClipDepth, rows: slice, frames: int) -> ClipDepth:
    """``window`` (a solve of ``rows`` only) written into the last solve of the clip: its
    signs and doubts on those rows, its lengths throughout; the root's path keeps the last
    solve's, the window's moved onto it (each solve puts its own origin under the root).
    Without a last solve the other rows have no signs (drawn towards the camera) and no path.

    >>> one = lambda n, s: ClipDepth(np.full((n, 1), s, np.int8), np.zeros((n, 1), bool), np.ones(1), 1,
    ...                              np.arange(n * 3.0).reshape(n, 3))
    >>> whole = spliced(one(4, -1), one(2, 1), slice(1, 3), 4)
    >>> whole.signs[:, 0].tolist(), whole.root_path[1].tolist()
    ([-1, 1, 1, -1], [3.0, 4.0, 5.0])
    >>> spliced(None, one(2, 1), slice(1, 3), 4).signs[:, 0].tolist()
    [0, 1, 1, 0]
    """
    if base is None:
        signs, unsure = np.zeros((frames, window.joints), np.int8), np.zeros((frames, window.joints), bool)
        path = np.full((frames, 3), np.nan)
        path[rows] = window.root_path
    else:
        signs, unsure, path = base.signs.copy(), base.unsure.copy(), base.root_path.copy()
        offset = path[rows] - window.root_path
        finite = np.isfinite(offset).all(axis=1)
        path[rows] = window.root_path + (np.median(offset[finite], axis=0) if finite.any() else 0.0)
    signs[rows], unsure[rows] = window.signs, window.unsure
    return ClipDepth(signs, unsure, window.pixel_lengths, window.joints, path, window.steadied, window.sides_note,
                     window.scale if base is None else base.scale)


def solve_window(snapshot: ProjectSnapshot, frame: int, last: ClipDepth | None, half: int = WINDOW_HALF) -> ClipCheck:
    """The rows around ``frame`` solved as :func:`solve_clip` solves the clip, with the
    scale and lengths of ``last`` (the last solve, when it is of this clip: a window of a
    few frames would fit its own) and its signs as the sign solve's start, in one pass
    (the whole clip's second pass is there to correct the first scale, which the window
    already has), spliced into ``last``. A window that covers the clip is the
    whole-clip solve. Safe on any thread: it reads only the snapshot and ``last``."""
    markup = snapshot.markup
    frames = markup.points.shape[0]
    rows = window_rows(frame, frames, half)
    if rows.stop - rows.start >= frames:
        return solve_clip(snapshot)
    base = base_for(last, frames, len(markup.skeleton.joints))
    fixed = {"scale": base.scale} if base is not None and base.scale and snapshot.settings.scale is None else None
    seeded = snapshot if base is None else dataclasses.replace(
        snapshot, markup=dataclasses.replace(markup, depth_signs=edge_signs(markup.depth_signs, base.signs, rows)))
    try:
        outcome = reconstruct_project(seeded, fixed, follow_camera=False, rows=rows,
                                      **window_start(base, rows))
    except ProjectWorkflowError:
        return ClipCheck(None, "", "", window_span(rows))
    skeleton = markup.skeleton
    window = clip_depth(outcome.result, skeleton.parents, outcome.steady.applied, skeleton.names)
    if base is not None:  # the seeded edges are the last solve's, doubts and all
        edges = [row - rows.start for row in (rows.start, rows.stop - 1) if 0 < row < frames - 1]
        window.unsure[edges] = base.unsure[np.array(edges, int) + rows.start]
    return ClipCheck(spliced(base, window, rows, frames), *path_note(outcome.steady), window_span(rows))


def window_start(base: ClipDepth | None, rows: slice) -> dict[str, np.ndarray]:
    """What a window takes from the last whole-clip solve: its signs on the window's rows as
    the sign solve's one start and its lengths (relative to its scale), so that the window
    weighs the signs as the clip did and only the edit moves them; nothing without one.

    >>> clip = ClipDepth(np.ones((4, 2), np.int8), np.zeros((4, 2), bool), np.array([0.0, 6.0]), 2, np.zeros((4, 3)),
    ...                  scale=2.0)
    >>> start = window_start(clip, slice(1, 3))
    >>> start["start_signs"].shape, start["lengths"].tolist()
    ((2, 2), [nan, 3.0])
    >>> window_start(None, slice(1, 3))
    {}
    """
    if base is None or not base.scale:
        return {}
    bones = base.pixel_lengths > 0
    lengths = np.where(bones, base.pixel_lengths / base.scale, np.nan)
    return {"start_signs": base.signs[rows], "lengths": lengths}


def edge_signs(user: np.ndarray, last: np.ndarray, rows: slice) -> np.ndarray:
    """The user's signs with the last solve's on the window's first and last rows where the
    user set none (not at the clip's own ends): a bone that crosses the image plane just
    outside the window is then told from the frames beyond it, as the whole clip tells it.

    >>> edge_signs(np.zeros((5, 2), np.int8), np.array([[0, 1], [0, -1], [0, 1], [0, 1], [0, -1]], np.int8),
    ...            slice(1, 4))[:, 1].tolist()
    [0, -1, 0, 1, 0]
    """
    seeded = user.copy()
    for row in (rows.start, rows.stop - 1):
        if 0 < row < len(user) - 1:
            seeded[row] = np.where(user[row] != 0, user[row], last[row])
    return seeded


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
