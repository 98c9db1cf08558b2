import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tui_mocap.annotation.history import (History, fill_tracked, move_point, set_visibility, skeleton_edit,
                                          toggle_depth_sign, toggle_keyframe)
from tui_mocap.annotation.markup import (Visibility, empty_markup, markup_from_dict, markup_to_dict)
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
from tui_mocap.annotation.skeleton_edits import append_joint, insert_joint, remove_joint, rename_joint, reparent_joint
from tui_mocap.annotation.skeleton_json import format_skeleton_json, parse_skeleton_json, read_skeleton, write_skeleton
from tui_mocap.annotation.templates import TEMPLATE_NAMES, load_template, placement_prompts
from tui_mocap.errors import MarkupError, SkeletonFileError


def small_skeleton() -> SkeletonDefinition:
    return SkeletonDefinition((JointSpec("pelvis"), JointSpec("spine", "pelvis", 1.0), JointSpec("hip", "pelvis", 0.5),
                               JointSpec("knee", "hip", 0.8)))


@pytest.mark.parametrize("name", TEMPLATE_NAMES)
def test_templates_load_and_round_trip(name, tmp_path):
    template = load_template(name)
    assert template.name == name
    assert placement_prompts(template)[0].startswith("place: ")
    write_skeleton(template, tmp_path / "SKELETON.json")
    assert read_skeleton(tmp_path / "SKELETON.json") == template


def test_horse_template_prompts_in_placement_order():
    prompts = placement_prompts(load_template("horse"))
    assert "place: left fore knee" in prompts
    assert prompts.index("place: left fore knee") > prompts.index("place: left elbow")


@pytest.mark.parametrize("text, line, column, message", [
    ('{"joints": [\n  {"name": "a", "parent": null},\n  {"name": "b", "parent": "zz"}\n]}', 3, 3, "parent 'zz'"),
    ('{"joints": [\n  {"name": "a", "parent": null},\n  {"name": "a", "parent": "a"}\n]}', 3, 3, "used twice"),
    ('{"joints": [\n  {"name": "a", "parent": null, "length": -1}\n]}', 2, 3, "positive number"),
    ('{"joints": [\n  {"name": "a", "parent": null}\n], "rotation_order": "XXY"}', 1, 1, "rotation_order"),
    ('{"joints": [\n  {"name": "a", "parent": null},\n]}', 3, 1, "invalid JSON"),
    ('{"joints": [\n  {"name": "a", "parent": null, "colour": 1}\n]}', 2, 3, "unknown key 'colour'"),
])
def test_skeleton_errors_name_line_and_column(text, line, column, message):
    with pytest.raises(SkeletonFileError) as caught:
        parse_skeleton_json(text, "S.json")
    error = caught.value
    assert (error.line, error.column) == (line, column)
    assert message in str(error) and str(error).startswith(f"S.json:{line}:{column}: error: ")


def test_skeleton_json_is_the_documented_shape():
    data = json.loads(format_skeleton_json(small_skeleton()))
    assert data["joints"][1] == {"name": "spine", "parent": "pelvis", "length": 1.0}
    assert data["rotation_order"] == "ZXY"


def test_the_parent_rule_and_tree_edits():
    d = SkeletonDefinition((JointSpec("root"),))
    d = append_joint(d, "a")
    d = append_joint(d, "b")
    d = append_joint(d, "c", parent="root")  # after an End Site the user picks the parent
    assert [j.parent for j in d.joints] == [None, "root", "a", "root"]
    assert rename_joint(d, "a", "thigh").joints[2].parent == "thigh"
    assert [j.parent for j in remove_joint(d, "a").joints] == [None, "root", "root"]
    inserted = insert_joint(d, "mid", "b")
    assert inserted.names == ["root", "a", "mid", "b", "c"] and inserted.joints[3].parent == "mid"
    moved = reparent_joint(d, "a", "c")
    assert moved.names.index("c") < moved.names.index("a")
    with pytest.raises(ValueError, match="loop"):
        reparent_joint(d, "a", "b")


def test_markup_json_round_trip_keeps_everything():
    markup = empty_markup(small_skeleton(), 4)
    markup.points[1, 2] = (10.25, 20.5)
    markup.visibility[1, 2] = Visibility.OCCLUDED
    markup.keyframes[1] = True
    markup.review[2, 3] = True
    markup.depth_signs[0, 1] = -1
    markup.typed_depth[3, 3] = 0.25
    markup.selected_frame, markup.selected_joint = 2, 3
    markup.extra = {"future": [1, 2], "reconstruction": {"scale": 120.0, "smoothing": 3}}  # as version 1 kept it
    text = json.dumps({"markup": markup_to_dict(markup)})
    back = markup_from_dict(json.loads(text)["markup"])
    for name in ("visibility", "keyframes", "review", "depth_signs"):
        assert np.array_equal(getattr(back, name), getattr(markup, name))
    assert np.allclose(back.points, markup.points, equal_nan=True)
    assert np.allclose(back.typed_depth, markup.typed_depth, equal_nan=True)
    assert (back.selected_frame, back.selected_joint, back.extra) == (2, 3, markup.extra)


def test_markup_errors_name_the_json_path():
    data = markup_to_dict(empty_markup(small_skeleton(), 2))
    data["frames"][1]["points"][2] = [1, "x"]
    with pytest.raises(MarkupError, match=r"markup\.frames\[1\]\.points\[2\]: expected \[x, y\] or null for joint 'hip'"):
        markup_from_dict(data, "p.mocap/project.json")


def test_frame_status_for_the_timeline():
    markup = empty_markup(small_skeleton(), 3)
    markup.points[1] = 5.0
    markup.visibility[1] = Visibility.VISIBLE
    markup.review[2, 0] = True
    assert markup.frame_done().tolist() == [False, True, False]
    assert markup.frame_needs_review().tolist() == [False, False, True]


def test_tracking_never_overwrites_the_users_points():
    markup = empty_markup(small_skeleton(), 3)
    history = History()
    markup = history.do(markup, move_point(markup, 1, 0, (1.0, 1.0)))
    tracked = np.full((3, 4, 2), 7.0)
    markup = history.do(markup, fill_tracked(markup, slice(0, 3), tracked, np.full((3, 4), 0.5), np.zeros((3, 4), bool)))
    assert markup.points[1, 0].tolist() == [1.0, 1.0] and markup.points[2, 0].tolist() == [7.0, 7.0]
    markup = history.undo(markup)
    assert np.isnan(markup.points[2, 0]).all()


EDITS = st.lists(st.tuples(st.sampled_from(["move", "hide", "key", "sign", "add", "rename", "undo", "redo"]),
                           st.integers(0, 2), st.integers(0, 3), st.floats(0, 500)), max_size=25)


def _state(markup):
    return (tuple(markup.skeleton.names), markup.points.tobytes(), markup.visibility.tobytes(),
            markup.keyframes.tobytes(), markup.depth_signs.tobytes())


@settings(max_examples=60, deadline=None)
@given(EDITS)
def test_undo_and_redo_retrace_every_state(actions):
    markup = empty_markup(small_skeleton(), 3)
    history = History()
    states = [_state(markup)]  # states[i]: after i edits in the done list
    redo_states: list = []
    for action, frame, joint, value in actions:
        joint = joint % len(markup.skeleton.joints)
        if action == "undo":
            if history.can_undo:
                redo_states.append(states.pop())
            markup = history.undo(markup)
        elif action == "redo":
            if history.can_redo:
                states.append(redo_states.pop())
            markup = history.redo(markup)
        else:
            if action == "move":
                edit = move_point(markup, frame, joint, (value, value / 2))
            elif action == "hide":
                edit = set_visibility(markup, frame, joint, Visibility.ABSENT)
            elif action == "key":
                edit = toggle_keyframe(markup, frame)
            elif action == "sign":
                edit = toggle_depth_sign(markup, frame, joint, 1)
            elif action == "add":
                edit = skeleton_edit(markup, "add", append_joint(markup.skeleton, f"j{len(markup.skeleton.joints)}"))
            else:
                name = markup.skeleton.names[joint]
                edit = skeleton_edit(markup, "rename", rename_joint(markup.skeleton, name, name + "x"), {name + "x": name})
            markup = history.do(markup, edit)
            states.append(_state(markup))
            redo_states.clear()
        assert _state(markup) == states[-1]


def _first_json_block(path):
    text = path.read_text()
    return text.split("```json\n", 1)[1].split("```", 1)[0]


def test_the_documented_examples_parse():
    from conftest import REPO

    skeleton = parse_skeleton_json(_first_json_block(REPO / "docs" / "skeleton-json.md"))
    assert skeleton.joint_rotation_order(skeleton.index("neck")) == "XYZ"
    markup = markup_from_dict(json.loads(_first_json_block(REPO / "docs" / "markup-json.md")))
    assert markup.visibility.tolist() == [[1, 1], [2, 0]]
    assert markup.depth_signs[0, 1] == -1 and markup.typed_depth[1, 1] == 0.1
    assert markup.review[1].tolist() == [True, False] and markup.selected_joint == 1
    assert markup.extra["reconstruction"]["smoothing"] == 3  # a version-1 block, the project's settings once read


def test_a_users_skeleton_saved_as_a_template_is_reused(tmp_path, monkeypatch):
    from tui_mocap.annotation.templates import save_user_template, template_names

    monkeypatch.setenv("TUI_MOCAP_TEMPLATES", str(tmp_path / "templates"))
    path = save_user_template(small_skeleton(), "my_cat")
    assert path.parent == tmp_path / "templates"
    assert template_names() == ["horse", "dog", "biped", "my_cat"]
    assert load_template("my_cat").names == small_skeleton().names
    with pytest.raises(ValueError, match="built-in"):
        save_user_template(small_skeleton(), "horse")
    with pytest.raises(KeyError, match="no template"):
        load_template("../etc")


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 5), st.integers(0, 2**31))
def test_any_markup_survives_json(frames, seed):
    rng = np.random.default_rng(seed)
    markup = empty_markup(small_skeleton(), frames)
    shape = markup.visibility.shape
    markup.visibility[:] = rng.integers(0, 3, shape)
    markup.points[:] = np.round(rng.uniform(0, 2000, shape + (2,)), 3)
    markup.points[markup.visibility == Visibility.ABSENT] = np.nan
    markup.source[:] = np.where(markup.visibility > 0, rng.integers(1, 3, shape), 0)
    markup.confidence[:] = np.round(rng.uniform(0, 1, shape), 3)
    markup.review[:] = rng.random(shape) < 0.3
    markup.keyframes[:] = rng.random(frames) < 0.5
    markup.depth_signs[:] = rng.integers(-1, 2, shape)
    back = markup_from_dict(json.loads(json.dumps(markup_to_dict(markup))))
    for name in ("visibility", "source", "review", "keyframes", "depth_signs"):
        assert np.array_equal(getattr(back, name), getattr(markup, name)), name
    assert np.array_equal(back.points, markup.points, equal_nan=True)
    assert np.allclose(back.confidence[markup.source > 0], markup.confidence[markup.source > 0], atol=1e-3)


def test_building_a_skeleton_by_placing_joints_one_undo_step_each():
    from tui_mocap.annotation.history import place_new_joint

    markup = empty_markup(SkeletonDefinition((JointSpec("pelvis"),)), 2)
    history = History()
    markup = history.do(markup, move_point(markup, 0, 0, (10.0, 10.0)))
    markup = history.do(markup, place_new_joint(markup, "hip", 0, (12.0, 30.0)))
    markup = history.do(markup, place_new_joint(markup, "knee", 0, (14.0, 50.0)))
    markup = history.do(markup, place_new_joint(markup, "spine", 0, (30.0, 8.0), parent="pelvis"))
    assert [j.parent for j in markup.skeleton.joints] == [None, "pelvis", "hip", "pelvis"]
    assert markup.points[0, 2].tolist() == [14.0, 50.0] and markup.selected_joint == 3
    markup = history.undo(markup)
    assert markup.skeleton.names == ["pelvis", "hip", "knee"] and markup.points[0, 2].tolist() == [14.0, 50.0]
