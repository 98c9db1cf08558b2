"""Learnt suggestions are told from tracked ones: the inspector, the prompt and the tree say
"predicted, sure 83%", kept through saving the project, and no longer once the point is
moved, accepted or the run undone."""

from __future__ import annotations

import asyncio
from pathlib import Path

import numpy as np
import pytest
from test_prelabel import placed_session
from test_suggested_points import SIZE, inspector_text

from tui_mocap.annotation.history import apply_edit
from tui_mocap.annotation.markup import empty_markup
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
from tui_mocap.learning import project_prelabel
from tui_mocap.learning.project_prelabel import PREDICTED_KEY, PrelabelResult, fill_predicted, predicted_points
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.markup_editor.tracking_plan import TrackingResult
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.markup.tree import STATE_GLYPHS, SkeletonTree


def test_the_inspector_says_predicted_and_how_sure(tmp_path: Path) -> None:
    asyncio.run(_test_inspector(tmp_path))


async def _test_inspector(tmp_path: Path) -> None:
    session, truth = placed_session(tmp_path, count=6, frames=(0, 3))
    session.apply_prelabel(session.compute_prelabel(session.plan_prelabel()))
    # Frame 5 is tracked afterwards: its unsure points are the tracker's suggestions.
    joints = len(session.skeleton.joints)
    points = np.full((6, joints, 2), np.nan)
    points[5] = truth[5] + 0.5
    confidence = np.where(np.arange(6)[:, None] == 5, 0.3, 0.0) * np.ones((1, joints))
    session.apply_tracking(TrackingResult(points, confidence, np.isfinite(points).all(-1)))
    predicted = predicted_points(session.markup)
    assert predicted[[1, 2, 4]].all() and not predicted[[0, 3, 5]].any()
    assert session.markup.suggested[5].all()

    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        session.select_frame(1)
        session.select_joint(2)
        app.screen.redraw()
        await pilot.pause()
        sure = f"{session.markup.confidence[1, 2]:.0%}"
        assert session.joint_details()["state"] == f"predicted, sure {sure}"
        assert f"predicted, sure {sure}" in inspector_text(app)
        assert session.prompt().startswith("predicted: ") and "tracked" not in session.prompt()
        tree = app.screen.query_one(SkeletonTree)
        glyph, colour = STATE_GLYPHS["predicted"]
        assert str(tree._joint_nodes[2].label).startswith(glyph) and colour != STATE_GLYPHS["suggested"][1]
        assert session.joint_states()[2] == "predicted"

        session.select_frame(5)  # the tracker's suggestion reads as before
        app.screen.redraw()
        await pilot.pause()
        assert session.joint_details()["state"] == "suggested (tracked, 0.30 sure)"
        assert session.joint_states()[2] == "suggested"

        session.select_frame(1)
        await pilot.press("A")  # accepted: it counts, and is no longer a prediction
        assert not predicted_points(session.markup)[1].any() and session.markup.used[1].all()
        session.select_frame(2)
        session.select_joint(4)
        session.place(*truth[2, 4])  # moved: the user's
        assert not predicted_points(session.markup)[2, 4] and predicted_points(session.markup)[2, 3]
    session.flush()
    session.project.close()

    reopened = MarkupSession.open(session.project.folder)
    try:
        kept = predicted_points(reopened.markup)
        assert kept[4].all() and kept[2, 3] and not kept[2, 4] and not kept[[1, 5]].any()
        reopened.undo()  # the move
        reopened.undo()  # the accept
        reopened.undo()  # the track
        reopened.undo()  # the pre-labelling: nothing is left to read as predicted
        assert not reopened.markup.present[[1, 2, 4]].any() and not predicted_points(reopened.markup).any()
    finally:
        reopened.project.close()


def test_the_record_of_predicted_points_stays_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    markup = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 5)
    first = PrelabelResult(np.array([0, 1]), np.full((2, 2, 2), 3.0), np.full((2, 2), 0.9), [], None)
    apply_edit(markup, fill_predicted(markup, first))
    monkeypatch.setattr(project_prelabel, "RECORDED_CHARS", 3 * (2 * project_prelabel.POINT_CHARS + project_prelabel.ROW_CHARS))
    second = PrelabelResult(np.array([2, 3]), np.full((2, 2, 2), 4.0), np.full((2, 2), 0.9), [], None)
    apply_edit(markup, fill_predicted(markup, second))
    # This run's 4 points first, then the earlier rows while they fit (3 rows): row 1 is left out.
    assert markup.extra[PREDICTED_KEY]["rows"] == [0, 2, 3]
    assert predicted_points(markup).tolist() == [[True, True], [False, False], [True, True], [True, True], [False, False]]
    assert markup.suggested[1].all()  # still a suggestion, read as the tracker's


def test_the_record_counts_the_empty_joints_of_its_rows() -> None:
    import json

    joints = 25
    markup = empty_markup(SkeletonDefinition(tuple([JointSpec("j0")] + [JointSpec(f"j{j}", f"j{j - 1}") for j in range(1, joints)])),
                          30_000)
    points = np.full((30_000, joints, 2), np.nan)
    points[:, 0] = 1234.5678  # one predicted joint a row: the other 24 are written as nulls
    result = PrelabelResult(np.arange(30_000), points, np.full((30_000, joints), 0.9), [], None)
    apply_edit(markup, fill_predicted(markup, result))
    written = len(json.dumps(markup.extra[PREDICTED_KEY]))
    assert written <= project_prelabel.RECORDED_CHARS and len(markup.extra[PREDICTED_KEY]["rows"]) > 1000


def test_undoing_a_second_run_reads_the_first_runs_points_as_predicted_again() -> None:
    markup = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 3)
    first = fill_predicted(markup, PrelabelResult(np.array([1, 2]), np.full((2, 2, 2), 3.0), np.full((2, 2), 0.9), [], None))
    apply_edit(markup, first)
    second = fill_predicted(markup, PrelabelResult(np.array([1]), np.full((1, 2, 2), 7.0), np.full((1, 2), 0.8), [], None))
    apply_edit(markup, second)
    assert predicted_points(markup)[1:].all()
    apply_edit(markup, second, forward=False)  # back to the first run's points
    np.testing.assert_array_equal(markup.points[1], np.full((2, 2), 3.0))
    assert predicted_points(markup)[1:].all()
    assert project_prelabel.predicted_in_row(markup, 1).all()
    apply_edit(markup, first, forward=False)  # nothing predicted is left
    assert not predicted_points(markup).any()
