"""Tracking suggestions: unsure tracked points are shown dim, left out of the
reconstruction, and count once the user accepts them (A) or moves them; stepping onto an
empty frame suggests the tracked skeleton without writing anything."""

from __future__ import annotations

import asyncio
import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from markup_projects import horse_project
from rich.console import Console

from tui_mocap.annotation.markup import PointSource
from tui_mocap.cli import main
from tui_mocap.markup_editor.overlay import JOINT_SUGGESTED, JOINT_VISIBLE, draw_overlay, joint_colour
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.markup_editor.tracking_plan import TrackingResult
from tui_mocap.markup_editor.viewport import ImageViewport
from tui_mocap.project import load_project
from tui_mocap.project.markup_store import MARKUP_FILE, read_markup_file
from tui_mocap.workflows import reconstruct_markup
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.markup.inspector import JointInspector

SIZE = (100, 30)
UNSURE = 0.3  # the fabricated tracker's confidence in the joints it is unsure of


def suggested_session(tmp_path: Path) -> tuple[MarkupSession, np.ndarray, np.ndarray]:
    """A horse placed by the user on frames 1 and 4; frames 2 and 3 filled by tracking that
    is sure of 40% of the joints and unsure of the rest (30% of all points suggested).
    Returns the session, the true points and the (joints,) mask of unsure joints."""
    folder, truth = horse_project(tmp_path, count=4)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for frame in (0, 3):
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    joints = len(session.skeleton.joints)
    unsure = np.arange(joints) < round(0.6 * joints)
    points = np.full((4, joints, 2), np.nan)
    points[1:3] = truth[1:3]
    confidence = np.zeros((4, joints))
    confidence[1:3] = np.where(unsure, UNSURE, 0.9)
    session.apply_tracking(TrackingResult(points, confidence, (confidence < 0.5) & np.isfinite(points).all(-1)))
    session.select_frame(0)
    return session, truth, unsure


def test_unsure_tracked_points_are_suggestions_kept_in_the_document(tmp_path: Path) -> None:
    session, _, unsure = suggested_session(tmp_path)
    markup = session.markup
    assert (markup.suggested[1:3] == unsure).all() and not markup.suggested[[0, 3]].any()
    assert (markup.source[1:3][:, ~unsure] == PointSource.TRACKED).all()
    session.flush()
    reopened = load_project(session.project.folder).markup_view()
    assert reopened is not None and (reopened.suggested == markup.suggested).all()
    stored, _ = read_markup_file(session.project.folder / MARKUP_FILE, session.project.markup_limits())
    assert int(stored.rows.source.max()) == PointSource.SUGGESTED


def test_a_mark_up_file_of_version_1_still_opens(tmp_path: Path) -> None:
    session, _, _ = suggested_session(tmp_path)
    session.flush()
    path = session.project.folder / MARKUP_FILE
    with np.load(path) as archive:
        arrays = {name: archive[name] for name in archive.files}
    arrays["version"] = np.array(1, np.int64)
    arrays["source"] = np.minimum(arrays["source"], PointSource.TRACKED)  # version 1 had no suggestions
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())
    stored, _ = read_markup_file(path, session.project.markup_limits())
    assert stored.rows.present.any() and not stored.rows.suggested.any()


def test_the_reconstruction_treats_suggestions_as_absent(tmp_path: Path) -> None:
    session, _, _ = suggested_session(tmp_path)
    markup = session.markup
    suggested = markup.suggested
    moved = replace(markup, points=np.where(suggested[..., None], markup.points + 40.0, markup.points))
    absent = replace(markup, points=np.where(suggested[..., None], np.nan, markup.points),
                     visibility=np.where(suggested, 0, markup.visibility).astype(np.int8))
    used = reconstruct_markup(markup).motion.values
    assert np.allclose(reconstruct_markup(moved).motion.values, used)  # where a suggestion lies does not matter
    assert np.allclose(reconstruct_markup(absent).motion.values, used)  # it is as if it were not there
    session.select_frame(1)
    session.accept_suggestions()
    assert not np.allclose(reconstruct_markup(session.markup).motion.values, used)  # accepted, it counts


def test_suggestions_are_drawn_dim(tmp_path: Path) -> None:
    session, _, unsure = suggested_session(tmp_path)
    session.select_frame(1)
    session.select_joint(int(np.flatnonzero(~unsure)[0]))
    overlay = session.overlay(with_cursor=False)
    assert (overlay.suggested == unsure).all()
    some_unsure, some_sure = int(np.flatnonzero(unsure)[0]), int(np.flatnonzero(~unsure)[-1])
    assert joint_colour(overlay, some_unsure) == JOINT_SUGGESTED
    assert joint_colour(overlay, some_sure) == JOINT_VISIBLE
    view = ImageViewport(session.image_width, session.image_height, session.image_width, session.image_height // 2)
    canvas = draw_overlay(np.zeros((view.pixel_height, view.pixel_width, 3), np.uint8), view, overlay)
    assert (canvas == JOINT_SUGGESTED).all(axis=-1).sum() > 0
    session.select_frame(0)  # the user's frame: nothing dim
    canvas = draw_overlay(np.zeros_like(canvas), view, session.overlay(with_cursor=False))
    assert (canvas == JOINT_SUGGESTED).all(axis=-1).sum() == 0


def inspector_text(app: MarkupApp) -> str:
    console = Console(width=80, record=True, file=io.StringIO())
    console.print(app.screen.query_one(JointInspector).content)
    return console.export_text()


def test_a_accepts_the_frames_suggestions_and_moving_one_makes_it_the_users(tmp_path: Path) -> None:
    asyncio.run(_test_accept_and_move(tmp_path))


async def _test_accept_and_move(tmp_path: Path) -> None:
    session, truth, unsure = suggested_session(tmp_path)
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("full_stop")  # frame 2: it has points, nothing is tracked on stepping
        assert session.frame == 1 and session.pending is None
        joint = int(np.flatnonzero(unsure)[0])
        session.select_joint(joint)
        app.screen.redraw()
        assert session.joint_details()["state"] == f"suggested (tracked, {UNSURE:.2f} sure)"
        assert f"suggested (tracked, {UNSURE:.2f} sure)" in inspector_text(app)
        assert session.prompt().startswith("suggested: ")
        edits = len(session.history.done)
        await pilot.press("A")
        assert not session.markup.suggested[1].any() and session.markup.used[1].all()
        assert not session.markup.review[1].any()  # looked at and accepted: nothing left to review
        assert session.markup.suggested[2].any()  # only this frame's
        assert any("accepted" in n.message for n in app._notifications)
        assert len(session.history.done) == edits + 1
        await pilot.press("A")
        assert any("no tracking suggestions on this frame" in n.message for n in app._notifications)
        await pilot.press("full_stop")  # frame 3: enter on a suggestion places it where the cursor is
        session.select_joint(joint)
        await pilot.press("right", "enter")
        assert session.markup.source[2, joint] == PointSource.USER and session.markup.used[2, joint]
        other = int(np.flatnonzero(unsure)[1])
        session.select_joint(other)
        session.drag_start(other)
        session.drag_to(*(truth[2, other] + 1.0))
        assert session.markup.suggested[2, other]  # a drag changes the document when it ends
        assert session.drag_end() is not None
        assert session.markup.source[2, other] == PointSource.USER
        assert session.markup.points[2, other].tolist() == pytest.approx((truth[2, other] + 1.0).tolist())


def test_moving_a_suggestion_tracked_on_stepping_takes_the_frame_in_as_one_step(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for joint in range(len(session.skeleton.joints)):
        session.select_joint(joint)
        session.place(*truth[0, joint])
    edits = len(session.history.done)
    session.select_frame(1)
    assert session.suggest_from_previous() is None
    pending = session.pending
    assert pending is not None and not session.markup.present[1].any()
    joint = 2
    session.drag_start(joint)
    session.drag_to(*(pending.points[joint] + 2.0))
    session.drag_end()
    markup = session.markup
    assert markup.source[1, joint] == PointSource.USER
    others = pending.shown.copy()
    others[joint] = False
    assert markup.present[1][others].all()  # the rest of the suggestions came in with the move ...
    sure = others & ~pending.review
    assert (markup.source[1][sure] == PointSource.TRACKED).all()  # ... as tracked where the tracker was sure
    assert (markup.source[1][others & pending.review] == PointSource.SUGGESTED).all()  # ... suggestions elsewhere
    assert len(session.history.done) == edits + 1
    session.undo()
    assert not session.markup.present[1].any()


def test_w_and_convert_say_plainly_when_many_points_were_left_out(tmp_path: Path, capsys) -> None:
    session, _, _ = suggested_session(tmp_path)
    share = session.suggestion_share()
    assert 0.2 < share < 0.5
    said = f"{share:.0%} of the points are tracking suggestions not yet accepted: they were left out"
    asyncio.run(_test_w_warns(session, said))
    session.flush()
    assert main(["convert", str(session.project.folder), "-o", str(tmp_path / "out.bvh")]) == 0
    err = capsys.readouterr().err
    assert said in err and "press A on a frame" in err
    for frame in (1, 2):  # all accepted: nothing to say
        session.select_frame(frame)
        session.accept_suggestions()
    session.flush()
    assert main(["convert", str(session.project.folder), "-o", str(tmp_path / "out.bvh")]) == 0
    assert "tracking suggestions" not in capsys.readouterr().err


async def _test_w_warns(session: MarkupSession, said: str) -> None:
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("w")
        await app.workers.wait_for_complete()  # the BVH is written in a thread
        await pilot.pause()
        messages = [n.message for n in app._notifications if n.message.startswith("wrote")]
        assert messages and said in messages[-1]


def test_stepping_onto_an_empty_frame_changes_nothing_on_disk(tmp_path: Path) -> None:
    asyncio.run(_test_stepping_writes_nothing(tmp_path))


async def _test_stepping_writes_nothing(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for joint in range(len(session.skeleton.joints)):
        session.select_joint(joint)
        session.place(*truth[0, joint])
    session.flush()
    names = ("markup.npz", "history.npz")
    before = {name: (folder / name).read_bytes() for name in names}
    document = json.loads((folder / "project.json").read_text())
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("full_stop")
        assert session.pending is not None and "suggested from tracking" in str(app.screen.query_one("#info").render())
        await pilot.press("full_stop")  # on to frame 3: frame 2's suggestions were never written
        await pilot.pause(0.7)
        session.flush()
        assert {name: (folder / name).read_bytes() for name in names} == before
        after = json.loads((folder / "project.json").read_text())
        # Only where the editor was changes (so reopening comes back to that frame).
        assert {k: v for k, v in after.items() if k != "editor"} == {k: v for k, v in document.items() if k != "editor"}
        assert after["editor"]["frame"] == session.project.indices[2]
    assert not load_project(folder).markup_view().present[1:].any()
