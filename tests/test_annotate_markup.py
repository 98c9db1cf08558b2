"""From capture to mark-up and back, in one ``tui-mocap annotate`` app on one project."""

from __future__ import annotations

import asyncio
from pathlib import Path

from capture_app import FakeClock, settle
from videos import write_video

from tui_mocap.project import load_project, open_or_create
from tui_mocap.ui.capture.screen import CaptureScreen
from tui_mocap.ui.annotate import AnnotateApp
from tui_mocap.ui.markup.screen import MarkupScreen
from tui_mocap.video.source import open_source


def annotate_app(tmp_path: Path, open_markup: bool = False) -> AnnotateApp:
    video = tmp_path / "clip.avi"
    if not video.exists():
        write_video(video, count=20, fps=10.0)
    source = open_source(video)
    return AnnotateApp(source, open_or_create(tmp_path / "clip.mocap", source.info), FakeClock(), open_markup)


def test_m_marks_up_the_grabbed_frames_and_escape_goes_back_to_capture(tmp_path: Path) -> None:
    asyncio.run(_capture_then_markup(tmp_path))


async def _capture_then_markup(tmp_path: Path) -> None:
    app = annotate_app(tmp_path)
    async with app.run_test(size=(100, 30)) as pilot:
        await settle(pilot)
        await pilot.press("m")  # nothing grabbed yet: told so, capture stays
        assert isinstance(app.screen, CaptureScreen)
        await pilot.press("c", "right", "right", "c")
        await settle(pilot)
        await pilot.press("m")
        assert isinstance(app.screen, MarkupScreen)
        assert app.screen.session.frame_count == 2
        await pilot.press("enter", "m")  # m is capture's key: it does nothing in mark-up
        assert isinstance(app.screen, MarkupScreen)
        await pilot.press("escape")
        assert isinstance(app.screen, CaptureScreen)
        await pilot.press("right", "c")
        await settle(pilot)
        await pilot.press("m")
        session = app.screen.session
        assert session.frame_count == 3 and session.markup.present[:, 0].tolist() == [True, False, False]
    stored = load_project(tmp_path / "clip.mocap").markup_view()
    assert stored is not None and stored.present[:, 0].tolist() == [True, False, False]


def test_a_project_with_frames_opens_in_mark_up(tmp_path: Path) -> None:
    asyncio.run(_resume(tmp_path))


async def _resume(tmp_path: Path) -> None:
    app = annotate_app(tmp_path)
    async with app.run_test(size=(100, 30)) as pilot:
        await settle(pilot)
        await pilot.press("c")
        await settle(pilot)
    again = annotate_app(tmp_path, open_markup=True)
    async with again.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        assert isinstance(again.screen, MarkupScreen)
        await pilot.press("escape")
        assert isinstance(again.screen, CaptureScreen)
