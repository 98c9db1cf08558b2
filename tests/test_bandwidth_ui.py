"""The budget in the screens: the painter repaints only changed rows, the capture picture
is reduced while playing on a thin budget (and says so), a marker moved in the mark-up
repaints only the rows it touches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from capture_app import make_app, run_async, screen_of, settle
from textual.app import App, ComposeResult

from tui_mocap.ui.halfblock_picture import HalfBlockPicture, cells_to_strips, terminal_backlog
from tui_mocap.ui.picture_budget import BANDWIDTH_HELP
from tui_mocap.video.halfblock import CellImage


class OnePicture(App):
    def compose(self) -> ComposeResult:
        yield HalfBlockPicture(id="picture")


def show(picture: HalfBlockPicture, key: str, keys: np.ndarray) -> np.ndarray | None:
    return picture.show(key, cells_to_strips(CellImage(keys)), keys.shape[1], keys)


@run_async
async def test_the_painter_repaints_only_the_rows_that_changed() -> None:
    app = OnePicture()
    async with app.run_test(size=(40, 12)) as pilot:
        picture = app.query_one(HalfBlockPicture)
        first = np.zeros((6, 20), np.uint32)
        assert show(picture, "a", first) is None  # nothing comparable shown: all of it
        await pilot.pause()
        second = first.copy()
        second[2, 5] = 1 << 15
        ends = show(picture, "b", second)
        assert ends is not None and ends.tolist() == [0, 0, 6, 0, 0, 0]
        await pilot.pause()
        top, left = (12 - 6) // 2, (40 - 20) // 2
        assert picture.render_line(top + 2).text[left + 5] == "▀"
        assert show(picture, "c", second.copy()).tolist() == [0] * 6  # the same picture: nothing to send
        assert show(picture, "d", np.zeros((3, 20), np.uint32)) is None  # another size: all of it


@run_async
async def test_the_backlog_is_read_without_a_terminal() -> None:
    app = OnePicture()
    async with app.run_test(size=(40, 12)):
        assert terminal_backlog(app) == 0  # the test driver has no writer thread


def test_a_write_in_progress_counts_as_backlog() -> None:
    """The writer thread's item is pending from taking it until it asks the size again."""
    import queue
    import threading
    from types import SimpleNamespace

    writes: queue.Queue = queue.Queue()
    started, release, done = threading.Event(), threading.Event(), threading.Event()

    def run() -> None:  # as Textual's WriterThread.run: get, write, qsize
        writes.get()
        started.set()
        release.wait(5)
        writes.qsize()
        done.set()

    writer = threading.Thread(target=run)
    app = SimpleNamespace(_driver=SimpleNamespace(_writer_thread=writer))
    writer._queue = writes
    assert terminal_backlog(app) == 0
    writer.start()
    writes.put("picture")
    started.wait(5)
    writes.put("status line")
    assert terminal_backlog(app) == 2  # one being written, one waiting
    writes.get_nowait()
    release.set()
    done.wait(5)
    writer.join(5)
    assert terminal_backlog(app) == 0


@run_async
async def test_playing_on_a_thin_budget_reduces_the_picture_and_the_header_says_why(tmp_path: Path,
                                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TUI_MOCAP_BANDWIDTH", "8k")
    app = make_app(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await settle(pilot)
        screen = screen_of(app)
        budget = screen.picture_budget
        assert budget is not None and budget.budget.rate == 8 * 1024
        picture = screen.query_one("#source-picture", HalfBlockPicture)
        full = picture.size_shown
        await pilot.press("space")
        for step in range(40):  # the clock is the test's: each step is one frame of the clip
            app.clock.now += 0.1
            await pilot.pause(0.03)
        assert budget.budget.level > 0
        header = screen.query_one("#info").parts[2]
        assert any(part.startswith("picture reduced") and "budget 8 KiB/s" in part for part in header)
        await pilot.press("space")
        await settle(pilot)
        assert picture.size_shown == full  # paused: the full picture again, and the header says so
        assert not any(part.startswith("picture reduced") for part in screen.query_one("#info").parts[2])


@run_async
async def test_a_bad_environment_setting_is_a_warning_not_a_crash(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TUI_MOCAP_BANDWIDTH", "fast")
    app = make_app(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await settle(pilot)
        assert screen_of(app).picture_budget.budget.rate == 0
        assert any("expected bytes per second" in n.message for n in app._notifications)


@run_async
async def test_the_setting_is_in_the_keys_help(tmp_path: Path) -> None:
    from tui_mocap.ui.dialogs import HelpScreen

    app = make_app(tmp_path)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen) and BANDWIDTH_HELP[0] in app.screen.text


def test_the_reduced_picture_renders_at_80x24(tmp_path: Path, snap_compare) -> None:
    """Playing at the ladder's last step (1/2 size, wide cells, 3 levels), the clock held."""
    app = make_app(tmp_path)

    async def playing_reduced(pilot) -> None:
        await settle(pilot)
        screen = screen_of(pilot.app)
        budget = screen.picture_budget.budget
        budget.level = len(budget.steps) - 1
        await pilot.press("space")
        await settle(pilot)
        pilot.app.clear_notifications()
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=playing_reduced)


@run_async
async def test_moving_a_marker_repaints_only_the_rows_it_touches(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from markup_projects import horse_project

    from tui_mocap.markup_editor.session import MarkupSession
    from tui_mocap.ui.markup import MarkupApp
    from tui_mocap.ui.markup.markup_picture import MarkupPicture

    monkeypatch.setenv("TUI_MOCAP_TEMPLATES", str(tmp_path / "templates"))
    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    session.select_joint(0)
    session.place(*truth[0, 0])
    app = MarkupApp(session)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        picture = app.screen.query_one(MarkupPicture)
        repainted: list = []
        show = picture.show

        def recording(*args, **kwargs):
            repainted.append(show(*args, **kwargs))
            return repainted[-1]

        picture.show = recording
        session.place(truth[0, 0][0] + 6, truth[0, 0][1])
        app.screen.redraw(picture_only=True)
        await pilot.pause()
        ends = repainted[-1]
        assert ends is not None and 0 < np.count_nonzero(ends) <= 6  # of the picture's rows
        assert np.count_nonzero(ends) < picture.size_shown[1] / 3
