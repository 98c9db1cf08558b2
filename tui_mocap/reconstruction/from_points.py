"""2D joint points of a clip to 3D positions and a BVH motion (scaled orthographic camera).

Axes: image x is +X, image up is +Y, towards the camera is +Z. Units are source-image
pixels; ``origin`` is the image point that became X = 0, Y = 0 (the root's column in the
rest frame, and the lowest point of the clip, so the ground is near Y = 0).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..annotation.markup import Markup
from ..annotation.sides import sides_note
from ..annotation.skeleton_definition import SkeletonDefinition
from ..motion import Motion
from .auto_depth import UNSURE_MARGIN, solve_signs
from .camera_model import CameraModel
from .depth import depth_magnitudes, near_plane_passes, resolve_signs
from .priors import BodyModel, body_model
from .points2d import fill_absent, smooth_points
from .pose import local_rotations, world_rotations
from .refine import refine_clip
from .rig import build_rig, rig_motion
from .scale import ScaleEstimate, estimate_scale

NEAR_PLANE_FRACTION = 0.2  # |dZ| below 20% of the bone (within ~12 degrees of the image plane)


class ReconstructionError(ValueError):
    """The points cannot be reconstructed (e.g. no frame has every joint)."""


@dataclass(frozen=True)
class ReconstructionOptions:
    scale: float | None = None  # pixels per unit of relative length; None: estimate
    side_on_frame: int | None = None  # a frame where every bone lies in the image plane
    smoothing: int = 0  # moving-average window over frames for the 2D points (odd; 0: off)
    signs: np.ndarray | None = None  # (frames, joints) int8: +1 towards camera, -1 away, 0 not set
    typed_depth: np.ndarray | None = None  # (frames, joints): depth from the parent in length units; NaN: not set
    frame_time: float = 1 / 30
    near_plane_fraction: float = NEAR_PLANE_FRACTION
    depth: str = "kept"  # "kept": the user's signs carried forward; "auto": solved over the clip (auto_depth)
    refine: bool = False  # whole-clip least squares after the signs (refine)
    camera: CameraModel = CameraModel()
    elevation_degrees: float | None = None  # camera above the subject; None: estimated ("auto" only)


@dataclass
class Reconstruction:
    motion: Motion
    positions: np.ndarray  # (frames, joints, 3) in definition order
    points: np.ndarray  # (frames, joints, 2) the image points used (filled, smoothed)
    scale: float
    scale_method: str
    lengths: np.ndarray  # (joints,) relative bone lengths used (NaN for the root)
    rest_frame: int
    signs: np.ndarray  # (frames, joints) int8 sign used per bone (0 for the root)
    clamped: np.ndarray  # (frames, joints) radicand was negative: bone drawn longer than its length
    filled: np.ndarray  # (frames, joints) absent point filled by interpolation
    near_plane: np.ndarray  # (frames, joints) bone passes near the image plane here
    origin: np.ndarray  # (2,) image point of X = 0, Y = 0
    point_names: list[str]  # each joint's name among the BVH's points (End Sites: ``parent_End``)
    warnings: list[str] = field(default_factory=list)
    sign_margin: np.ndarray | None = None  # (frames, joints) "auto": how much the other sign would cost
    elevation_degrees: float | None = None
    elevation_method: str = "not used"
    camera: CameraModel = CameraModel()
    distance: float | None = None  # pinhole: the subject's mean distance in relative length units
    refined: bool = False
    body_model: BodyModel | None = None  # "auto": what the depth priors knew of the body (its pairs, hinges)

    @property
    def review(self) -> np.ndarray:
        """(frames, joints) what the user should look at."""
        return self.clamped | self.near_plane | self.filled


def image_to_world(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Image pixels ``(..., 2)`` (rows grow downwards) to X right, Y up.

    >>> image_to_world(np.array([12.0, 30.0]), np.array([10.0, 50.0])).tolist()
    [2.0, 20.0]
    """
    return np.stack([points[..., 0] - origin[0], origin[1] - points[..., 1]], axis=-1)


def world_to_image(positions: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Orthographic projection of positions ``(..., 3)`` back to image pixels.

    >>> world_to_image(np.array([2.0, 20.0, 7.0]), np.array([10.0, 50.0])).tolist()
    [12.0, 30.0]
    """
    return np.stack([positions[..., 0] + origin[0], origin[1] - positions[..., 1]], axis=-1)


def first_complete_frame(present: np.ndarray) -> int:
    complete = np.flatnonzero(present.all(axis=1))
    if complete.size == 0:
        raise ReconstructionError("no frame has every joint marked; the rest pose needs one")
    return int(complete[0])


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


def _in_pixels(typed_depth: np.ndarray | None, scale: float) -> np.ndarray | None:
    """The user's typed depths (length units, NaN where not typed) in pixels."""
    return None if typed_depth is None else np.asarray(typed_depth, np.float64) * scale


def _joint_depths(bone_depths: np.ndarray, typed_depth: np.ndarray | None, scale: float,
                  parents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the user typed a depth, and each joint's depth ``(frames, joints)`` from the
    bones' (typed ones in place; a typed root depth sets the root's)."""
    is_bone = parents >= 0
    depths, typed = _typed_or(bone_depths, typed_depth, scale)
    return typed, accumulate_depths(np.where(is_bone, depths, 0.0), parents, np.where(typed, depths, 0.0)[:, ~is_bone])


def _unsure(margin: np.ndarray, user_signs: np.ndarray, typed: np.ndarray, is_bone: np.ndarray) -> np.ndarray:
    """Bones whose solved sign the user should look at: the other sign costs little more,
    and the user neither set the sign nor typed the depth."""
    return (margin < UNSURE_MARGIN) & is_bone[None, :] & (user_signs == 0) & ~typed


def _typed_or(computed: np.ndarray, typed: np.ndarray | None, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Bone depths with the user's typed ones (length units) in place, and where they are."""
    if typed is None:
        return computed, np.zeros(computed.shape, bool)
    typed = np.asarray(typed, np.float64)
    given = np.isfinite(typed)
    return np.where(given, typed * scale, computed), given


def reconstruct(points: np.ndarray, definition: SkeletonDefinition, present: np.ndarray | None = None,
                options: ReconstructionOptions | None = None) -> Reconstruction:
    """Reconstruct ``points (frames, joints, 2)`` (image pixels, NaN or ``~present`` where
    absent) for the joints of ``definition``."""
    options = options or ReconstructionOptions()
    points = np.asarray(points, dtype=np.float64)
    frames, joints = points.shape[:2]
    if joints != len(definition.joints):
        raise ReconstructionError(f"points have {joints} joints, the skeleton {len(definition.joints)}")
    present = np.isfinite(points).all(axis=-1) & (True if present is None else np.asarray(present, bool))
    rest_frame = first_complete_frame(present)
    filled_points, filled = fill_absent(points, present)
    used = smooth_points(filled_points, options.smoothing)
    parents = definition.parents
    is_bone = parents >= 0
    root = ~is_bone

    origin = np.array([used[rest_frame, root][0, 0], np.max(used[..., 1])])
    xy = image_to_world(used, origin)
    bone_xy = np.where(is_bone[None, :, None], xy - xy[:, parents.clip(0)], 0.0)
    bone_pixels = np.where(is_bone[None, :], np.linalg.norm(bone_xy, axis=-1), np.nan)
    estimate = estimate_scale(bone_pixels, definition.lengths, scale=options.scale, side_on_frame=options.side_on_frame)
    pixel_lengths = np.where(is_bone, estimate.scale * np.nan_to_num(estimate.lengths), 0.0)

    magnitudes, clamped = depth_magnitudes(bone_xy, pixel_lengths)
    user_signs = np.zeros((frames, joints), np.int8) if options.signs is None else np.asarray(options.signs, np.int8)
    margin, elevation, elevation_method, model = None, options.elevation_degrees, "not used", None
    if options.depth == "auto":
        model = body_model(definition.names, parents, definition.bends, pixel_lengths, definition.given_sides)
        solution = solve_signs(bone_xy, magnitudes, model, user_signs, _in_pixels(options.typed_depth, estimate.scale),
                               options.elevation_degrees)
        signs, rigid = solution.signs, np.zeros(joints, bool)
        margin, elevation, elevation_method = solution.margin, solution.elevation_degrees, solution.elevation_method
    else:
        signs, rigid = resolve_signs(bone_xy, magnitudes, parents, user_signs, rest_frame)
    typed, depth = _joint_depths(signs * magnitudes, options.typed_depth, estimate.scale, parents)
    positions = np.concatenate([xy, depth[..., None]], axis=-1)
    clamped &= is_bone[None, :] & ~typed
    if margin is not None:
        near = _unsure(margin, user_signs, typed, is_bone)
    else:
        near = near_plane_passes(magnitudes, pixel_lengths, options.near_plane_fraction)
        near &= (is_bone & ~rigid)[None, :] & (user_signs == 0) & ~typed
    scale, scale_method, lengths, distance = estimate.scale, estimate.method, estimate.lengths, None
    camera = options.camera
    # Marks with no length between them (every point on one spot) leave nothing to fit.
    refined = (options.refine or camera.is_pinhole) and estimate.scale > 0
    if refined:
        # A scale the user gave, or measured on the frame the user says is side-on, is kept:
        # on a clip whose bones stay in the image plane the fit cannot tell a larger scale
        # from bones leaning out of the plane, and noise tips it that way (refine.py).
        user_scale = options.scale is not None or options.side_on_frame is not None
        positions, scale, lengths, distance = _refined(positions, used, xy, origin, definition, estimate, camera,
                                                       user_scale, user_signs, options.typed_depth)
        scale_method = (estimate.method if user_scale else "least squares") + (", pinhole distance" if camera.is_pinhole else "")
        clamped = np.zeros_like(clamped)
        if options.depth == "auto" and not camera.is_pinhole:
            # The first signs were chosen with the first scale estimate: from above no bone is
            # ever drawn at its full length, so it runs low and clamps depths to zero. The
            # fit corrects it, so the signs are chosen again with its scale and lengths and
            # the fit runs once more from them, the scale kept (fitting it again from its own
            # output only adds the noise's pull on it a second time). With a pinhole camera a
            # second pass paid at 3 m but cost 2-9 degrees at 8 m, where the distance is
            # barely determined, so there is none.
            pixel_lengths = np.where(is_bone, scale * np.nan_to_num(lengths), 0.0)
            magnitudes, _ = depth_magnitudes(bone_xy, pixel_lengths)
            solution = solve_signs(bone_xy, magnitudes, dataclasses.replace(model, lengths=pixel_lengths), user_signs,
                                   _in_pixels(options.typed_depth, scale), options.elevation_degrees, start=signs)
            signs, margin = solution.signs, solution.margin
            elevation, elevation_method = solution.elevation_degrees, solution.elevation_method
            typed, depth = _joint_depths(signs * magnitudes, options.typed_depth, scale, parents)
            restart = np.concatenate([xy, depth[..., None]], axis=-1)
            positions, scale, lengths, distance = _refined(restart, used, xy, origin, definition,
                                                           ScaleEstimate(scale, lengths, estimate.method), camera, True,
                                                           user_signs, options.typed_depth)
            near = _unsure(margin, user_signs, typed, is_bone)

    rest = positions[rest_frame]
    local = local_rotations(world_rotations(positions, rest, parents), parents)
    rig = build_rig(definition, rest)
    motion = rig_motion(rig, definition, local, positions[:, root][:, 0], options.frame_time)
    warnings = _warnings(definition, clamped, filled, near)
    unsided = None if model is None else sides_note(model.sides, definition.names)
    warnings += [unsided] if unsided else []
    motion.warnings.extend(warnings)
    return Reconstruction(motion, positions, used, scale, scale_method, lengths, rest_frame,
                          signs.astype(np.int8), clamped, filled, near, origin, rig.point_names, warnings,
                          margin, elevation, elevation_method, camera, distance, refined, model)


def _refined(positions: np.ndarray, used: np.ndarray, xy: np.ndarray, origin: np.ndarray, definition: SkeletonDefinition,
             estimate, camera: CameraModel, fixed_scale: bool, user_signs: np.ndarray, typed_depth: np.ndarray | None):
    """The least-squares positions (in the orthographic frame's pixels), scale, lengths and
    (pinhole) distance, starting from the sign-resolved orthographic ``positions``; the
    user's signs and typed depths are kept."""
    parents = definition.parents
    constraints = dict(user_signs=user_signs, typed_depth=typed_depth)
    if not camera.is_pinhole:
        fit = refine_clip(xy, positions, parents, estimate.lengths, camera, estimate.scale, fixed_scale=fixed_scale,
                          **constraints)
        lengths = fit.lengths / fit.scale
        return fit.positions, fit.scale, lengths, None
    focal = camera.focal_pixels
    distance = focal / estimate.scale  # length units: the weak-perspective start
    centre = camera.principal_point
    depth = distance - positions[..., 2] / estimate.scale
    initial = np.stack([(used[..., 0] - centre[0]) * depth / focal, (centre[1] - used[..., 1]) * depth / focal, -depth], axis=-1)
    fit = refine_clip(used, initial, parents, estimate.lengths, camera, estimate.scale, **constraints)
    pixels = focal / fit.distance
    world = np.stack([fit.positions[..., 0] * pixels + centre[0] - origin[0], fit.positions[..., 1] * pixels + origin[1] - centre[1],
                      (fit.positions[..., 2] + fit.distance) * pixels], axis=-1)
    return world, pixels, fit.lengths, fit.distance


def markup_options(markup: Markup, frame_time: float = 1 / 30, image_size: tuple[int, int] | None = None) -> ReconstructionOptions:
    """The reconstruction settings the user made in the mark-up (a pinhole camera needs
    ``image_size``; without it the camera is taken as orthographic)."""
    from .settings import ORTHOGRAPHIC, markup_settings

    settings = markup_settings(markup)
    if image_size is None and settings.camera != ORTHOGRAPHIC:
        settings = settings.with_overrides(camera=ORTHOGRAPHIC)
    return settings_options(settings, image_size, frame_time, markup.depth_signs, markup.typed_depth)


def settings_options(settings, image_size: tuple[int, int] | None = None, frame_time: float = 1 / 30,
                     signs: np.ndarray | None = None, typed_depth: np.ndarray | None = None) -> ReconstructionOptions:
    """Options for :class:`~.settings.ReconstructionSettings` (what a user set) and the clip."""
    return ReconstructionOptions(scale=settings.scale, side_on_frame=settings.side_on_frame, smoothing=settings.smoothing,
                                 signs=signs, typed_depth=typed_depth, frame_time=frame_time, depth=settings.depth,
                                 camera=settings.camera_model(image_size), elevation_degrees=settings.elevation_degrees,
                                 refine=settings.refine)


def reconstruct_markup(markup: Markup, frame_time: float = 1 / 30, points: np.ndarray | None = None,
                       image_size: tuple[int, int] | None = None) -> Reconstruction:
    """Reconstruct a mark-up with the user's signs, typed depths and settings; ``points``
    replaces the mark-up's own (e.g. with the camera's motion taken out). Tracking
    suggestions the user has not accepted are left out, as if absent."""
    return reconstruct(markup.points if points is None else points, markup.skeleton, markup.used,
                       markup_options(markup, frame_time, image_size))


def _warnings(definition: SkeletonDefinition, clamped: np.ndarray, filled: np.ndarray, near: np.ndarray) -> list[str]:
    """One line per kind of problem, naming the joints and how often (first eight joints)."""
    notes = []
    for label, mask in (("bones drawn longer than their length (depth clamped to 0)", clamped),
                        ("absent points filled by interpolation", filled),
                        ("bones passing near the image plane (check their depth signs)", near)):
        per_joint = mask.sum(axis=0)
        named = [f"{definition.joints[j].name} ({per_joint[j]})" for j in np.flatnonzero(per_joint)]
        if named:
            notes.append(f"{int(mask.sum())} {label}: " + ", ".join(named[:8]) + (" ..." if len(named) > 8 else ""))
    return notes
