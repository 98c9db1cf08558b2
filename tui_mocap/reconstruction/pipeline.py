"""The reconstruction's stages, in the order :func:`run` takes them:

1. points (:func:`image_marks`): absent points filled, smoothed, in X right / Y up pixels,
   and each bone's drawn vector;
2. scale and lengths (:func:`fit_scale`): pixels per unit of relative length and, when
   the clip is refined, the subject's own bone lengths from the marks (:mod:`.lengths`);
3. depth magnitudes (:func:`.geometry.depth_magnitudes`): Taylor's ``|dZ|`` per bone;
4. signs (:func:`choose_signs`): the user's carried forward ("kept") or solved over the
   clip ("auto", :mod:`.solved_signs`);
5. refinement (:func:`refine_positions`): whole-clip least squares on the marks' lines of
   sight (:mod:`.refine`), in the camera model given, fitting the lengths taken from the
   marks with the scale; with an orthographic camera and
   solved signs, the signs are chosen again with the fitted scale and the clip fitted once
   more (:func:`second_pass`);
6. pose and rig (:func:`pose_and_rig`): joint rotations and the BVH motion.

The camera goes to every stage that depends on it: the refinement fits it, and the sign
stage decides from it whether a second pass pays.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..annotation.sides import sides_note
from ..annotation.skeleton_definition import SkeletonDefinition
from ..motion import Motion
from .camera_model import CameraModel
from .geometry import accumulate_depths, depth_magnitudes
from .kept_signs import near_plane_passes, resolve_signs
from .lengths import FROM_TEMPLATE, MEASURED, SubjectLengths, length_confidence, length_groups, subject_lengths
from .options import Reconstruction, ReconstructionError, ReconstructionOptions
from .points2d import fill_absent, first_complete_frame, image_to_world, smooth_points
from .pose import local_rotations, world_rotations
from .priors import BodyModel, body_model
from .refine import refine_clip
from .rig import build_rig, rig_motion
from .scale import ScaleEstimate, estimate_scale
from .solved_signs import solve_signs

# A flag is for a sign that matters: a wrong sign on a bone this far out of the image plane
# turns it by twice as much (the depth benchmark counts wrong signs past 10 degrees too).
SIGN_MATTERS_DEGREES = 10.0
# A solved sign whose other sign costs less than this extra (the priors' units) is doubtful.
# Chosen on the development captures (two dogs, CMU 01_01, 1 px, template lengths): flags
# of 0.05, 0.2, 0.5, 1 and 2 caught 0-16%, 0-28%, 3-52%, 20-78% and 59-90% of the wrong
# signs while flagging 0-2%, 1-5%, 3-12%, 12-23% and 32-55% of the bone-frames; 0.5 is the
# largest that stays within 15% flagged.
DOUBT_MARGIN = 0.5
# A refined bone drawn longer than its fitted length by this much has its depth forced by a
# length the marks disagree with (about two of the refinement's LENGTH_SIGMA).
CONFLICT_PIXELS = 2.0


@dataclass(frozen=True)
class Marks:
    """Stage 1: the image points as the later stages use them."""

    used: np.ndarray  # (frames, joints, 2) image pixels, filled and smoothed
    filled: np.ndarray  # (frames, joints) absent points filled by interpolation
    rest_frame: int
    origin: np.ndarray  # (2,) image point of X = 0, Y = 0
    xy: np.ndarray  # (frames, joints, 2) X right, Y up, pixels about ``origin``
    bone_xy: np.ndarray  # (frames, joints, 2) each bone's drawn vector (0 for the root)
    bone_pixels: np.ndarray  # (frames, joints) each bone's drawn length (NaN for the root)
    parents: np.ndarray

    @property
    def is_bone(self) -> np.ndarray:
        return self.parents >= 0


@dataclass(frozen=True)
class Signs:
    """Stage 4: a sign per bone and frame and how sure the solve is of it."""

    signs: np.ndarray  # (frames, joints) int8, 0 for the root
    margin: np.ndarray | None  # (frames, joints) "auto": extra cost of the other sign
    rigid: np.ndarray  # (joints,) "kept": chosen for the rigidity of a branching joint's children
    elevation_degrees: float | None
    elevation_method: str
    model: BodyModel | None  # "auto": the priors' body model


@dataclass(frozen=True)
class Fit:
    """Stage 5: the refined positions (the orthographic frame's pixels) and what was fitted."""

    positions: np.ndarray
    scale: float
    lengths: np.ndarray  # relative
    distance: float | None  # pinhole: the subject's mean distance in length units


def image_marks(points: np.ndarray, definition: SkeletonDefinition, present: np.ndarray | None,
                smoothing: int) -> Marks:
    """Stage 1: ``points (frames, joints, 2)`` (NaN or ``~present`` where absent)."""
    points = np.asarray(points, dtype=np.float64)
    joints = points.shape[1]
    if joints != len(definition.joints):
        raise ReconstructionError(f"points have {joints} joints, the skeleton {len(definition.joints)}")
    present = np.isfinite(points).all(axis=-1) & (True if present is None else np.asarray(present, bool))
    rest_frame = first_complete_frame(present)
    if rest_frame is None:
        raise ReconstructionError("no frame has every joint marked; the rest pose needs one")
    filled_points, filled = fill_absent(points, present)
    used = smooth_points(filled_points, smoothing)
    parents = definition.parents
    is_bone = parents >= 0
    origin = np.array([used[rest_frame, ~is_bone][0, 0], np.max(used[..., 1])])
    xy = image_to_world(used, origin)
    bone_xy = np.where(is_bone[None, :, None], xy - xy[:, parents.clip(0)], 0.0)
    bone_pixels = np.where(is_bone[None, :], np.linalg.norm(bone_xy, axis=-1), np.nan)
    return Marks(used, filled, rest_frame, origin, xy, bone_xy, bone_pixels, parents)


def fit_scale(marks: Marks, definition: SkeletonDefinition, options: ReconstructionOptions,
              from_subject: bool) -> tuple[ScaleEstimate, SubjectLengths]:
    """Stage 2: the first scale and lengths, before any depth is known. Lengths the user
    measured set the scale when there are any; ``from_subject``: the other lengths are
    the subject's, from the marks (the template's are a prior), else the template's."""
    measured = definition.measured
    given = np.where(measured, definition.lengths, np.nan) if measured.any() and from_subject else definition.lengths
    estimate = estimate_scale(marks.bone_pixels, given, scale=options.scale, side_on_frame=options.side_on_frame)
    if not from_subject:
        source = tuple("" if p < 0 else MEASURED if m else FROM_TEMPLATE for p, m in zip(marks.parents, measured))
        return estimate, SubjectLengths(estimate.lengths, source, np.full(marks.parents.shape, -1))
    groups = length_groups(definition.names, marks.parents, definition.given_sides, definition.lengths)
    subject = subject_lengths(marks.bone_pixels, definition.lengths, measured, groups, estimate.scale)
    return ScaleEstimate(estimate.scale, subject.lengths, estimate.method), subject


def pixel_lengths(marks: Marks, scale: float, lengths: np.ndarray) -> np.ndarray:
    """Bone lengths in pixels (0 for the root)."""
    return np.where(marks.is_bone, scale * np.nan_to_num(lengths), 0.0)


def choose_signs(marks: Marks, magnitudes: np.ndarray, lengths_px: np.ndarray, definition: SkeletonDefinition,
                 options: ReconstructionOptions, user_signs: np.ndarray, scale: float,
                 previous: Signs | None = None) -> Signs:
    """Stage 4: the user's signs carried forward, or (``options.depth == "auto"``) solved
    over the clip with the user's signs and typed depths as constraints; ``previous``: an
    earlier solve to start from, with its body model."""
    if options.depth != "auto":
        signs, rigid = resolve_signs(marks.bone_xy, magnitudes, marks.parents, user_signs, marks.rest_frame)
        return Signs(signs, None, rigid, options.elevation_degrees, "not used", None)
    if previous is None:
        model = body_model(definition.names, marks.parents, definition.bends, lengths_px, definition.given_sides)
        start = options.start_signs
    else:
        model = dataclasses.replace(previous.model, lengths=lengths_px)
        start = previous.signs
    solution = solve_signs(marks.bone_xy, magnitudes, model, user_signs, _in_pixels(options.typed_depth, scale),
                           options.elevation_degrees, start=start)
    return Signs(solution.signs, solution.margin, np.zeros(marks.parents.shape[0], bool), solution.elevation_degrees,
                 solution.elevation_method, model)


def second_pass_pays(options: ReconstructionOptions, camera: CameraModel) -> bool:
    """Whether the signs are chosen again after the first fit. The first signs were chosen
    with the first scale estimate: from above no bone is ever drawn at its full length, so
    it runs low and clamps depths to zero; the fit corrects it. With a pinhole camera a
    second pass paid at 3 m but cost 2-9 degrees at 8 m, where the distance is barely
    determined, so there is none."""
    return options.depth == "auto" and not camera.is_pinhole and options.second_pass


def joint_depths(bone_depths: np.ndarray, typed_depth: np.ndarray | None, scale: float,
                 parents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the user typed a depth, and each joint's depth ``(frames, joints)`` from the
    bones' (typed ones in place; a typed root depth sets the root's)."""
    is_bone = parents >= 0
    depths, typed = _typed_or(bone_depths, typed_depth, scale)
    return typed, accumulate_depths(np.where(is_bone, depths, 0.0), parents, np.where(typed, depths, 0.0)[:, ~is_bone])


def unsure_bones(margin: np.ndarray, user_signs: np.ndarray, typed: np.ndarray, is_bone: np.ndarray) -> np.ndarray:
    """Bones whose solved sign the user should look at: the other sign costs little more,
    and the user neither set the sign nor typed the depth."""
    return (margin < DOUBT_MARGIN) & is_bone[None, :] & (user_signs == 0) & ~typed


def sign_matters(positions: np.ndarray, parents: np.ndarray) -> np.ndarray:
    """``(frames, joints)``: the bone leans more than ``SIGN_MATTERS_DEGREES`` out of the
    image plane, so the other sign would turn it visibly (False for the root).

    >>> p = np.array([[[0.0, 0, 0], [1.0, 0, 0.01], [0.0, 1.0, 1.0]]])
    >>> sign_matters(p, np.array([-1, 0, 0])).tolist()
    [[False, False, True]]
    """
    vectors = positions - positions[:, parents.clip(0)]
    length = np.maximum(np.linalg.norm(vectors, axis=-1), 1e-12)
    return (np.abs(vectors[..., 2]) / length > np.sin(np.radians(SIGN_MATTERS_DEGREES))) & (parents >= 0)[None, :]


def length_conflicts(marks: Marks, fit: Fit, free: np.ndarray) -> np.ndarray:
    """``(frames, joints)``: a refined (orthographic) bone drawn longer than its fitted
    length by more than ``CONFLICT_PIXELS``, where the user has not fixed its depth."""
    lengths = np.where(marks.is_bone, fit.scale * np.nan_to_num(fit.lengths), np.inf)
    return (np.nan_to_num(marks.bone_pixels) > lengths[None, :] + CONFLICT_PIXELS) & free


def refine_positions(positions: np.ndarray, marks: Marks, definition: SkeletonDefinition, estimate: ScaleEstimate,
                     camera: CameraModel, fixed_scale: bool, user_signs: np.ndarray,
                     typed_depth: np.ndarray | None, subject: SubjectLengths) -> Fit:
    """Stage 5: the least-squares positions (in the orthographic frame's pixels), scale,
    lengths and (pinhole) distance, starting from the sign-resolved orthographic
    ``positions``; the user's signs and typed depths are kept."""
    parents = definition.parents
    constraints = dict(user_signs=user_signs, typed_depth=typed_depth)
    fitted = np.where(subject.free, subject.group, -1)
    if not camera.is_pinhole:
        fit = refine_clip(marks.xy, positions, parents, estimate.lengths, camera, estimate.scale, fixed_scale=fixed_scale,
                          fitted_lengths=fitted, **constraints)
        return Fit(fit.positions, fit.scale, fit.lengths / fit.scale, None)
    used, origin = marks.used, marks.origin
    focal = camera.focal_pixels
    distance = focal / estimate.scale  # length units: the weak-perspective start
    centre = camera.principal_point
    depth = distance - positions[..., 2] / estimate.scale
    initial = np.stack([(used[..., 0] - centre[0]) * depth / focal, (centre[1] - used[..., 1]) * depth / focal, -depth], axis=-1)
    fit = refine_clip(used, initial, parents, estimate.lengths, camera, estimate.scale, fitted_lengths=fitted, **constraints)
    pixels = focal / fit.distance
    world = np.stack([fit.positions[..., 0] * pixels + centre[0] - origin[0], fit.positions[..., 1] * pixels + origin[1] - centre[1],
                      (fit.positions[..., 2] + fit.distance) * pixels], axis=-1)
    return Fit(world, pixels, fit.lengths, fit.distance)


def pose_and_rig(positions: np.ndarray, definition: SkeletonDefinition, rest_frame: int,
                 frame_time: float, lengths: np.ndarray | None = None) -> tuple[Motion, list[str]]:
    """Stage 6: the BVH motion of ``positions (frames, joints, 3)`` and each joint's name
    among its points; ``lengths (joints,)`` (the positions' units, NaN for the root): the
    bones' lengths in the BVH, else the rest frame's."""
    parents = definition.parents
    rest = positions[rest_frame] if lengths is None else with_lengths(positions[rest_frame], parents, lengths)
    local = local_rotations(world_rotations(positions, rest, parents), parents)
    rig = build_rig(definition, rest)
    motion = rig_motion(rig, definition, local, positions[:, parents < 0][:, 0], frame_time)
    return motion, rig.point_names


def with_lengths(pose: np.ndarray, parents: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``pose (joints, 3)`` with every bone given its length (its direction kept; a bone of
    no length or direction stays as it is), root to leaves.

    >>> with_lengths(np.array([[0.0, 0, 0], [0, 2, 0], [0, 2, 3]]), np.array([-1, 0, 1]), np.array([np.nan, 1, 1])).tolist()
    [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]]
    """
    out = pose.copy()
    for joint in np.flatnonzero(parents >= 0):  # parents come first
        bone = pose[joint] - pose[parents[joint]]
        size = np.linalg.norm(bone)
        keep = not (np.isfinite(lengths[joint]) and size > 1e-12)
        out[joint] = out[parents[joint]] + (bone if keep else bone * lengths[joint] / size)
    return out


def run(points: np.ndarray, definition: SkeletonDefinition, present: np.ndarray | None,
        options: ReconstructionOptions) -> Reconstruction:
    """The stages in order; see the module's docstring."""
    marks = image_marks(points, definition, present, options.smoothing)
    frames, joints = marks.bone_pixels.shape
    parents, is_bone = marks.parents, marks.is_bone
    camera = options.camera
    refining = options.refine or camera.is_pinhole
    # The subject's lengths are taken from the marks where the clip is refined; without a
    # refinement the template's stay. A pinhole camera's refinement keeps them in
    # proportion (refine.py): there the distance is fitted in their units.
    estimate, subject = fit_scale(marks, definition, options, refining)
    if options.lengths is not None:
        given = np.asarray(options.lengths, np.float64)
        estimate, subject = dataclasses.replace(estimate, lengths=given), dataclasses.replace(subject, lengths=given)
    lengths_px = pixel_lengths(marks, estimate.scale, estimate.lengths)
    magnitudes, clamped = depth_magnitudes(marks.bone_xy, lengths_px)
    user_signs = np.zeros((frames, joints), np.int8) if options.signs is None else np.asarray(options.signs, np.int8)
    chosen = choose_signs(marks, magnitudes, lengths_px, definition, options, user_signs, estimate.scale)
    typed, depth = joint_depths(chosen.signs * magnitudes, options.typed_depth, estimate.scale, parents)
    positions = np.concatenate([marks.xy, depth[..., None]], axis=-1)
    clamped &= is_bone[None, :] & ~typed
    if chosen.margin is not None:
        near = unsure_bones(chosen.margin, user_signs, typed, is_bone)
    else:
        near = near_plane_passes(magnitudes, lengths_px, options.near_plane_fraction)
        near &= (is_bone & ~chosen.rigid)[None, :] & (user_signs == 0) & ~typed
    fit = Fit(positions, estimate.scale, estimate.lengths, None)
    scale_method = estimate.method
    # Marks with no length between them (every point on one spot) leave nothing to fit.
    refined = refining and estimate.scale > 0
    if refined:
        # A scale the user gave, or measured on the frame the user says is side-on, is kept:
        # on a clip whose bones stay in the image plane the fit cannot tell a larger scale
        # from bones leaning out of the plane, and noise tips it that way (refine.py).
        user_scale = options.scale is not None or options.side_on_frame is not None
        # With every length fitted on its own (none measured), the scale is only their common
        # unit: fitting it too lets every length drift with it, at no cost to the marks.
        unit_only = subject.free.any() and not any(source == MEASURED for source in subject.source)
        fit = refine_positions(positions, marks, definition, estimate, camera, user_scale or unit_only, user_signs, options.typed_depth,
                               subject)
        scale_method = (estimate.method if user_scale else "least squares") + (", pinhole distance" if camera.is_pinhole else "")
        if second_pass_pays(options, camera):
            fit, chosen, near = second_pass(marks, definition, options, fit, chosen, user_signs, estimate.method, subject,
                                            estimate.scale)
        free = (user_signs == 0) & ~typed & is_bone[None, :]
        clamped = np.zeros_like(clamped) if camera.is_pinhole else length_conflicts(marks, fit, free)
    if chosen.margin is not None:
        near &= sign_matters(fit.positions, parents)
    # Refined orthographically, the BVH's bones have the lengths fitted over the clip.
    bvh_lengths = fit.scale * fit.lengths if refined and not camera.is_pinhole else None
    motion, point_names = pose_and_rig(fit.positions, definition, marks.rest_frame, options.frame_time, bvh_lengths)
    warnings = review_warnings(definition, clamped, marks.filled, near)
    unsided = None if chosen.model is None else sides_note(chosen.model.sides, definition.names)
    warnings += [unsided] if unsided else []
    motion.warnings.extend(warnings)
    return Reconstruction(motion, fit.positions, marks.used, fit.scale, scale_method, fit.lengths, marks.rest_frame,
                          chosen.signs.astype(np.int8), clamped, marks.filled, near, marks.origin, point_names, warnings,
                          chosen.margin, chosen.elevation_degrees, chosen.elevation_method, camera, fit.distance, refined,
                          subject.source, length_confidence(fit.positions, parents, subject.source, subject.group),
                          chosen.model)


def second_pass(marks: Marks, definition: SkeletonDefinition, options: ReconstructionOptions, fit: Fit, first: Signs,
                user_signs: np.ndarray, scale_method: str, subject: SubjectLengths,
                first_scale: float) -> tuple[Fit, Signs, np.ndarray]:
    """Stages 3-5 again from the first fit's scale and lengths (see :func:`second_pass_pays`);
    the scale is kept: fitting it again from its own output only adds the noise's pull on
    it a second time."""
    lengths_px = pixel_lengths(marks, fit.scale, fit.lengths)
    magnitudes, _ = depth_magnitudes(marks.bone_xy, lengths_px)
    chosen = choose_signs(marks, magnitudes, lengths_px, definition, options, user_signs, fit.scale, previous=first)
    typed, depth = joint_depths(chosen.signs * magnitudes, options.typed_depth, fit.scale, marks.parents)
    restart = np.concatenate([marks.xy, depth[..., None]], axis=-1)
    # The lengths from the marks are held near their first estimate again, not near the
    # first fit's: a bone whose sign bounces off the image plane instead of crossing it
    # fits a little longer (its depth then turns smoothly), and holding the second fit to
    # the first would add that twice.
    held = np.where(subject.free, subject.lengths * first_scale / fit.scale, fit.lengths)
    refit = refine_positions(restart, marks, definition, ScaleEstimate(fit.scale, held, scale_method),
                             options.camera, True, user_signs, options.typed_depth, subject)
    return refit, chosen, unsure_bones(chosen.margin, user_signs, typed, marks.is_bone)


def review_warnings(definition: SkeletonDefinition, clamped: np.ndarray, filled: np.ndarray, near: np.ndarray) -> list[str]:
    """One line per kind of problem: how many bones, on how many of their frames in all,
    and the first eight bones with their frames.

    >>> from ..annotation.skeleton_definition import JointSpec
    >>> d = SkeletonDefinition((JointSpec("hips"), JointSpec("knee", "hips"), JointSpec("foot", "knee")))
    >>> none = np.zeros((4, 3), bool)
    >>> review_warnings(d, none, none, np.array([[0, 0, 1], [0, 0, 1], [0, 1, 0], [0, 0, 0]], bool))
    ['2 bones whose depth sign is doubtful (the other sign explains the marks about as well), on 3 bone-frames: knee (1 frame), foot (2 frames)']
    """
    notes = []
    interpolated, held, never = filled_kinds(filled)
    for label, mask, what in (("bones drawn longer than their length (their depth is forced)", clamped, "bone"),
                              ("points absent and filled by interpolation", interpolated, "point"),
                              ("points absent before the first or after the last frame marked, held from the nearest "
                               "one (not interpolated)", held, "point"),
                              ("joints marked on no frame at all", never, "point"),
                              ("bones whose depth sign is doubtful (the other sign explains the marks about as well)", near,
                               "bone")):
        per_joint = mask.sum(axis=0)
        joints = np.flatnonzero(per_joint)
        if joints.size == 0:
            continue
        named = [f"{definition.joints[j].name} ({_frames(per_joint[j])})" for j in joints]
        notes.append(f"{joints.size} {label}, on {int(mask.sum())} {what}-frames: " + ", ".join(named[:8])
                     + (" ..." if len(named) > 8 else ""))
    return notes


def filled_kinds(filled: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The absent points ``filled`` (frames, joints) by how they were filled: interpolated
    between two marked frames, held before the first or after the last marked frame, and
    joints marked on no frame at all.

    >>> kinds = filled_kinds(np.array([[1, 1], [0, 1], [1, 1], [0, 1], [1, 1]], bool))
    >>> [kind[:, 0].astype(int).tolist() for kind in kinds]
    [[0, 0, 1, 0, 0], [1, 0, 0, 0, 1], [0, 0, 0, 0, 0]]
    >>> int(kinds[2][:, 1].sum())
    5
    """
    marked = ~filled
    after_first = np.logical_or.accumulate(marked, axis=0)
    before_last = np.logical_or.accumulate(marked[::-1], axis=0)[::-1]
    interpolated = filled & after_first & before_last
    never = filled & ~marked.any(axis=0)
    return interpolated, filled & ~interpolated & ~never, never


def _frames(count: int) -> str:
    return f"{count} frame{'' if count == 1 else 's'}"


def _in_pixels(typed_depth: np.ndarray | None, scale: float) -> np.ndarray | None:
    """The user's typed depths (length units, NaN where not typed) in pixels."""
    return None if typed_depth is None else np.asarray(typed_depth, np.float64) * scale


def _typed_or(computed: np.ndarray, typed: np.ndarray | None, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Bone depths with the user's typed ones (length units) in place, and where they are."""
    if typed is None:
        return computed, np.zeros(computed.shape, bool)
    typed = np.asarray(typed, np.float64)
    given = np.isfinite(typed)
    return np.where(given, typed * scale, computed), given
