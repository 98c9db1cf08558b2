"""The 3D check on long projects: the window around an edit solved at once and spliced into
the last solve, then the whole clip; a stale whole-clip answer is dropped."""

from __future__ import annotations

import asyncio
import threading
from pathlib import Path

import numpy as np
from markup_projects import horse_frames, make_project
from test_markup_snapshots import marked_horse, settle_depth_check

from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup
from tui_mocap.markup_editor.depth_check import WHOLE_CLIP, ClipCheck, solve_clip, solve_window, window_rows
from tui_mocap.reconstruction.options import ReconstructionOptions
from tui_mocap.reconstruction.pipeline import run
from tui_mocap.ui.markup.markup_workers import ClipSolved, ClipUnsolved, WindowSolved, solve_for_the_check
from tui_mocap.workflows import take_snapshot


def marked_project(tmp_path: Path, frames: int):
    """A project of the trotting horse with every point of every frame the user's."""
    images, points, definition = horse_frames(frames)
    project = make_project(tmp_path / "horse.mocap", images)
    markup = empty_markup(definition, frames)
    markup.points[:] = points
    markup.visibility[:] = Visibility.VISIBLE
    markup.source[:] = PointSource.USER
    return take_snapshot(project, markup)


def test_a_window_that_covers_a_short_clip_is_the_whole_clip_solve(tmp_path: Path) -> None:
    snapshot = marked_project(tmp_path, 24)
    whole = solve_clip(snapshot)
    window = solve_window(snapshot, 12, whole.clip)
    assert window.span == whole.span == WHOLE_CLIP
    for field in ("signs", "unsure", "pixel_lengths", "root_path"):
        np.testing.assert_array_equal(getattr(window.clip, field), getattr(whole.clip, field))


def test_a_window_of_a_long_clip_is_spliced_into_the_last_solve(tmp_path: Path) -> None:
    """Outside the window the last solve stays as it was; inside, the window's signs are the
    whole clip's but where the window's own ends leave a sign less sure (a bone crossing the
    image plane is told from the frames on both sides of the crossing)."""
    frames, edited, half = 80, 40, 12
    snapshot = marked_project(tmp_path, frames)
    whole = solve_clip(snapshot).clip
    window = solve_window(snapshot, edited, whole, half)
    rows = window_rows(edited, frames, half)
    assert window.span == f"window {rows.start + 1}-{rows.stop}" == "window 29-53"
    outside = np.ones(frames, bool)
    outside[rows] = False
    np.testing.assert_array_equal(window.clip.signs[outside], whole.signs[outside])
    np.testing.assert_array_equal(window.clip.root_path[outside], whole.root_path[outside])
    bones = snapshot.markup.skeleton.parents >= 0
    agree = np.mean(window.clip.signs[rows][:, bones] == whole.signs[rows][:, bones])
    assert agree >= 0.9
    # the window keeps the clip's scale: its bones' lengths are the whole clip's, near enough
    np.testing.assert_allclose(window.clip.pixel_lengths[bones], whole.pixel_lengths[bones], rtol=0.1)
    assert window.clip.scale == whole.scale


def test_without_a_last_solve_the_window_stands_alone(tmp_path: Path) -> None:
    snapshot = marked_project(tmp_path, 40)
    window = solve_window(snapshot, 0, None, 5)
    assert window.span == "window 1-11"
    assert (window.clip.signs[11:] == 0).all() and np.isnan(window.clip.root_path[11:]).all()
    assert np.isfinite(window.clip.root_path[:11]).all()


# ---------------------------------------------------------------- the workers' answers

def test_a_cancelled_solve_posts_nothing_and_a_current_one_its_generation() -> None:
    posted: list = []
    check = ClipCheck(None, "root path as filmed", "", "window 3-9")
    solve_for_the_check(lambda: check, 4, posted.append, lambda: True)
    assert posted == []  # the next edit came while it solved
    solve_for_the_check(lambda: check, 4, posted.append, lambda: False, WindowSolved)
    (message,) = posted
    assert isinstance(message, WindowSolved) and message.generation == 4 and message.span == "window 3-9"


def test_a_solve_that_raises_is_told_and_answers_none() -> None:
    posted: list = []

    def broken() -> ClipCheck:
        raise ValueError("no")

    solve_for_the_check(broken, 2, posted.append, lambda: False)
    told, answer = posted
    assert isinstance(told, ClipUnsolved) and "ValueError: no" in told.text
    assert isinstance(answer, ClipSolved) and answer.clip is None and answer.generation == 2


def test_an_edit_cancels_the_whole_clip_solve_of_the_marks_before_it(tmp_path: Path, monkeypatch) -> None:
    asyncio.run(_an_edit_cancels_the_whole_clip_solve_of_the_marks_before_it(tmp_path, monkeypatch))


async def _an_edit_cancels_the_whole_clip_solve_of_the_marks_before_it(tmp_path: Path, monkeypatch) -> None:
    """The first whole-clip solve is held until after an edit: its answer, of the marks
    before the edit, is never shown; the one solved after the edit is."""
    import tui_mocap.ui.markup.screen as markup_screen

    release, started = threading.Event(), threading.Event()
    calls: list[int] = []

    def held_solve(snapshot):
        calls.append(len(calls))
        answer = solve_clip(snapshot)
        if len(calls) == 1:
            started.set()
            release.wait(20)
        return ClipCheck(answer.clip, f"solve {len(calls) if len(calls) > 1 else 1}", "", WHOLE_CLIP)

    monkeypatch.setattr(markup_screen, "solve_clip", held_solve)
    app = marked_horse(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        screen = app.screen
        shown: list[tuple[str, str]] = []
        take = screen._take_solve
        monkeypatch.setattr(screen, "_take_solve", lambda message: (shown.append((type(message).__name__, message.subtitle)),
                                                                    take(message)))
        for _ in range(400):
            if started.is_set():
                break
            await pilot.pause(0.05)
        assert started.is_set()
        before = screen._generation
        await pilot.press("d")  # an edit while the first solve runs
        await pilot.pause()
        assert screen._generation == before + 1
        release.set()
        await settle_depth_check(pilot)
        for _ in range(100):  # the first worker's thread ends after its answer was dropped
            if not any(w.group == "depth-check" and not w.is_finished for w in app.workers):
                break
            await pilot.pause(0.05)
        whole = [subtitle for kind, subtitle in shown if kind == "ClipSolved"]
        assert "solve 1" not in whole and whole and whole[-1].startswith("solve ")
        view = screen.query_one("DepthCheckView")
        assert view.border_subtitle == whole[-1] and view.border_title == f"3D check · {WHOLE_CLIP}"


# ---------------------------------------------------------------- the window starts from the last solve

def test_a_window_starting_from_the_last_solve_agrees_with_it_better_than_a_cold_one(tmp_path: Path) -> None:
    """Started from the whole clip's signs, lengths and scale (one pass), the window keeps
    the clip's answer where nothing changed, at least as well as a window solved afresh."""
    frames, edited, half = 80, 40, 12
    snapshot = marked_project(tmp_path, frames)
    whole = solve_clip(snapshot).clip
    rows = window_rows(edited, frames, half)
    bones = snapshot.markup.skeleton.parents >= 0
    started = solve_window(snapshot, edited, whole, half).clip
    cold = solve_window(snapshot, edited, None, half).clip
    agree = [float(np.mean(clip.signs[rows][:, bones] == whole.signs[rows][:, bones])) for clip in (started, cold)]
    assert agree[0] >= max(agree[1], 0.95)
    np.testing.assert_allclose(started.pixel_lengths[bones], whole.pixel_lengths[bones], rtol=0.03)


def test_a_sign_the_user_sets_in_the_window_wins_over_the_last_solves(tmp_path: Path) -> None:
    frames, edited, half = 80, 40, 12
    snapshot = marked_project(tmp_path, frames)
    whole = solve_clip(snapshot).clip
    joint = int(np.flatnonzero(snapshot.markup.skeleton.parents >= 0)[3])
    snapshot.markup.depth_signs[edited, joint] = -whole.signs[edited, joint]
    window = solve_window(snapshot, edited, whole, half).clip
    assert window.signs[edited, joint] == -whole.signs[edited, joint]


def test_lengths_given_in_the_options_are_the_reconstructions() -> None:
    """Without a refinement to fit them, the lengths of an earlier solve are used as given."""
    _, points, definition = horse_frames(20)
    lengths = np.where(definition.parents >= 0, np.linspace(0.5, 1.5, len(definition.parents)), np.nan)
    result = run(points, definition, None, ReconstructionOptions(lengths=lengths))
    np.testing.assert_array_equal(result.lengths, lengths)
