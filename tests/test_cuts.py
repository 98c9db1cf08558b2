"""Cuts and jumps in the footage stop tracking: measured on Muybridge's held photographs
and on a rendered textured video with another shot spliced in."""

from __future__ import annotations

import asyncio
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import corpus_file
from markup_projects import make_project, until_tracked

from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.markup_editor.tracking_plan import Span, plan_tracking, run_tracking, split_at_cuts
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse
from tui_mocap.synthetic.textured_video import render_textured_video
from tui_mocap.tracking.cuts import Cut, StepChange, cuts_in, find_cuts, measure_steps
from tui_mocap.ui.markup import MarkupApp

CUT_AT = 6  # the first frame of the spliced-in shot


def _trot(count: int, size=(480, 270)):
    motion = trotting_horse(frames=count, fps=60.0, stride_frames=48.0)
    return orthographic_view(motion, 0.75, size, HORSE_END_NAMES, length_unit=100.0)


@pytest.fixture(scope="module")
def spliced():
    """11 frames of a trotting horse; from frame 6 on, another shot (other textures, the
    horse elsewhere). Returns (frames, true points)."""
    view = _trot(11)
    first = render_textured_video(view.points, view.positions[..., 2], size=(480, 270), radius=6.0, seed=3)
    moved = view.points + np.array([60.0, -25.0])
    second = render_textured_video(moved, view.positions[..., 2], size=(480, 270), radius=6.0, seed=21)
    frames = first.frames[:CUT_AT] + second.frames[CUT_AT:]
    truth = np.concatenate([view.points[:CUT_AT], moved[CUT_AT:]])
    return frames, truth


def test_a_spliced_in_shot_is_found_and_nothing_else(spliced) -> None:
    frames, _ = spliced
    cuts = cuts_in(frames, range(len(frames)))
    assert [cut.frame for cut in cuts] == [CUT_AT]
    assert "cut" in cuts[0].reason or "jump" in cuts[0].reason


def test_a_pan_is_not_a_jump(spliced) -> None:
    frames, _ = spliced
    panned = [np.roll(frame, 5 * i, axis=1) for i, frame in enumerate(frames[:CUT_AT])]
    assert cuts_in(panned, range(len(panned))) == []


def test_muybridge_jumps_between_held_photographs() -> None:
    path = corpus_file("video/muybridge_race_horse_gallop.mp4")
    capture = cv2.VideoCapture(str(path))
    frames = []
    while len(frames) < 24:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(frame)
    steps = measure_steps(frames, range(len(frames)))
    changes = np.array([step.change for step in steps])
    held = changes < 1.0  # the same photograph shown again
    cuts = cuts_in(frames, range(len(frames)))
    assert held.sum() >= len(steps) // 2
    assert sorted(cut.frame for cut in cuts) == (np.flatnonzero(~held) + 1).tolist()  # every new photograph, only those
    assert all("jump" in cut.reason or "cut" in cut.reason for cut in cuts)
    # Only the new photographs: a clip of just the distinct photographs has no jumps.
    distinct = [frames[0]] + [frames[cut.frame] for cut in cuts]
    assert cuts_in(distinct, range(len(distinct))) == []


def test_spans_stop_at_cuts() -> None:
    cut = Cut(6, "a jump", 20.0, 0.5, 0.2)
    spans, used = split_at_cuts((Span(3, -1, (0,), False), Span(0, 10, (0, 1), True), Span(10, 20, (1,), False),
                                 Span(10, 4, (2,), False)), [cut])
    assert [(s.start, s.stop, s.joints, s.between) for s in spans] == [
        (3, -1, (0,), False), (0, 6, (0, 1), False), (10, 5, (0, 1), False), (10, 20, (1,), False),
        (10, 5, (2,), False)]
    assert used == (cut,)
    assert split_at_cuts((Span(0, 10, (0,), True),), []) == ((Span(0, 10, (0,), True),), ())


def _spliced_session(tmp_path: Path, spliced) -> MarkupSession:
    frames, truth = spliced
    folder = tmp_path / "spliced.mocap"
    make_project(folder, [cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR) for frame in frames], fps=60.0)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for frame in (0, 10):
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    return session


def test_tracking_does_not_cross_a_cut(tmp_path: Path, spliced) -> None:
    _, truth = spliced
    session = _spliced_session(tmp_path, spliced)
    result = run_tracking(plan_tracking(session.markup), session.read_frame_for_tracking)
    assert [cut.frame for cut in result.cuts] == [CUT_AT]
    tracked = np.isfinite(result.points).all(axis=-1)
    assert tracked[1:CUT_AT].mean() > 0.9 and tracked[CUT_AT:10].mean() > 0.9  # each side from its own keyframe
    error = np.linalg.norm(result.points - truth, axis=-1)[tracked]
    assert np.median(error) < 1.0 and np.percentile(error, 90) < 3.0  # nothing dragged across the cut


def test_the_mark_up_screen_says_where_tracking_stopped(tmp_path: Path, spliced) -> None:
    asyncio.run(_test_the_mark_up_screen_says_where_tracking_stopped(tmp_path, spliced))


async def _test_the_mark_up_screen_says_where_tracking_stopped(tmp_path: Path, spliced) -> None:
    session = _spliced_session(tmp_path, spliced)
    app = MarkupApp(session)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("t")
        await until_tracked(pilot)
        messages = [n for n in app._notifications if "tracking stopped" in n.message]
        assert messages and messages[0].severity == "warning"
        assert f"before Frame {CUT_AT + 1}/11" in messages[0].message
        assert not session.markup.review[CUT_AT - 1].all()  # frames by the cut are tracked, not flagged lost


def test_stepping_onto_the_frame_after_a_cut_does_not_carry_the_skeleton(tmp_path: Path, spliced) -> None:
    session = _spliced_session(tmp_path, spliced)
    session.select_frame(CUT_AT - 1)
    for joint in range(len(session.skeleton.joints)):
        session.select_joint(joint)
        session.place(*spliced[1][CUT_AT - 1, joint])
    session.select_frame(CUT_AT)
    message = session.suggest_from_previous()
    assert message is not None and message.startswith("not carried over") and "cut" in message
    assert not session.markup.present[CUT_AT].any() and session.pending is None


def _dim(frame: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A quarter of the light, 0.6 of the contrast and 4 grey levels of sensor noise."""
    light = frame.astype(np.float32)
    mean = float(light.mean())
    return np.clip(np.round(0.5 * (mean + 0.3 * (light - mean)) + rng.normal(0, 4.0, light.shape)), 0, 255).astype(np.uint8)


def test_a_splice_in_dim_noisy_footage_is_found_by_the_picture_and_a_pan_is_not(spliced) -> None:
    frames, _ = spliced
    rng = np.random.default_rng(0)
    panned = [_dim(np.roll(frame, 8 * i, axis=1), rng) for i, frame in enumerate(frames[:CUT_AT])]
    dim = panned + [_dim(frame, rng) for frame in frames[CUT_AT:]]
    steps = measure_steps(dim, range(len(dim)))
    assert steps[CUT_AT - 1].change < 3.0  # too little change in grey levels to say so
    assert [cut.frame for cut in find_cuts(steps, range(len(dim)))] == [CUT_AT]
    assert max(s.likeness for i, s in enumerate(steps) if i != CUT_AT - 1) > 3 * steps[CUT_AT - 1].likeness


def test_corners_lost_in_one_picture_are_no_cut() -> None:
    # A blurred, noisy step of a pan: most corners fail there and back, the picture is the same.
    lost = [StepChange(2.4, 0.1, 0.97), StepChange(4.5, 0.9, 0.93), StepChange(2.6, 0.1, 0.96)]
    assert find_cuts(lost, [0, 1, 2, 3]) == []
    changed = [StepChange(2.4, 0.1, 0.97), StepChange(4.5, 0.9, 0.1), StepChange(2.6, 0.1, 0.96)]
    assert [cut.frame for cut in find_cuts(changed, [0, 1, 2, 3])] == [2]
