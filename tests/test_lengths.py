"""The subject's own bone lengths (reconstruction/lengths.py) and the flags of doubtful
depths, on generated clips whose lengths and signs are known."""

import json

import numpy as np
import pytest

from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
from tui_mocap.annotation.skeleton_json import definition_to_dict, parse_skeleton_json
from tui_mocap.errors import SkeletonFileError
from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct
from tui_mocap.reconstruction.lengths import FROM_MARKS, FROM_TEMPLATE, MEASURED, length_groups
from tui_mocap.reconstruction.report import reconstruction_report
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

SCALE = 100.0  # pixels per unit of length
FRAMES = 90
NAMES = ["hips", "chest", "neck", "left_leg", "right_leg", "tail"]
PARENTS = np.array([-1, 0, 1, 0, 0, 0])
TRUE_LENGTHS = np.array([np.nan, 1.2, 1.0, 1.0, 1.0, 0.8])
LEAN = np.radians(45.0)


def standing_clip(seed: int = 0, noise: float = 0.5):
    """Camera frame positions (frames, joints, 3) in pixels, X right, Y up, Z towards the
    camera: the chest and neck sway in the image plane, the left leg swings fore and aft
    through the image plane, the right leg swings sideways always 45 degrees out of it (it
    never leaves depth), the tail likewise leans 45 degrees away throughout. Returns the
    positions, the image points (rows down) and the true signs."""
    t = np.linspace(0, 2 * np.pi, FRAMES)
    zero = np.zeros(FRAMES)
    directions = np.zeros((FRAMES, 6, 3))
    sway, swing = np.radians(20) * np.sin(t), np.radians(60) * np.cos(1.5 * t)
    directions[:, 1] = np.stack([np.sin(sway), np.cos(sway), zero], -1)
    directions[:, 2] = np.stack([np.sin(2 * sway), np.cos(2 * sway), zero], -1)
    directions[:, 3] = np.stack([zero, -np.cos(swing), np.sin(swing)], -1)
    side = np.radians(25) * np.sin(2 * t)
    directions[:, 4] = np.stack([np.sin(side) * np.cos(LEAN), -np.cos(side) * np.cos(LEAN), np.full(FRAMES, np.sin(LEAN))], -1)
    tail = np.radians(30) * np.sin(t)
    directions[:, 5] = np.stack([-np.cos(tail) * np.cos(LEAN), np.sin(tail) * np.cos(LEAN), np.full(FRAMES, -np.sin(LEAN))], -1)
    positions = np.zeros((FRAMES, 6, 3))
    positions[:, 0] = np.stack([400 + 60 * t, np.full(FRAMES, 300.0), zero], -1)
    for joint in range(1, 6):
        positions[:, joint] = positions[:, PARENTS[joint]] + SCALE * TRUE_LENGTHS[joint] * directions[:, joint]
    rng = np.random.default_rng(seed)
    points = np.stack([positions[..., 0], 720 - positions[..., 1]], -1) + rng.normal(0, noise, (FRAMES, 6, 2))
    signs = np.where(PARENTS[None, :] >= 0, np.where(directions[..., 2] >= 0, 1, -1), 0).astype(np.int8)
    return positions, points, signs


def skeleton(lengths, measured=()):
    return SkeletonDefinition(tuple(JointSpec(name, None if p < 0 else NAMES[p], None if not np.isfinite(length) else float(length),
                                              length_measured=name in measured)
                                    for name, p, length in zip(NAMES, PARENTS, lengths)))


def fitted_pixels(result):
    return result.lengths * result.scale


def test_lengths_come_from_the_marks_and_a_bone_that_never_leaves_depth_keeps_the_template():
    _, points, signs = standing_clip()
    template = np.array([np.nan, 1.2, 1.0, 0.85, 0.85, 0.8])  # the legs' 15% short; the rest right
    result = reconstruct(points, skeleton(template), options=ReconstructionOptions(signs=signs, smoothing=3, refine=True))
    found = fitted_pixels(result)
    assert result.length_source == ("", FROM_MARKS, FROM_MARKS, FROM_MARKS, FROM_MARKS, FROM_TEMPLATE)
    # Chest, neck and the left leg pass through the image plane: their lengths are the marks'.
    for joint in (1, 2, 3):
        assert found[joint] == pytest.approx(SCALE * TRUE_LENGTHS[joint], rel=0.03)
        assert result.length_confidence[joint] > 0.9
    # The tail leans 45 degrees away on every frame: the marks only say it is at least 71%
    # of its length, so the template's proportion stays, and nothing vouches for it.
    assert result.lengths[5] == pytest.approx(0.8, rel=1e-6)
    assert found[5] == pytest.approx(SCALE * TRUE_LENGTHS[5], rel=0.05)  # as good as the scale
    assert result.length_confidence[5] < 0.1
    # The BVH has the subject's lengths: the rest pose's bones are the fitted ones.
    offsets = {joint.name: np.linalg.norm(joint.offset) for joint in result.motion.skeleton.joints}
    assert offsets["chest"] == pytest.approx(found[1], rel=1e-6)


def test_paired_limbs_share_the_length_of_the_side_that_reaches_the_image_plane():
    _, points, signs = standing_clip(seed=1)
    template = np.array([np.nan, 1.2, 1.0, 1.15, 1.15, 0.8])  # the legs 15% long
    result = reconstruct(points, skeleton(template), options=ReconstructionOptions(signs=signs, smoothing=3, refine=True))
    found = fitted_pixels(result)
    # The right leg alone is never drawn longer than 71% of itself; with the left it gets
    # the length the left one shows where it crosses the plane, and the left's confidence.
    assert found[3] == pytest.approx(found[4], rel=1e-9)
    assert found[4] == pytest.approx(SCALE, rel=0.03)
    assert result.length_confidence[4] == pytest.approx(result.length_confidence[3]) and result.length_confidence[4] > 0.9
    assert length_groups(NAMES, PARENTS).tolist() == [-1, 1, 2, 3, 3, 5]


def test_a_measured_length_is_kept_and_sets_the_scale():
    _, points, signs = standing_clip(seed=2)
    template = np.array([np.nan, 1.2, 1.0, 1.0, 1.0, 0.8])
    measured = template.copy()
    measured[1] = 1.5  # the user measured the chest: 1.5 (the marks say 1.2 in the neck's units)
    result = reconstruct(points, skeleton(measured, measured=("chest",)),
                         options=ReconstructionOptions(signs=signs, smoothing=3, refine=True))
    assert result.length_source[1] == MEASURED and result.length_confidence[1] == 1.0
    # The chest is 120 px in the image: measured at 1.5, the scale is 80 px per unit.
    assert result.scale == pytest.approx(80.0, rel=0.03)
    assert result.lengths[1] == pytest.approx(1.5)
    # The others are the marks' in those units (the neck 100 px = 1.25).
    assert result.lengths[2] == pytest.approx(1.25, rel=0.03)


def test_length_measured_in_skeleton_json_round_trips_and_needs_a_length():
    text = json.dumps({"joints": [{"name": "a", "parent": None},
                                  {"name": "b", "parent": "a", "length": 0.4, "length_measured": True},
                                  {"name": "c", "parent": "b", "length": 0.3}]})
    definition = parse_skeleton_json(text)
    assert definition.measured.tolist() == [False, True, False]
    assert definition_to_dict(definition)["joints"][1]["length_measured"] is True
    assert "length_measured" not in definition_to_dict(definition)["joints"][2]
    with pytest.raises(SkeletonFileError, match="length_measured.*needs a .length"):
        parse_skeleton_json('{"joints": [{"name": "a", "parent": null}, {"name": "b", "parent": "a", "length_measured": true}]}')
    with pytest.raises(SkeletonFileError, match="true or false"):
        parse_skeleton_json('{"joints": [{"name": "a", "parent": null}, {"name": "b", "parent": "a", "length": 1, "length_measured": 1}]}')


def test_without_refinement_the_template_lengths_stay():
    _, points, signs = standing_clip(seed=3)
    template = np.array([np.nan, 1.2, 1.0, 0.85, 0.85, 0.8])
    result = reconstruct(points, skeleton(template), options=ReconstructionOptions(signs=signs, smoothing=3))
    assert result.length_source[3] == FROM_TEMPLATE
    assert result.lengths[3] == pytest.approx(0.85)


def test_the_report_gives_each_bone_its_length_where_from_and_how_sure():
    _, points, signs = standing_clip(seed=4)
    definition = skeleton(np.array([np.nan, 1.2, 1.0, 0.85, 0.85, 0.8]))
    result = reconstruct(points, definition, options=ReconstructionOptions(signs=signs, smoothing=3, refine=True))
    bones = {bone["bone"]: bone for bone in reconstruction_report(result, definition)["bones"]}
    assert bones["hips->tail"]["length_source"] == "template" and bones["hips->tail"]["length_sure"] < 0.1
    assert bones["hips->left_leg"]["length_pixels"] == pytest.approx(SCALE, rel=0.03)
    # "sure" counts the frames the reconstruction does not flag; the user set every sign.
    assert all(bone["sure_share"] == 1.0 for bone in bones.values())


def horse_flags(seed: int):
    view = orthographic_view(trotting_horse(frames=120, turn_degrees=90), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    points = view.points + np.random.default_rng(seed).normal(0, 1.0, view.points.shape)
    result = reconstruct(points, view.definition, options=ReconstructionOptions(smoothing=3, depth="auto", refine=True))
    parents = view.definition.parents
    bones = np.flatnonzero(parents >= 0)
    truth = view.positions[:, bones] - view.positions[:, parents[bones]]
    out_of_plane = np.abs(truth[..., 2]) > np.sin(np.radians(10)) * np.linalg.norm(truth, axis=-1)
    wrong = (result.signs[:, bones] != view.signs[:, bones]) & out_of_plane
    return result.doubtful[:, bones], wrong


def test_the_flags_point_at_the_wrong_signs_without_flagging_most_bones():
    flags, wrong = horse_flags(seed=5)
    assert wrong.any()
    assert flags.mean() <= 0.15
    # A flagged bone is far more likely to have its sign wrong than one left alone.
    assert wrong[flags].mean() > 3 * wrong[~flags].mean()


@pytest.mark.parametrize("legs, sides", [(("l_leg", "r_leg"), (None, None)), (("leg_L", "leg_R"), (None, None)),
                                         (("leg_a", "leg_b"), ("left", "right"))])
def test_paired_limbs_share_a_length_in_any_spelling_of_their_sides(legs, sides):
    _, points, signs = standing_clip(seed=1)
    template = np.array([np.nan, 1.2, 1.0, 1.15, 1.15, 0.8])
    options = ReconstructionOptions(signs=signs, smoothing=3, refine=True)
    own = reconstruct(points, skeleton(template), options=options)
    names = NAMES[:3] + list(legs) + NAMES[5:]
    renamed = SkeletonDefinition(tuple(JointSpec(name, None if p < 0 else names[p], None if not np.isfinite(length) else float(length),
                                                 side=side)
                                       for name, p, length, side in zip(names, PARENTS, template, (None,) * 3 + sides + (None,))))
    spelled = reconstruct(points, renamed, options=options)
    assert length_groups(renamed.names, renamed.parents, renamed.given_sides).tolist() == [-1, 1, 2, 3, 3, 5]
    np.testing.assert_array_equal(fitted_pixels(spelled), fitted_pixels(own))
    assert spelled.length_source == own.length_source
