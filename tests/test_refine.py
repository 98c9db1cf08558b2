"""The whole-clip refinement: the user's signs and typed depths hold, and a clip whose
bones stay in the image plane keeps its scale."""

import numpy as np
import pytest

from tui_mocap.reconstruction.camera_model import CameraModel
from tui_mocap.reconstruction.geometry import depth_magnitudes
from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct
from tui_mocap.reconstruction.points2d import smooth_points
from tui_mocap.reconstruction.refine import SIGN_MARGIN_PIXELS, length_sigma, refine_clip
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

SCALE = 100.0  # pixels per unit of length


def swinging_bone(frames=40):
    """One bone of length 1 turning steadily from 50 degrees towards the camera to 50
    degrees away, in the plane through the camera axis: it crosses the image plane half-way."""
    theta = np.radians(np.linspace(50, -50, frames))
    truth = np.zeros((frames, 2, 3))
    truth[:, 1] = SCALE * np.stack([np.cos(theta), np.zeros(frames), np.sin(theta)], -1)
    return truth, np.array([-1, 0]), np.array([np.nan, 1.0])


def bone_depths(positions, parents):
    return positions[..., 2] - positions[:, parents.clip(0), 2]


def test_a_sign_the_user_set_holds_against_smooth_motion():
    truth, parents, lengths = swinging_bone()
    start = truth.copy()
    start[30, 1, 2] *= -1  # the user says: on frame 30 the bone is towards the camera
    signs = np.zeros((40, 2), np.int8)
    signs[30, 1] = 1
    free = refine_clip(truth[..., :2], start, parents, lengths, CameraModel(), SCALE, fixed_scale=True)
    kept = refine_clip(truth[..., :2], start, parents, lengths, CameraModel(), SCALE, fixed_scale=True, user_signs=signs)
    # Left alone, smoothness takes the lone frame back through the plane.
    assert bone_depths(free.positions, parents)[30, 1] < 0
    depth = bone_depths(kept.positions, parents)[:, 1]
    assert depth[30] >= SIGN_MARGIN_PIXELS - 1e-9
    assert np.all(depth[:19] > 0) and np.all(depth[34:] < 0)  # the rest still crosses the plane


def test_a_sign_the_start_breaks_is_made_to_hold():
    truth, parents, lengths = swinging_bone()
    signs = np.zeros((40, 2), np.int8)
    signs[:, 1] = -1  # away on every frame, though the start leans the first half towards
    fit = refine_clip(truth[..., :2], truth, parents, lengths, CameraModel(), SCALE, fixed_scale=True, user_signs=signs)
    assert np.all(bone_depths(fit.positions, parents)[:, 1] <= -SIGN_MARGIN_PIXELS + 1e-9)


def test_typed_depths_are_kept_in_the_fitted_scale():
    truth, parents, lengths = swinging_bone()
    typed = np.full((40, 2), np.nan)
    typed[10, 1] = truth[10, 1, 2] / SCALE  # in length units; the start's scale is 3% low
    fit = refine_clip(truth[..., :2], truth, parents, lengths, CameraModel(), SCALE * 0.97, typed_depth=typed)
    assert abs(bone_depths(fit.positions, parents)[10, 1] - typed[10, 1] * fit.scale) < 1e-6 * fit.scale
    assert abs(fit.scale / SCALE - 1) < 0.01


def test_the_pipeline_keeps_every_sign_and_depth_the_user_set():
    view = orthographic_view(trotting_horse(frames=60, turn_degrees=90.0), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    parents = view.definition.parents
    noisy = view.points + np.random.default_rng(5).normal(0, 1, view.points.shape)
    signs = np.zeros(view.signs.shape, np.int8)
    signs[::7] = -view.signs[::7]  # every seventh frame, every bone the wrong way round
    typed = np.full(view.signs.shape, np.nan)
    typed[3, 5] = 0.1
    for depth in ("auto", "kept"):
        options = ReconstructionOptions(signs=signs, typed_depth=typed, smoothing=3, depth=depth, refine=True)
        result = reconstruct(noisy, view.definition, options=options)
        found = bone_depths(result.positions, parents)
        set_here = (signs != 0) & (parents >= 0)[None, :]
        assert np.all(np.sign(found[set_here]) == signs[set_here])
        assert abs(found[3, 5] - 0.1 * result.scale) < 1e-3


def standing_side_on(frames=200, noise=0.0, seed=0, smoothing=0):
    """A standing animal seen side-on: two legs of two bones hanging in the image plane and
    swaying a little, and a trunk whose two marks are 0.8 to 1.2 times their median
    distance apart (not a rigid bone). Depths start as the pipeline's: the bones' lengths
    at the given scale, every sign towards the camera."""
    t = np.arange(frames)
    parents = np.array([-1, 0, 1, 0, 3, 0])
    lengths = np.array([np.nan, 1.0, 1.0, 1.0, 1.0, 1.0])
    sway = 0.15 * np.sin(2 * np.pi * t / 50)
    down = lambda a: np.stack([np.sin(a), -np.cos(a), np.zeros_like(a)], -1)  # noqa: E731
    truth = np.zeros((frames, 6, 3))
    truth[:, 1] = SCALE * down(sway)
    truth[:, 2] = truth[:, 1] + SCALE * down(-sway)
    truth[:, 3] = SCALE * down(-sway)
    truth[:, 4] = truth[:, 3] + SCALE * down(sway)
    stretch = 1.0 + 0.2 * np.sin(2 * np.pi * t / 40)
    truth[:, 5] = SCALE * stretch[:, None] * np.array([1.0, 0.3, 0.0]) / np.hypot(1.0, 0.3)
    xy = smooth_points(truth[..., :2] + np.random.default_rng(seed).normal(0, noise, (frames, 6, 2)), smoothing)
    bone_xy = xy - xy[:, parents.clip(0)]
    magnitudes, _ = depth_magnitudes(bone_xy, np.where(parents >= 0, SCALE * np.nan_to_num(lengths), 0.0))
    depth = np.zeros((frames, 6))
    for joint in range(1, 6):
        depth[:, joint] = depth[:, parents[joint]] + magnitudes[:, joint]
    return xy, np.concatenate([xy, depth[..., None]], -1), parents, lengths, truth


def leg_tilt_degrees(positions, parents):
    bones = (positions - positions[:, parents.clip(0)])[:, 1:5]
    return np.degrees(np.arcsin(np.abs(bones[..., 2]) / np.linalg.norm(bones, axis=-1)))


def leg_errors(positions, truth, parents):
    found, true = [(p - p[:, parents.clip(0)])[:, 1:5] for p in (positions, truth)]
    cosine = np.sum(found * true, -1) / np.linalg.norm(found, axis=-1) / np.linalg.norm(true, axis=-1)
    return np.degrees(np.arccos(np.clip(cosine, -1, 1)))


def test_side_on_the_scale_does_not_run_off():
    # The trunk, drawn longer than its median length on half the frames, pulls the scale
    # up; the legs could absorb any larger scale by leaning out of the image plane, and
    # before the trunk counted as unsure they did (scale +5%, legs 13 degrees out).
    xy, start, parents, lengths, _ = standing_side_on()
    fit = refine_clip(xy, start, parents, lengths, CameraModel(), SCALE)
    assert abs(fit.scale / SCALE - 1) < 0.02
    assert np.median(leg_tilt_degrees(fit.positions, parents)) < 3.0


def test_side_on_with_noise_the_scale_stays_close_and_a_given_scale_keeps_the_legs_in_the_plane():
    # 1 px of noise, smoothed over 3 frames as the pipeline would. Before, the fit raised
    # the scale by 17% and leaned the legs about 30 degrees out of the plane. Every bone in
    # the plane, nothing in the marks tells a larger scale from legs leaning out, so noise
    # still tips it a few percent; a scale the user gives (or a side-on frame) is kept.
    xy, start, parents, lengths, truth = standing_side_on(noise=1.0, smoothing=3)
    fit = refine_clip(xy, start, parents, lengths, CameraModel(), SCALE)
    assert abs(fit.scale / SCALE - 1) < 0.05
    kept = refine_clip(xy, start, parents, lengths, CameraModel(), SCALE, fixed_scale=True)
    refined, unrefined = leg_errors(kept.positions, truth, parents), leg_errors(start, truth, parents)
    assert np.median(refined) < 3.0
    assert np.percentile(refined, 95) <= np.percentile(unrefined, 95)


def test_a_side_on_frame_keeps_its_scale_through_the_refinement():
    view = orthographic_view(trotting_horse(frames=40, turn_degrees=0.0), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    noisy = view.points + np.random.default_rng(6).normal(0, 1, view.points.shape)
    plain = reconstruct(noisy, view.definition, options=ReconstructionOptions(smoothing=3, side_on_frame=0))
    refined = reconstruct(noisy, view.definition, options=ReconstructionOptions(smoothing=3, side_on_frame=0, refine=True))
    assert refined.scale == plain.scale and refined.scale_method == "side-on frame"


def test_a_bone_drawn_past_its_length_counts_as_less_sure():
    start = np.zeros((10, 3, 3))
    start[:, 1, 0] = 10.0  # rigid: always its length
    start[:, 2, 0] = 10.0 * (1 + 0.3 * (np.arange(10) % 2))  # every other frame 30% long
    sigma = length_sigma(start, np.array([-1, 0, 0]), np.array([np.nan, 10.0, 10.0]), 1.0)
    assert sigma[0] == 1.0 and sigma[1] > 2.5


@pytest.mark.parametrize("frames", [1, 2, 4])
def test_a_skeleton_with_no_bone_yet_refines_without_failing(frames):
    # The mark-up's 3D check solves the clip as soon as the root is placed: a lone root
    # has nothing to refine, and must come back as marked.
    from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition

    definition = SkeletonDefinition((JointSpec("root"),), "ZXY")
    points = np.full((frames, 1, 2), 5.0)
    result = reconstruct(points, definition, options=ReconstructionOptions(depth="auto", refine=True))
    assert result.positions.shape == (frames, 1, 3) and np.isfinite(result.positions).all()


def test_marks_all_on_one_spot_are_not_refined_and_raise_no_warning():
    import warnings

    from tui_mocap.annotation.templates import load_template

    definition = load_template("horse")
    points = np.full((5, len(definition.joints), 2), 10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = reconstruct(points, definition, options=ReconstructionOptions(depth="auto", refine=True))
    assert not result.refined and np.isfinite(result.positions).all()
