"""Automatic depth signs, the camera model, the least-squares refinement and their options."""

import json
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import corpus_file
from tui_mocap.annotation.skeleton_json import format_skeleton_json, parse_skeleton_json
from tui_mocap.annotation.templates import load_template
from tui_mocap.cli import main
from tui_mocap.errors import SkeletonFileError
from tui_mocap.reconstruction.solved_signs import PriorWeights, solve_signs
from tui_mocap.reconstruction.camera_model import CameraModel, CameraModelError, project, unproject
from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct
from tui_mocap.reconstruction.priors import body_model, facing, hinge_cost, sagittal_cost, sagittal_lean, world_up
from tui_mocap.reconstruction.refine import refine_clip
from tui_mocap.reconstruction.settings import ReconstructionSettings, SettingsError
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse
from tui_mocap.synthetic.camera_view import camera_view, marked_definition


def bone_errors(found, truth, parents):
    bones = parents >= 0
    a = (found - found[:, parents.clip(0)])[:, bones]
    b = (truth - truth[:, parents.clip(0)])[:, bones]
    cosine = np.sum(a * b, -1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    return np.degrees(np.arccos(np.clip(cosine, -1, 1)))


def horse_with_bends(frames=120, turn=90.0):
    view = orthographic_view(trotting_horse(frames=frames, turn_degrees=turn), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    bends = {j.name: j.bend for j in load_template("horse").joints}
    definition = replace(view.definition, joints=tuple(replace(j, bend=bends.get(j.name)) for j in view.definition.joints))
    return view, definition


# SKELETON.json "bend"

def test_bend_round_trips_through_skeleton_json():
    definition = load_template("biped")
    again = parse_skeleton_json(format_skeleton_json(definition))
    assert again == definition
    assert again.joints[again.index("left_knee")].bend == "forward"
    assert again.bends[again.index("left_elbow")] == -1


@pytest.mark.parametrize("joint, message", [
    ('{"name": "b", "parent": "a", "bend": "sideways"}', "bend"),
    ('{"name": "b", "parent": "a", "bend": "forward"}', "exactly one child"),
    ('{"name": "b", "parent": "a", "bent": "forward"}', "unknown key 'bent'"),
])
def test_bad_bends_are_refused_at_their_joint(joint, message):
    text = '{"joints": [{"name": "a", "parent": null},\n  ' + joint + "]}"
    with pytest.raises(SkeletonFileError) as error:
        parse_skeleton_json(text, "S.json")
    assert str(error.value).startswith("S.json:2:3: error:") and message in str(error.value)


# the priors, each on geometry one can check by hand

def test_a_knee_bent_backwards_costs_and_the_solver_bends_it_forwards():
    # A person facing the camera (left on the image's right), one leg seen from the side:
    # thigh and shin both leave the image plane; only the forward knee is a knee.
    names = ["hips", "left_hip", "right_hip", "left_knee", "left_ankle"]
    parents = np.array([-1, 0, 0, 1, 3])
    bends = np.array([0, 0, 0, 1, 0])
    model = body_model(names, parents, bends, np.array([0, 1.0, 1.0, 1.0, 1.0]))
    forward = facing(np.array([[[0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [0, -0.8, 0.6], [0, -0.8, -0.6]]]), model, world_up(0))
    assert np.allclose(forward, [[0, 0, 1]])
    good = np.array([[[0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [0, -0.8, 0.6], [0, -0.8, -0.6]]])
    bad = good * [1, 1, -1]
    bad[:, 1:3, 2] = 0
    assert hinge_cost(good, model, forward)[0] == 0 and hinge_cost(bad, model, forward)[0] > 0.5
    xy = np.repeat(good[..., :2], 5, axis=0)
    magnitudes = np.repeat(np.abs(good[..., 2]), 5, axis=0)
    # With the thigh leaning away (the user says so), a shin towards the camera would point
    # the knee backwards; only the shin leaning away keeps it a knee.
    user = np.zeros((5, 5), np.int8)
    user[:, 3] = -1
    solution = solve_signs(xy, magnitudes, model, user_signs=user, elevation_degrees=0.0)
    assert solution.signs[:, 4].tolist() == [-1] * 5


def test_bones_square_to_the_hips_cost_nothing_and_their_mirror_images_do():
    # Hips seen at 45 degrees (the left hip nearer the camera, on the image's right); a leg
    # swinging in the body's midplane has no lean to the left, its mirror image has.
    names = ["hips", "left_hip", "right_hip", "left_knee"]
    model = body_model(names, np.array([-1, 0, 0, 1]), np.zeros(4), np.ones(4))
    hips = [[0, 0, 0], [0.5, 0, 0.5], [-0.5, 0, -0.5]]
    swing = np.array([[hips + [[-0.5, -0.7, 0.5]]]], float)[0]
    mirrored = swing * [1, 1, -1]
    mirrored[:, :3] = swing[:, :3]  # the same hips, only the leg's depth flipped
    assert sagittal_cost(swing, model)[0] == pytest.approx(0.0, abs=1e-12)
    assert sagittal_cost(mirrored, model)[0] == pytest.approx(0.5)  # capped: one bone never costs more
    xy = np.repeat(swing[..., :2], 3, axis=0)
    magnitudes = np.repeat(np.abs(swing[..., 2]), 3, axis=0)
    user = np.zeros((3, 4), np.int8)
    user[:, 1], user[:, 2] = 1, -1  # the hips as the user set them
    assert solve_signs(xy, magnitudes, model, user_signs=user, elevation_degrees=0.0).signs[:, 3].tolist() == [1] * 3


def test_a_bone_held_off_the_midplane_has_its_lean_learnt():
    names = ["hips", "left_hip", "right_hip", "left_hand"]
    model = body_model(names, np.array([-1, 0, 0, 1]), np.zeros(4), np.ones(4))
    arm = lambda lean: [[0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [lean, -np.sqrt(1 - lean**2), 0]]
    bones = np.array([arm(0.3), arm(0.4), arm(0.35)])
    assert sagittal_lean(bones, model).round(6).tolist() == [0.35]


def test_user_signs_always_win_over_the_priors():
    view, definition = horse_with_bends(frames=30)
    against = -view.signs  # every sign wrong, as if the user insisted
    result = reconstruct(view.points, definition, options=ReconstructionOptions(scale=view.pixels_per_unit, signs=against, depth="auto"))
    bones = definition.parents >= 0
    assert np.array_equal(result.signs[:, bones], against[:, bones])


def test_seen_from_above_down_pointing_bones_lean_away():
    names = ["hip", "foot"]
    model = body_model(names, np.array([-1, 0]), np.zeros(2), np.array([0, 1.0]))
    xy = np.array([[[0, 0], [0, -0.9]]] * 4)
    magnitudes = np.full((4, 2), np.sqrt(1 - 0.81))
    weights = PriorWeights(elevation=1.0)  # off by default: measured not to pay beside the other priors
    assert solve_signs(xy, magnitudes, model, elevation_degrees=30.0, weights=weights).signs[:, 1].tolist() == [-1] * 4
    assert solve_signs(xy, magnitudes, model, elevation_degrees=-30.0, weights=weights).signs[:, 1].tolist() == [1] * 4


def test_a_flip_is_paid_for_unless_the_bone_crosses_the_image_plane():
    # One free bone whose depth magnitude dips to zero in the middle: flipping there is free,
    # flipping elsewhere costs; a user sign on the first frame decides the start.
    model = body_model(["a", "b"], np.array([-1, 0]), np.zeros(2), np.array([0, 1.0]))
    magnitudes = np.array([[0, m] for m in (0.8, 0.6, 0.3, 0.0, 0.3, 0.6, 0.8)])
    xy = np.stack([np.zeros(7), np.sqrt(1 - magnitudes[:, 1] ** 2)], -1)[:, None].repeat(2, 1) * [[0, 0], [1, 1]]
    user = np.zeros((7, 2), np.int8)
    user[0, 1] = -1
    signs = solve_signs(xy, magnitudes, model, user_signs=user, elevation_degrees=0.0).signs[:, 1]
    assert signs[:3].tolist() == [-1, -1, -1] and len(set(signs[4:].tolist())) == 1


# the camera model

def test_pinhole_projection_and_unprojection_are_inverse():
    camera = CameraModel.pinhole(60.0, (1280, 720))
    points = np.random.default_rng(0).uniform([-1, -1, -9], [1, 1, -2], (50, 3))
    assert np.allclose(unproject(camera, project(camera, points), -points[:, 2]), points)
    with pytest.raises(CameraModelError):
        CameraModel.pinhole(180.0, (10, 10))


# the whole pipeline

def test_auto_depth_beats_every_bone_towards_the_camera_on_the_procedural_horse():
    view, definition = horse_with_bends()
    noisy = view.points + np.random.default_rng(3).normal(0, 1, view.points.shape)
    towards = reconstruct(noisy, definition, options=ReconstructionOptions(smoothing=3))
    auto = reconstruct(noisy, definition, options=ReconstructionOptions(smoothing=3, depth="auto"))
    error = lambda r: np.median(bone_errors(r.positions, view.positions, definition.parents))
    assert error(auto) < error(towards)
    assert auto.sign_margin is not None and auto.elevation_method == "estimated from the legs"


def test_refinement_fixes_the_scale_so_perfect_points_are_not_clamped():
    view, definition = horse_with_bends(frames=60)
    result = reconstruct(view.points, definition, options=ReconstructionOptions(signs=view.signs, refine=True))
    assert abs(result.scale / view.pixels_per_unit - 1) < 0.02
    assert not result.clamped.any()
    assert np.median(bone_errors(result.positions, view.positions, definition.parents)) < 1.0


def test_refine_keeps_lengths_constant_and_fits_a_pinhole_distance():
    view, definition = horse_with_bends(frames=40)
    world = view.positions / 100.0
    camera = CameraModel.pinhole(60.0, (1280, 720))
    seen = camera_view(definition, world, 45.0, 0.0, camera, distance_sizes=3.0)
    result = reconstruct(seen.points, definition, options=ReconstructionOptions(signs=seen.signs, camera=camera))
    assert result.distance is not None and result.distance > 0
    assert np.median(bone_errors(result.positions, seen.camera_positions, definition.parents)) < 3.0


def test_the_pipeline_on_a_real_dog_capture_beats_towards_the_camera():
    path = corpus_file("bvh/animal/mann_dog_example_30fps.bvh")
    import tui_mocap

    motion = tui_mocap.load(path)
    keep = ["Hips", "Spine1", "Neck", "Head", "Head_End"] + [f"{s}{n}" for n in ("Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "Foot_End") for s in ("Left", "Right")]
    bends = {f"{s}{n}": b for n, b in (("Leg", "forward"), ("Foot", "backward"), ("ForeArm", "backward")) for s in ("Left", "Right")}
    definition, world = marked_definition(motion, keep, bends)
    view = camera_view(definition, world[:90], 45.0, 15.0, CameraModel(), image_size=(1280, 720))
    noisy = view.points + np.random.default_rng(4).normal(0, 1, view.points.shape)
    towards = reconstruct(noisy, definition, options=ReconstructionOptions(smoothing=3))
    auto = reconstruct(noisy, definition, options=ReconstructionOptions(smoothing=3, depth="auto", refine=True))
    error = lambda r: np.median(bone_errors(r.positions, view.camera_positions, definition.parents))
    assert error(auto) < error(towards)


def test_on_a_real_dog_seen_level_fewer_than_a_tenth_of_the_signs_are_wrong():
    path = corpus_file("bvh/animal/mann_dog_example_30fps.bvh")
    import tui_mocap

    motion = tui_mocap.load(path)
    sides = lambda *names: [n.replace("*", s) for n in names for s in ("Left", "Right")]
    keep = ["Hips", "Spine1", "Neck", "Head", "Head_End"] + sides("*Arm", "*ForeArm", "*Hand", "*Hand_End", "*UpLeg", "*Leg",
                                                                  "*Foot", "*Foot_End") + ["Tail", "Tail1_End"]
    bends = {f"{s}{n}": b for n, b in (("Leg", "forward"), ("Foot", "backward"), ("ForeArm", "backward")) for s in ("Left", "Right")}
    definition, world = marked_definition(motion, keep, bends)
    view = camera_view(definition, world[:120], 45.0, 0.0, CameraModel(), image_size=(1280, 720))
    noisy = view.points + np.random.default_rng(4).normal(0, 1, view.points.shape)
    result = reconstruct(noisy, definition, options=ReconstructionOptions(smoothing=3, depth="auto"))
    bones = definition.parents >= 0
    found = (result.positions - result.positions[:, definition.parents.clip(0)])[:, bones, 2]
    wrong = (np.sign(found) != view.signs[:, bones])[view.out_of_plane[:, bones]]
    assert wrong.mean() < 0.10


# settings and the command line

def test_settings_validate_and_round_trip_through_their_dict():
    settings = ReconstructionSettings(smoothing=3, camera="pinhole", fov_degrees=55.0)
    assert ReconstructionSettings.from_dict(settings.to_dict()) == settings
    with pytest.raises(SettingsError, match="smoothing"):
        ReconstructionSettings(smoothing=-1)


def write_labels(tmp_path, view, definition):
    from tui_mocap.annotation.skeleton_json import write_skeleton

    names = definition.names
    lines = ["scorer," + ",".join(["me"] * 3 * len(names)),
             "bodyparts," + ",".join(n for n in names for _ in range(3)),
             "coords," + ",".join(["x", "y", "likelihood"] * len(names))]
    for f, frame in enumerate(view.points):
        lines.append(f"{f}," + ",".join(f"{x:.3f},{y:.3f},1" for x, y in frame))
    (tmp_path / "labels.csv").write_text("\n".join(lines) + "\n")
    write_skeleton(definition, tmp_path / "S.json")


def test_convert_labels_with_a_field_of_view_writes_a_report(tmp_path, capsys):
    view, definition = horse_with_bends(frames=20)
    write_labels(tmp_path, view, definition)
    code = main(["convert", str(tmp_path / "labels.csv"), "--skeleton", str(tmp_path / "S.json"), "--fov", "60",
                 "--image-size", "1280x720", "--report", str(tmp_path / "r.json"), "-o", str(tmp_path / "out.bvh")])
    assert code == 0
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["camera"].startswith("pinhole, 60 deg") and report["distance_lengths"] > 0
    assert len(report["bones"]) == len(definition.joints) - 1 and "sure_share" in report["bones"][0]
    assert "camera pinhole" in capsys.readouterr().out


@pytest.mark.parametrize("arguments, message", [(["--fov", "60"], "--image-size"), (["--fov", "200", "--image-size", "10x10"], "--fov"),
                                                (["--image-size", "12"], "WIDTHxHEIGHT")])
def test_convert_refuses_unusable_camera_options(tmp_path, capsys, arguments, message):
    view, definition = horse_with_bends(frames=5)
    write_labels(tmp_path, view, definition)
    try:
        code = main(["convert", str(tmp_path / "labels.csv"), "--skeleton", str(tmp_path / "S.json"), *arguments, "-o", str(tmp_path / "o.bvh")])
    except SystemExit as exit_:  # argparse refuses a malformed value itself
        code = exit_.code
    assert code == 2 and message in capsys.readouterr().err


def marked_project(tmp_path):
    from markup_projects import horse_project

    from tui_mocap.markup_editor.session import MarkupSession

    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for frame in range(3):
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    session.set_reconstruction_settings(ReconstructionSettings(scale=7.0, smoothing=3))
    session.flush()
    session.project.close()  # on disk, the lock let go: as after quitting the mark-up
    return folder


def test_convert_project_honours_the_command_line_over_the_saved_settings(tmp_path):
    folder = marked_project(tmp_path)
    report = tmp_path / "r.json"
    assert main(["convert", str(folder), "-o", str(tmp_path / "a.bvh"), "--report", str(report)]) == 0
    saved = json.loads(report.read_text())
    assert saved["scale"] == 7.0 and saved["scale_method"] == "user" and saved["camera"] == "orthographic"
    assert main(["convert", str(folder), "-o", str(tmp_path / "b.bvh"), "--scale", "9", "--fov", "50",
                 "--smoothing", "0", "--report", str(report)]) == 0
    given = json.loads(report.read_text())
    assert given["scale_method"].startswith("user") and given["camera"].startswith("pinhole, 50 deg")
    assert given["distance_lengths"] > 0


def test_convert_refine_fits_the_scale(tmp_path):
    view, definition = horse_with_bends(frames=20)
    write_labels(tmp_path, view, definition)
    assert main(["convert", str(tmp_path / "labels.csv"), "--skeleton", str(tmp_path / "S.json"), "--refine",
                 "--report", str(tmp_path / "r.json"), "-o", str(tmp_path / "out.bvh")]) == 0
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["refined"] and report["scale_method"] == "least squares"


def test_the_two_state_viterbi_finds_the_cheapest_sequence_and_its_min_marginals():
    from itertools import product

    from tui_mocap.reconstruction.solved_signs import viterbi_two_states

    rng = np.random.default_rng(3)
    for frames in (1, 2, 5, 7):
        unary = rng.random((frames, 2)) * 3
        pair = rng.random((frames - 1, 2, 2)) * 3

        def total(sequence):
            return sum(unary[t, s] for t, s in enumerate(sequence)) + sum(
                pair[t, sequence[t], sequence[t + 1]] for t in range(frames - 1))

        sequences = list(product((0, 1), repeat=frames))
        costs = np.array([total(s) for s in sequences])
        states, marginals = viterbi_two_states(unary, pair)
        assert total(states.tolist()) == pytest.approx(costs.min())
        for t in range(frames):
            for state in (0, 1):
                assert marginals[t, state] == pytest.approx(min(c for s, c in zip(sequences, costs) if s[t] == state))
