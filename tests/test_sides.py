"""Left and right of a skeleton: the "side" key, sides from names and from the tree's shape,
what the depth priors make of them, and what the user is told."""

import asyncio
import json
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import corpus_file
from tui_mocap.annotation.markup import empty_markup, markup_from_dict, markup_to_dict
from tui_mocap.annotation.sides import SIDE_KEY, body_sides, definition_sides, name_side, next_side, side_markers, with_joint_side
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
from tui_mocap.annotation.skeleton_json import format_skeleton_json, parse_skeleton_json
from tui_mocap.annotation.templates import TEMPLATE_NAMES, load_template
from tui_mocap.errors import SkeletonFileError
from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct
from tui_mocap.reconstruction.priors import body_model, facing_known
from tui_mocap.reconstruction.report import reconstruction_report, report_lines
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse


# sides from names

@pytest.mark.parametrize("left, right", [
    ("left_hip", "right_hip"), ("LeftUpLeg", "RightUpLeg"), ("LEFT_ARM", "RIGHT_ARM"), ("leftfoot", "rightfoot"),
    ("l_hip", "r_hip"), ("L_Hip", "R_Hip"), ("hip_l", "hip_r"), ("hip.L", "hip.R"), ("hip-l", "hip-r"), ("Hip_L", "Hip_R"),
    ("lhip", "rhip"), ("Lleg", "Rleg"), ("LHipJoint", "RHipJoint"), ("Bip01_L_Thigh", "Bip01_R_Thigh"),
    ("mixamorig:LeftArm", "mixamorig:RightArm"), ("HipL", "HipR"), ("near_fore_hoof", "off_fore_hoof"),
    ("NearHindHock", "OffHindHock"), ("FL_paw", "FR_paw"), ("paw_HL", "paw_HR"), ("LF_knee", "RF_knee"),
    ("lh.ankle", "rh.ankle"),
])
def test_every_usual_spelling_of_a_side_is_read_when_its_mirror_is_in_the_skeleton(left, right):
    names = ["root", left, right]
    assert name_side(left, names) == ("left", right)
    assert name_side(right, names) == ("right", left)
    assert body_sides(names, np.array([-1, 0, 0])).sides == (None, "left", "right")


@pytest.mark.parametrize("name", ["leg", "Lower", "RootJoint", "head", "hip_a", "Left", "lip", "offset", "neck"])
def test_false_friends_are_not_sides(name):
    # Each has a would-be mirror only if a joint of that name existed; none does.
    names = ["root", name, "leg", "Lower", "RootJoint", "head", "hip_a", "hip_b", "offset", "neck"]
    assert name_side(name, names) is None


def test_a_sided_name_needs_its_mirror_partner_or_a_written_side():
    names = ["root", "l_ear", "tail"]
    assert body_sides(names, np.array([-1, 0, 0])).sides == (None, None, None)
    assert body_sides(names, np.array([-1, 0, 0]), [None, "left", None]).sides == (None, "left", None)


# sides from the tree's shape

def nameless_quadruped() -> SkeletonDefinition:
    """Joints named j0, j1, ...: a spine, a tail, and two pairs of three-bone legs."""
    parents = [None, 0, 1, 0, 3, 4, 0, 6, 7, 1, 9, 10, 1, 12, 13, 0]
    lengths = [None, 0.4, 0.3, 0.1, 0.4, 0.4, 0.1, 0.41, 0.39, 0.1, 0.35, 0.35, 0.1, 0.36, 0.34, 0.3]
    return SkeletonDefinition(tuple(JointSpec(f"j{i}", None if p is None else f"j{p}", lengths[i])
                                    for i, p in enumerate(parents)))


def test_a_skeleton_without_names_has_its_pairs_found_by_shape_but_no_side():
    definition = nameless_quadruped()
    found = definition_sides(definition)
    assert [(definition.names[p.left], definition.names[p.right], p.known) for p in found.pairs] == [
        ("j3", "j6", False), ("j9", "j12", False)]
    assert set(found.sides) == {None}
    assert side_markers(found)[3] == "?" and side_markers(found)[4] == ""


def test_an_asymmetric_skeleton_has_no_pairs():
    # Two limbs under one joint, but one is far longer, and another of a different shape.
    definition = SkeletonDefinition((JointSpec("root"), JointSpec("arm", "root", 1.0), JointSpec("hand", "arm", 1.0),
                                     JointSpec("tentacle", "root", 3.0), JointSpec("tip", "tentacle", 3.0),
                                     JointSpec("tail", "root", 1.0), JointSpec("fin", "tail", 0.5), JointSpec("fin2", "tail", 0.5)))
    assert definition_sides(definition).pairs == ()


def test_a_side_written_on_one_limb_of_a_pair_gives_the_other_the_opposite():
    definition = nameless_quadruped()
    definition = with_joint_side(definition, "j6", "right")
    found = definition_sides(definition)
    assert found.sides[3:9] == ("left",) * 3 + ("right",) * 3
    assert [(p.left, p.right, p.known, p.source) for p in found.pairs] == [(3, 6, True, "mirror"), (9, 12, False, "shape")]


def test_three_limbs_of_one_shape_pair_the_two_that_are_alike():
    # A person's neck-and-head chain beside two arms: only the arms are a pair.
    joints = (JointSpec("chest"), JointSpec("neck", "chest", 0.1), JointSpec("head", "neck", 0.12),
              JointSpec("arm_a", "chest", 0.3), JointSpec("hand_a", "arm_a", 0.26),
              JointSpec("arm_b", "chest", 0.31), JointSpec("hand_b", "arm_b", 0.25))
    found = definition_sides(SkeletonDefinition(joints))
    assert [(p.left, p.right) for p in found.pairs] == [(3, 5)]


# the "side" key

def test_sides_round_trip_through_skeleton_json_and_the_stored_project():
    definition = with_joint_side(nameless_quadruped(), "j3", "left")
    text = format_skeleton_json(definition)
    assert '"side": "left"' in text
    again = parse_skeleton_json(text)
    assert again == definition and again.given_sides[3] == "left"
    markup = empty_markup(definition, 2)
    assert markup_from_dict(json.loads(json.dumps(markup_to_dict(markup)))).skeleton.given_sides == definition.given_sides


def test_a_project_stored_before_sides_still_opens():
    markup = empty_markup(nameless_quadruped(), 2)
    data = json.loads(json.dumps(markup_to_dict(markup)))
    assert all("side" not in joint for joint in data["skeleton"]["joints"])
    assert set(markup_from_dict(data).skeleton.given_sides) == {None}


def test_the_project_store_keeps_sides(tmp_path):
    from tui_mocap.markup_editor.session import MarkupSession
    from markup_projects import horse_project

    folder, _ = horse_project(tmp_path, count=2)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    session.select_joint_named("tail")
    session.cycle_side()
    session.flush()
    session.project.close()
    expected = list(load_template("horse").given_sides)
    expected[load_template("horse").index("tail")] = "left"
    again = MarkupSession.open(folder)
    assert list(again.skeleton.given_sides) == expected
    again.project.close()


@pytest.mark.parametrize("joint, message", [
    ('{"name": "b", "parent": "a", "side": "middle"}', 'expected "side": "left" or "right", got "middle"'),
    ('{"name": "b", "parent": "a", "side": 1}', 'expected "side": "left" or "right", got 1'),
    ('{"name": "b", "parent": "a", "side": "Left"}', '"left" or "right"'),
    ('{"name": "b", "parent": "a", "sides": "left"}', "unknown key 'sides'"),
])
def test_bad_sides_are_refused_at_their_joint(joint, message):
    text = '{"joints": [{"name": "a", "parent": null},\n  ' + joint + "]}"
    with pytest.raises(SkeletonFileError) as error:
        parse_skeleton_json(text, "S.json")
    assert str(error.value).startswith("S.json:2:3: error:") and message in str(error.value)


def test_a_side_contradicting_the_one_above_is_refused_at_the_joint_below():
    text = ('{"joints": [{"name": "a", "parent": null},\n {"name": "b", "parent": "a", "side": "left"},\n'
            '  {"name": "c", "parent": "b", "side": "right"}]}')
    with pytest.raises(SkeletonFileError) as error:
        parse_skeleton_json(text, "S.json")
    assert str(error.value).startswith("S.json:3:3: error: joint 'c': side \"right\" contradicts \"left\" of b")
    same = text.replace('"side": "right"', '"side": "left"')
    assert parse_skeleton_json(same).given_sides == (None, "left", "left")


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_the_templates_write_their_sides_and_every_limb_is_paired(template):
    definition = load_template(template)
    found = definition_sides(definition)
    assert {definition.joints[p.left].side for p in found.pairs} == {"left"}
    assert len(found.known_pairs) == 2 and not found.unknown_pairs


def test_the_side_key_cycles_none_left_right():
    assert [next_side(s) for s in (None, "left", "right")] == ["left", "right", None]


# what the priors make of sides

def horse(names=None, sides=None):
    view = orthographic_view(trotting_horse(frames=60, turn_degrees=90.0), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    bends = {j.name: j.bend for j in load_template("horse").joints}
    joints = tuple(replace(j, bend=bends.get(j.name)) for j in view.definition.joints)
    rename = {n: (names or {}).get(n, n) for n in view.definition.names}
    joints = tuple(replace(j, name=rename[j.name], parent=None if j.parent is None else rename[j.parent],
                           side=(sides or {}).get(j.name)) for j in joints)
    return view, SkeletonDefinition(joints, view.definition.rotation_order)


def neutral(name: str) -> str:
    return name.replace("left_", "").replace("right_", "") + ("_a" if name.startswith("left_") else "_b" if name.startswith("right_") else "")


def test_neutral_names_with_written_sides_reconstruct_exactly_as_named_sides():
    view, named = horse()
    renamed = {n: neutral(n) for n in named.names}
    _, written = horse(renamed, {"left_hip": "left", "left_shoulder": "left", "right_hip": "right", "right_shoulder": "right"})
    noisy = view.points + np.random.default_rng(5).normal(0, 1, view.points.shape)
    options = ReconstructionOptions(smoothing=3, depth="auto")
    a, b = reconstruct(noisy, named, options=options), reconstruct(noisy, written, options=options)
    assert np.array_equal(a.positions, b.positions)
    assert not [w for w in b.warnings if "left and right unknown" in w]


def test_pairs_without_a_side_keep_the_midplane_and_say_how_to_set_it():
    view, named = horse()
    _, unsided = horse({n: neutral(n) for n in named.names})
    model = body_model(unsided.names, unsided.parents, unsided.bends, np.nan_to_num(unsided.lengths))
    assert model.lateral.shape[0] == 2 and not facing_known(model) and model.sagittal.size > 0
    result = reconstruct(view.points, unsided, options=ReconstructionOptions(smoothing=3, depth="auto"))
    note = [w for w in result.warnings if "left and right unknown" in w]
    assert note == ['left and right unknown for hip_a / hip_b, shoulder_a / shoulder_b: the depth takes the body\'s midplane '
                    'from these pairs but cannot tell which way the hinges (bend) face, so the body may come out as its '
                    'mirror image; set "side": "left" on one joint of each pair in SKELETON.json, or select it in the '
                    f'mark-up and press {SIDE_KEY}']
    report = reconstruction_report(result, unsided)
    assert report["priors"]["hinge"] == {"joints": [], "off_because": "no pair of limbs has a known left"}
    assert report["priors"]["pairs"][0] == {"left": None, "right": None, "pair": ["hip_a", "hip_b"], "side_from": "unknown"}
    assert any(line.startswith("depth priors: pairs hip_a / hip_b (no side)") for line in report_lines(report))
    sided = reconstruction_report(reconstruct(view.points, named, options=ReconstructionOptions(smoothing=3, depth="auto")), named)
    assert sided["priors"]["pairs"][0]["side_from"] == "names" and len(sided["priors"]["hinge"]["joints"]) == 8


def test_convert_prints_the_sentence_for_unsided_pairs(tmp_path, capsys):
    from tests.test_depth import write_labels
    from tui_mocap.cli import main

    view, named = horse()
    _, unsided = horse({n: neutral(n) for n in named.names})
    write_labels(tmp_path, view, unsided)
    assert main(["convert", str(tmp_path / "labels.csv"), "--skeleton", str(tmp_path / "S.json"),
                 "-o", str(tmp_path / "o.bvh"), "--report", str(tmp_path / "r.json")]) == 0
    captured = capsys.readouterr()
    assert "warning: left and right unknown for hip_a / hip_b" in captured.err
    assert json.loads((tmp_path / "r.json").read_text())["priors"]["pairs"][1]["pair"] == ["shoulder_a", "shoulder_b"]


def test_a_real_clip_named_l_style_reconstructs_as_with_left_names():
    path = corpus_file("bvh/human/cmu/01_01.bvh")
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
    import bench_depth
    from tui_mocap.reconstruction.camera_model import CameraModel
    from tui_mocap.synthetic.camera_view import camera_view

    definition, world = bench_depth.load_clip(path, bench_depth.CMU, bench_depth.HUMAN_BENDS)
    view = camera_view(definition, world[:90], 45.0, 15.0, CameraModel(), subject_pixels=400.0, image_size=(1280, 720))
    noisy = view.points + np.random.default_rng(6).normal(0, 1, view.points.shape)
    options = ReconstructionOptions(smoothing=3, depth="auto", refine=True)
    own = reconstruct(noisy, definition, options=options)
    for spelling in bench_depth.SPELLINGS[1:6]:
        renamed = bench_depth.spelled(definition, spelling, quadruped=False)
        assert renamed.names != definition.names
        assert np.array_equal(reconstruct(noisy, renamed, options=options).positions, own.positions), spelling


# the mark-up: the tree shows sides, a key sets them, the 3D check says what is missing

def test_the_side_key_cycles_the_selected_joint_in_the_tree_and_undoes(tmp_path, monkeypatch):
    monkeypatch.setenv("TUI_MOCAP_TEMPLATES", str(tmp_path / "templates"))
    asyncio.run(_the_side_key_cycles_the_selected_joint(tmp_path))


async def _the_side_key_cycles_the_selected_joint(tmp_path):
    from test_markup_snapshots import marked_horse

    from tui_mocap.ui.markup.tree import SkeletonTree

    app = marked_horse(tmp_path)
    session = app.session
    async with app.run_test(size=(100, 30)) as pilot:
        tree = app.screen.query_one(SkeletonTree)
        label = lambda name: tree._joint_nodes[session.skeleton.index(name)].label.plain
        assert label("left_hip") == "● L left_hip" and label("left_stifle") == "● L left_stifle" and label("tail") == "● tail"
        session.select_joint_named("tail")
        points = session.markup.points.copy()
        written = []
        for _ in range(3):
            await pilot.press(SIDE_KEY)
            await pilot.pause()
            written.append((session.skeleton.joints[session.skeleton.index("tail")].side, label("tail_end")))
        assert written == [("left", "● L tail_end"), ("right", "● R tail_end"), (None, "● tail_end")]
        assert np.array_equal(session.markup.points, points, equal_nan=True)  # a side edit moves no mark
        await pilot.press("u")
        await pilot.pause()
        assert session.skeleton.given_sides[session.skeleton.index("tail")] == "right"
        session.select_joint_named("left_stifle")
        await pilot.press(SIDE_KEY)
        await pilot.pause()
        messages = [str(n.message) for n in app._notifications]
        assert "left_stifle is left because left_hip is: select left_hip to change it" in messages
        assert session.skeleton.given_sides[session.skeleton.index("left_stifle")] is None


def test_the_3d_check_says_which_pairs_have_no_side(tmp_path, monkeypatch):
    monkeypatch.setenv("TUI_MOCAP_TEMPLATES", str(tmp_path / "templates"))
    asyncio.run(_the_3d_check_says_which_pairs_have_no_side(tmp_path))


async def _the_3d_check_says_which_pairs_have_no_side(tmp_path):
    from test_markup_snapshots import marked_horse, settle_depth_check

    app = marked_horse(tmp_path)
    session = app.session
    for top in ("left_hip", "right_hip", "left_shoulder", "right_shoulder"):
        session.select_joint_named(top)
        while session.skeleton.joints[session.joint].side is not None:
            session.cycle_side()
    for name in [n for n in session.skeleton.names if n.startswith(("left_", "right_"))]:
        session.select_joint_named(name)
        session.rename(neutral(name))
    async with app.run_test(size=(100, 30)) as pilot:
        await settle_depth_check(pilot)
        messages = [str(n.message) for n in app._notifications]
        assert any(m.startswith("3D check: left and right unknown for hip_a / hip_b, shoulder_a / shoulder_b") for m in messages)
        path, warnings = session.write_bvh(tmp_path / "out.bvh")
        assert any(w.startswith("left and right unknown for hip_a / hip_b") for w in warnings)


def test_without_a_known_left_the_body_seen_from_above_is_not_taken_for_its_mirror_image():
    # An orthographic camera sees a body and its mirror image through the picture alike;
    # with no side to face the hinges by, the legs leaning away (a camera above) decide.
    from tui_mocap.reconstruction.camera_model import CameraModel
    from tui_mocap.synthetic.camera_view import camera_view

    view, named = horse()
    _, unsided = horse({n: neutral(n) for n in named.names})
    seen = camera_view(unsided, view.positions / 100.0, 45.0, 20.0, CameraModel(), subject_pixels=400.0, image_size=(1280, 720))
    result = reconstruct(seen.points, unsided, options=ReconstructionOptions(smoothing=3, depth="auto"))
    bones = unsided.parents >= 0
    found = (result.positions - result.positions[:, unsided.parents.clip(0)])[:, bones, 2]
    wrong = (np.sign(found) != seen.signs[:, bones])[seen.out_of_plane[:, bones]].mean()
    assert wrong < 0.3
