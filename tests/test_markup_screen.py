"""The mark-up screen, driven by keys and the mouse as a user would."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import numpy as np
import pytest
from markup_projects import horse_project, plain_project, tracking_project, until_tracked

from tui_mocap import load, positions
from tui_mocap.annotation.markup import markup_to_dict
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.project import load_project
from tui_mocap.workflows import reconstruct_markup
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.markup.prompts import ChoicePrompt
from tui_mocap.ui.markup.markup_picture import MarkupPicture
from tui_mocap.ui.markup.timeline import Timeline
from tui_mocap.ui.markup.tree import SkeletonTree

SIZE = (100, 30)


def open_app(folder: Path, tmp_path: Path) -> MarkupApp:
    return MarkupApp(MarkupSession.open(folder))


def stored_markup(folder: Path) -> dict:
    """The mark-up on disk (rows of the grabbed frames), in its JSON form."""
    markup = load_project(folder).markup_view()
    assert markup is not None, "no mark-up saved"
    return markup_to_dict(markup)


def test_keys_place_joints_one_displayed_pixel_at_a_time(tmp_path: Path) -> None:
    asyncio.run(_test_keys_place_joints_one_displayed_pixel_at_a_time(tmp_path))


async def _test_keys_place_joints_one_displayed_pixel_at_a_time(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        view = app.screen.query_one(MarkupPicture).view
        step = view.source_per_pixel
        start = session.cursor
        await pilot.press("enter")  # the root, at the cursor
        await pilot.press("right", "right", "right", "down", "enter")
        await pilot.press("shift+left", "enter")
        points = session.markup.points[0]
        assert points[0].tolist() == pytest.approx(list(start))
        assert points[1].tolist() == pytest.approx([start[0] + 3 * step, start[1] + step])
        assert points[2].tolist() == pytest.approx([start[0] - 7 * step, start[1] + step])
        await pilot.press("z")  # zoomed in twice as far: the same key moves half as far in the source
        assert app.screen.query_one(MarkupPicture).view.zoom == 2
        before = session.cursor
        await pilot.press("right")
        assert session.cursor[0] - before[0] == pytest.approx(step / 2)
    saved = stored_markup(folder)
    assert [j["name"] for j in saved["skeleton"]["joints"]] == ["root", "joint_2", "joint_3"]
    assert saved["frames"][0]["points"][1] == pytest.approx([round(start[0] + 3 * step, 3), round(start[1] + step, 3)])


def test_mouse_click_places_and_drag_moves_as_one_undo_step(tmp_path: Path) -> None:
    asyncio.run(_test_mouse_click_places_and_drag_moves_as_one_undo_step(tmp_path))


async def _test_mouse_click_places_and_drag_moves_as_one_undo_step(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        picture = app.screen.query_one(MarkupPicture)
        await pilot.click(MarkupPicture, offset=(20, 5))
        await pilot.click(MarkupPicture, offset=(40, 12))
        expected_root = picture.view.cell_to_source(20, 5)
        expected_child = picture.view.cell_to_source(40, 12)
        assert session.markup.points[0, 0].tolist() == pytest.approx(list(expected_root))
        assert session.markup.points[0, 1].tolist() == pytest.approx(list(expected_child))
        assert session.skeleton.parents.tolist() == [-1, 0]
        # Pressing on a drawn joint grabs it: the drag moves it, and does not add a joint.
        await pilot.mouse_down(MarkupPicture, offset=(20, 5))
        await pilot.hover(MarkupPicture, offset=(25, 7))
        await pilot.hover(MarkupPicture, offset=(30, 9))
        await pilot.mouse_up(MarkupPicture, offset=(30, 9))
        await pilot.pause()
        assert len(session.skeleton.joints) == 2
        assert session.markup.points[0, 0].tolist() == pytest.approx(list(picture.view.cell_to_source(30, 9)))
        await pilot.press("u")
        assert session.markup.points[0, 0].tolist() == pytest.approx(list(expected_root))
        # A click in the tree selects that joint (its first line is under the border).
        await pilot.click(SkeletonTree, offset=(6, 2))
        await pilot.pause()
        assert session.joint_name == "joint_2"


def test_parent_rule_previous_joint_then_picked_after_an_end_site(tmp_path: Path) -> None:
    asyncio.run(_test_parent_rule_previous_joint_then_picked_after_an_end_site(tmp_path))


async def _test_parent_rule_previous_joint_then_picked_after_an_end_site(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("enter", "right", "right", "enter", "down", "down", "enter")
        assert session.skeleton.parents.tolist() == [-1, 0, 1]
        await pilot.press("e")  # joint_3 ends its chain: the next joint's parent is asked for
        assert isinstance(app.screen, ChoicePrompt)
        await pilot.press("home", "enter")  # the first choice: root
        assert not isinstance(app.screen, ChoicePrompt)
        await pilot.press("left", "left", "left", "enter", "up", "enter")
        assert session.skeleton.names == ["root", "joint_2", "joint_3", "joint_4", "joint_5"]
        assert session.skeleton.parents.tolist() == [-1, 0, 1, 0, 3]


def test_undo_and_redo_by_every_key(tmp_path: Path) -> None:
    asyncio.run(_test_undo_and_redo_by_every_key(tmp_path))


async def _test_undo_and_redo_by_every_key(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("enter", "right", "enter", "right", "enter")
        assert len(session.skeleton.joints) == 3
        await pilot.press("ctrl+z")
        assert len(session.skeleton.joints) == 2
        await pilot.press("u")
        assert len(session.skeleton.joints) == 1 and session.markup.present[0, 0]
        await pilot.press("ctrl+y")
        assert len(session.skeleton.joints) == 2
        await pilot.press("U")
        assert len(session.skeleton.joints) == 3
        await pilot.press("v")  # visible -> occluded, an edit like any other
        assert session.markup.visibility[0, 2] == 2
        await pilot.press("u")
        assert session.markup.visibility[0, 2] == 1
    assert len(stored_markup(folder)["skeleton"]["joints"]) == 3


def test_reopening_restores_skeleton_points_and_selected_frame(tmp_path: Path) -> None:
    asyncio.run(_test_reopening_restores_skeleton_points_and_selected_frame(tmp_path))


async def _test_reopening_restores_skeleton_points_and_selected_frame(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=4)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        session.apply_template("dog")
        await pilot.press("enter", "right", "enter")
        await pilot.press("full_stop", "full_stop")
        await pilot.press("j", "j")
        placed = session.markup.points[0, :2].copy()
        selected = session.joint_name
        await pilot.press("q")
    again = MarkupSession.open(folder)
    assert again.skeleton.name == "dog" and again.frame == 2 and again.frame_label() == "Frame 3/4"
    assert again.joint_name == selected
    assert np.allclose(again.markup.points[0, :2], placed, atol=1e-3)
    assert not again.building


def test_w_writes_a_bvh_of_every_frame(tmp_path: Path) -> None:
    asyncio.run(_test_w_writes_a_bvh_of_every_frame(tmp_path))


async def _test_w_writes_a_bvh_of_every_frame(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=4)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for frame in range(session.frame_count):
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    session.select_frame(0)
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("w")
        await app.workers.wait_for_complete()  # the BVH is written in a thread
        await pilot.pause()
        flagged = session.markup.review.copy()
    motion = load(folder / "horse.bvh")
    assert motion.frame_count == 4
    assert motion.skeleton.joints[0].name == "pelvis"
    assert motion.frame_time == pytest.approx(1 / 30, abs=1e-6)
    # The written motion, seen from the camera again, lies on the marked points.
    world = positions(motion)
    names = motion.skeleton.names
    pelvis, withers = names.index("pelvis"), names.index("withers")
    seen = world[:, withers, :2] - world[:, pelvis, :2]
    marked = truth[:, 2] - truth[:, 0]
    # Where the reconstruction doubts a depth, the frame asks for review on the timeline.
    doubtful = reconstruct_markup(session.markup, session.reconstruction_settings()).near_plane
    assert doubtful.any() and flagged[doubtful].all()
    assert np.allclose(seen[:, 0], marked[:, 0], atol=0.25) and np.allclose(seen[:, 1], -marked[:, 1], atol=0.25)


def test_command_palette_reaches_mark_up_actions(tmp_path: Path) -> None:
    asyncio.run(_test_command_palette_reaches_mark_up_actions(tmp_path))


async def _test_command_palette_reaches_mark_up_actions(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("enter", "ctrl+p")
        await pilot.press(*"next frame")
        await pilot.pause(0.3)
        await pilot.press("enter")
        await pilot.pause()
        assert app.session.frame == 1


def place_truth(session: MarkupSession, truth: np.ndarray, frames: tuple[int, ...]) -> None:
    for frame in frames:
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    session.select_frame(frames[0])


def test_t_tracks_between_the_users_frames_and_flags_low_confidence(tmp_path: Path) -> None:
    asyncio.run(_test_t_tracks(tmp_path))


async def _test_t_tracks(tmp_path: Path) -> None:
    folder, truth, visible = tracking_project(tmp_path, count=11)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    place_truth(session, truth, (0, 10))
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("t")
        await until_tracked(pilot)
        markup = session.markup
        tracked = np.isin(markup.source[1:10], (2, 3))  # tracked, or suggested when unsure
        assert tracked.mean() > 0.95 and not markup.present[1:10][~tracked].any()  # the rest were lost: absent
        error = np.linalg.norm(markup.points[1:10] - truth[1:10], axis=-1)[visible[1:10]]
        assert np.median(error) < 0.5 and np.percentile(error, 95) < 2.0
        low = (markup.confidence < 0.5) & np.isin(markup.source, (2, 3))
        lost = (markup.source != 1) & ~markup.present
        assert (markup.review == (low | lost)).all()  # low confidence and lost points ask for review
        assert (markup.suggested == low).all()  # below the threshold a point is only a suggestion
        await pilot.press("u")  # tracking is one edit
        assert not session.markup.present[1:10].any()


def test_next_frame_suggests_the_skeleton_by_tracking_without_writing(tmp_path: Path) -> None:
    asyncio.run(_test_carry_over(tmp_path))


def on_disk(folder: Path) -> dict[str, object]:
    """What stepping must not change: the mark-up, its history, and project.json but for
    the editor's selection (where the screen was, saved so reopening comes back to it)."""
    document = json.loads((folder / "project.json").read_text())
    document.pop("editor", None)
    return {"markup.npz": (folder / "markup.npz").read_bytes(), "history.npz": (folder / "history.npz").read_bytes(),
            "project.json": document}


async def _test_carry_over(tmp_path: Path) -> None:
    folder, truth, visible = tracking_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    place_truth(session, truth, (0,))
    session.project.flush()
    before, edits = on_disk(folder), len(session.history.done)
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("full_stop")
        assert session.frame == 1 and not session.markup.present[1].any()  # the document has nothing new
        pending = session.pending
        assert pending is not None and pending.shown.all()
        points, suggested, _ = session.shown_points()
        assert suggested.all()  # drawn as suggestions
        error = np.linalg.norm(points - truth[1], axis=-1)[visible[1]]
        assert np.median(error) < 0.5
        assert "suggested from tracking: A accepts" in str(app.screen.query_one("#info").render())
        assert len(session.history.done) == edits
        await pilot.pause(0.7)  # the selection is saved a moment after stepping
        session.project.flush()
        assert on_disk(folder) == before  # stepping never writes the mark-up
        await pilot.press("A")
        assert session.markup.used[1][pending.shown].all() and not session.markup.suggested[1].any()
        np.testing.assert_allclose(session.markup.points[1], points)
        assert len(session.history.done) == edits + 1 and session.history.done[-1].label.startswith("accept")
        await pilot.press("comma", "full_stop")  # a frame with points is left alone
        assert session.pending is None and len(session.history.done) == edits + 1
        await pilot.press("u")  # accepting, with taking the points in, is one undo step
        assert not session.markup.present[1].any()


def test_tree_edits_rename_reparent_insert_delete(tmp_path: Path) -> None:
    asyncio.run(_test_tree_edits(tmp_path))


async def _test_tree_edits(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("enter", "right", "enter", "right", "enter", "e", "home", "enter", "down", "enter")
        assert session.skeleton.parents.tolist() == [-1, 0, 1, 0]
        await pilot.press("n", *"left hip", "enter")  # spaces become underscores
        assert session.joint_name == "left_hip"
        await pilot.press("p")
        await pilot.press("end", "enter")  # the last allowed parent: joint_3
        assert session.skeleton.joints[session.skeleton.index("left_hip")].parent == "joint_3"
        await pilot.press("i", *"knee", "enter")
        assert session.joint_name == "knee" and session.prompt() == "place: knee"
        assert session.skeleton.joints[session.skeleton.index("left_hip")].parent == "knee"
        await pilot.press("enter")  # placing the inserted joint
        assert session.markup.present[0, session.skeleton.index("knee")]
        await pilot.press("x")
        assert "knee" not in session.skeleton.names
        assert session.skeleton.joints[session.skeleton.index("left_hip")].parent == "joint_3"
        await pilot.press("u", "u")
        assert "knee" in session.skeleton.names and not session.markup.present[0, session.skeleton.index("knee")]


def test_templates_prompt_in_order_and_a_skeleton_saves_as_template(tmp_path: Path, own_templates: Path) -> None:
    asyncio.run(_test_templates(tmp_path, own_templates))


async def _test_templates(tmp_path: Path, own_templates: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("T")
        assert isinstance(app.screen, ChoicePrompt) and app.screen.choices[:3] == ["horse", "dog", "biped"]
        await pilot.press("down", "down", "enter")  # biped
        assert session.prompt() == "place: hips"
        await pilot.press("enter", "down", "enter")
        assert session.prompt() == "place: chest"
        await pilot.press("S", *"my_biped", "enter")
        assert (own_templates / "my_biped.json").is_file()
        await pilot.press("T")
        assert app.screen.choices[-1] == "my_biped"
        await pilot.press("escape")


def test_visibility_cycles_and_d_flips_the_bone_from_this_frame_on(tmp_path: Path) -> None:
    asyncio.run(_test_visibility_and_depth(tmp_path))


async def _test_visibility_and_depth(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    place_truth(session, truth, (0, 1, 2))
    session.select_frame(1)
    session.select_joint(session.skeleton.index("left_stifle"))
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        joint = session.joint
        used = session.current_depth_sign(joint)
        await pilot.press("d")
        assert session.markup.depth_signs[1, joint] == -used
        assert session.current_depth_sign(joint) == -used
        await pilot.press("v")
        assert session.markup.visibility[1, joint] == 2  # occluded: the point stays, as a guess
        await pilot.press("v")
        assert session.markup.visibility[1, joint] == 0 and not session.markup.present[1, joint]
        await pilot.press("v")  # round the cycle: visible again, where it was
        assert session.markup.visibility[1, joint] == 1 and session.markup.present[1, joint]
        assert session.markup.points[1, joint].tolist() == pytest.approx(truth[1, joint].tolist(), abs=1e-6)
        await pilot.press("u", "u")
        assert session.markup.visibility[1, joint] == 2


def test_carrying_over_a_partly_marked_frame_flags_only_what_was_lost(tmp_path: Path) -> None:
    folder, truth, visible = tracking_project(tmp_path, count=2)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for joint in range(5):
        session.select_joint(joint)
        session.place(*truth[0, joint])
    session.select_frame(1)
    assert session.suggest_from_previous() is None and session.pending is not None
    assert session.pending.shown[:5].all() and not session.pending.shown[5:].any()
    session.accept_suggestions()
    assert session.markup.present[1, :5].all() and not session.markup.present[1, 5:].any()
    assert not session.markup.review[1, 5:].any()  # never placed is not lost: no flag


def test_zoomed_in_a_click_lands_between_source_pixels(tmp_path: Path) -> None:
    asyncio.run(_test_zoomed_click(tmp_path))


async def _test_zoomed_click(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    (folder / "frames" / "frame_000001.png").unlink()  # a frame whose image went missing
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        picture = app.screen.query_one(MarkupPicture)
        await pilot.press("z", "z", "z")
        assert picture.view.zoom == 8
        assert picture.view.source_per_pixel < 0.25  # a cell is narrower than a source pixel
        await pilot.click(MarkupPicture, offset=(30, 10))
        x, y = picture.view.cell_to_source(30, 10)
        assert session.markup.points[0, 0].tolist() == pytest.approx([x, y])
        assert x != round(x) or y != round(y)  # stored as floats, not snapped to pixels
        await pilot.click(Timeline, offset=(7, 0))  # three frames, three columns each: the third frame
        assert session.frame == 2
        await pilot.press("comma", "comma")
        await pilot.press("ctrl+right", "ctrl+right")
        assert picture.view.centre[0] > x
        picture.post_message(MarkupPicture.Zoom(-1, x, y))  # what a wheel step down posts
        await pilot.pause()
        assert picture.view.zoom == 4
        await pilot.press("full_stop")
        assert session.frame == 1
        assert "cannot read frames/frame_000001.png" in str(app.screen.query_one("#info").render())


def test_space_plays_the_marked_frames_by_the_clock(tmp_path: Path) -> None:
    asyncio.run(_test_play(tmp_path))


async def _test_play(tmp_path: Path) -> None:
    folder = plain_project(tmp_path, count=8)
    now = [100.0]
    app = MarkupApp(MarkupSession.open(folder), clock=lambda: now[0])
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")
        now[0] += 3 / 30  # three frames' time at 30 fps
        await pilot.pause(0.25)
        assert app.session.frame == 3
        await pilot.press("space")
        now[0] += 1.0
        await pilot.pause(0.2)
        assert app.session.frame == 3 and app.session.frame_label() == "Frame 4/8"


def test_typed_depth_is_stored_undoable_and_used_by_the_reconstruction(tmp_path: Path) -> None:
    asyncio.run(_test_typed_depth(tmp_path))


async def _test_typed_depth(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("enter", "right", "right", "enter")  # root, then joint_2 beside it
        joint = session.joint
        assert session.joint_name == "joint_2"
        await pilot.press("D", *"0.5", "enter")
        assert session.markup.typed_depth[0, joint] == 0.5
        session.flush()  # the writer saves within a second of the edit; flush makes it now
        assert stored_markup(folder)["frames"][0]["typed_depth"] == {"joint_2": 0.5}
        reopened = MarkupSession.open(folder)
        assert reopened.markup.typed_depth[0, joint] == 0.5
        result = reconstruct_markup(session.markup, session.reconstruction_settings(), session.frame_time)
        depth = result.positions[0, joint, 2] - result.positions[0, 0, 2]
        assert depth == pytest.approx(0.5 * result.scale)  # typed in length units, written in pixels
        await pilot.press("D", "backspace", "enter")  # empty: from the reconstruction again
        assert np.isnan(session.markup.typed_depth[0, joint])
        await pilot.press("u")
        assert session.markup.typed_depth[0, joint] == 0.5
        await pilot.press("D", *"deep", "enter")  # not a number: a warning, nothing changes
        assert session.markup.typed_depth[0, joint] == 0.5


def test_keys_that_arrive_together_act_in_order(tmp_path: Path) -> None:
    asyncio.run(_test_keys_that_arrive_together_act_in_order(tmp_path))


async def _test_keys_that_arrive_together_act_in_order(tmp_path: Path) -> None:
    # Over SSH or with key repeat several keys come in one read: `j` then `right` `enter` must
    # place the next joint, not the one selected before (the cursor keys and enter are priority
    # bindings, which act as soon as they arrive; every other key must keep up with them).
    from textual import events

    folder = plain_project(tmp_path)
    app = open_app(folder, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("enter", "right", "right", "enter")  # root and joint_2 on the first frame
        before = session.markup.points[0].copy()
        await pilot.press("b", "J")  # building done; back to the root
        assert session.joint == 0 and not session.building
        for key, character in [("j", "j"), ("right", None), ("enter", None)]:
            app.post_message(events.Key(key, character))
        await pilot.pause()
        await pilot.pause()
        assert session.joint == 1
        assert session.markup.points[0, 0].tolist() == before[0].tolist()  # the root stays where it was
        step = app.screen.query_one(MarkupPicture).view.source_per_pixel
        assert session.markup.points[0, 1].tolist() == pytest.approx([before[1, 0] + step, before[1, 1]])


@pytest.mark.parametrize("typed, action", [("orbit", "orbit_check(30)"), ("top view", "top_check"),
                                           ("check depth", "next_unsure"), ("settings", "reconstruction_settings"),
                                           ("camera motion", "camera_setting")])
def test_the_palette_finds_the_3d_check_commands_by_their_names(tmp_path: Path, typed: str, action: str) -> None:
    asyncio.run(_test_the_palette_finds(tmp_path, typed, action))


async def _test_the_palette_finds(tmp_path: Path, typed: str, action: str) -> None:
    # The palette matches what is typed against the commands' titles only: "orbit" once found
    # "Place the selected joint (or, building...)" and not the orbit, titled "Turn the 3D check's view".
    from textual.fuzzy import Matcher

    from tui_mocap.ui.keys import title_of

    app = open_app(plain_project(tmp_path), tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        matcher = Matcher(typed)
        titles = [command.title for command in app.get_system_commands(app.screen)]
        wanted = title_of(next(b for b in app.screen.BINDINGS if b.action == action))
        assert max(titles, key=matcher.match) == wanted


def test_tracking_that_cannot_start_says_why_from_its_worker(tmp_path: Path) -> None:
    asyncio.run(_test_tracking_that_cannot_start_says_why(tmp_path))


async def _test_tracking_that_cannot_start_says_why(tmp_path: Path) -> None:
    session = MarkupSession.open(plain_project(tmp_path))
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("t")  # nothing placed: the worker posts why, the screen tells it
        await until_tracked(pilot)
        assert not app.screen.tracking
        assert [n.severity for n in app._notifications if n.message.startswith("nothing to track from")] == ["warning"]
