"""Mark-up behaviours: the visibility cycle, the placing prompt, typed depths in the
inspector, keyframes that need review, cuts in the footage, irregular grabs."""

from __future__ import annotations

import asyncio
from pathlib import Path

import numpy as np
from markup_projects import horse_project, plain_project

from tui_mocap.annotation.history import fill_tracked
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.markup_editor.timeline_cells import FrameState, frame_states, timeline_cells
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.markup.inspector import JointInspector
from tui_mocap.ui.markup.timeline import Timeline

SIZE = (100, 30)


def _fill_as_tracked(session: MarkupSession, frame: int, truth: np.ndarray) -> None:
    """Every joint of ``frame`` gets a tracked (not user-placed) point."""
    frames, joints = session.markup.points.shape[:2]
    points = np.full((frames, joints, 2), np.nan)
    points[frame] = truth[frame]
    confidence = np.zeros((frames, joints), np.float32)
    confidence[frame] = 0.9
    session._do(fill_tracked(session.markup, slice(None), points, confidence, np.zeros((frames, joints), bool)))


def test_v_cycles_visible_occluded_absent_visible_even_after_reopening(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    session = MarkupSession.open(folder)
    session.place(30.0, 20.0)
    names = []
    for _ in range(3):
        session.cycle_visibility()
        names.append(int(session.markup.visibility[0, 0]))
    assert names == [2, 0, 1]  # occluded, absent, visible
    assert session.markup.points[0, 0].tolist() == [30.0, 20.0]  # back where it was
    session.cycle_visibility()
    session.cycle_visibility()  # absent, and saved so
    reopened = MarkupSession.open(folder)
    reopened.cursor = (11.0, 12.0)
    message = reopened.cycle_visibility()  # nothing remembered: visible at the cursor, and said so
    assert reopened.markup.present[0, 0] and reopened.markup.points[0, 0].tolist() == [11.0, 12.0]
    assert "at the cursor" in message


def test_next_joint_prompt_skips_only_joints_the_user_placed(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    _fill_as_tracked(session, 1, truth)
    session.select_frame(1)
    session.select_joint(0)
    assert session.prompt().startswith("check: ")  # tracked: the user's eye is wanted
    session.place(*truth[1, 0])
    assert session.joint == 1  # the next joint, although the tracker gave it a point
    assert session.prompt().startswith("check: ")
    session.select_joint(0)
    assert session.prompt() == "next: place: " + session.skeleton.names[1].replace("_", " ")


def test_inspector_shows_a_typed_depth(tmp_path: Path) -> None:
    asyncio.run(_test_inspector_shows_a_typed_depth(tmp_path))


async def _test_inspector_shows_a_typed_depth(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = MarkupApp(MarkupSession.open(folder))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("enter", "right", "right", "enter")
        inspector = app.screen.query_one(JointInspector)
        assert "depth auto" in _text(inspector)
        await pilot.press("D", *"-0.25", "enter")
        assert "depth typed -0.25" in _text(inspector)
        await pilot.press("u")
        assert "depth auto" in _text(inspector)


def _text(widget) -> str:
    from rich.console import Console

    console = Console(width=60, record=True, file=open("/dev/null", "w"))
    console.print(widget.content)
    return console.export_text()


def test_a_keyframe_that_needs_review_stays_a_keyframe_on_the_timeline() -> None:
    present = np.ones((4, 2), bool)
    keyframes = np.array([True, True, False, False])
    review = np.array([[False, False], [True, False], [True, False], [False, False]])
    states = frame_states(present, keyframes, review)
    assert states.tolist() == [FrameState.KEYFRAME, FrameState.KEYFRAME_REVIEW, FrameState.REVIEW, FrameState.DONE]
    # many frames per column: the keyframe to review outranks a plain review frame
    assert timeline_cells(np.array([4, 5, 1, 1]), 2, 0)[0][0] == "◈"


def test_timeline_widget_shows_the_keyframe_to_review(tmp_path: Path) -> None:
    asyncio.run(_test_timeline_widget(tmp_path))


async def _test_timeline_widget(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = MarkupApp(MarkupSession.open(folder))
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.press("enter", "k")
        session.markup.review[0, 0] = True
        app.screen.redraw()
        await pilot.pause()
        timeline = app.screen.query_one(Timeline)
        assert str(timeline.render()).startswith("◈")
