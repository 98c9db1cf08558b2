"""Building and driving the capture app in tests."""

from __future__ import annotations

import asyncio
from pathlib import Path

from videos import write_video

from tui_mocap.project import Project, open_or_create
from tui_mocap.ui.capture import CaptureApp
from tui_mocap.ui.halfblock_picture import HalfBlockPicture
from tui_mocap.ui.capture.screen import CaptureScreen
from tui_mocap.video.source import open_source


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def make_app(folder: Path, count: int = 40, project: Project | None = None, source_path: Path | None = None) -> CaptureApp:
    video = source_path or write_video(folder / "clip.avi", count=count, fps=10.0)
    source = open_source(video)
    project = project or open_or_create(folder / "clip.mocap", source.info)
    return CaptureApp(source, project, clock=FakeClock())


def screen_of(app: CaptureApp) -> CaptureScreen:
    screen = app.screen
    assert isinstance(screen, CaptureScreen), screen
    return screen


async def settle(pilot, timeout: float = 5.0) -> None:
    """Wait until workers finished and the newest picture is on screen."""
    app = pilot.app
    await app.workers.wait_for_complete()
    await pilot.pause()
    for _ in range(int(timeout / 0.02)):
        screen = app.screen
        if isinstance(screen, CaptureScreen):
            await asyncio.get_running_loop().run_in_executor(None, screen.fetcher.wait_idle, 1.0)
            await pilot.pause()
            picture = screen.query_one("#saved-picture" if screen.view == "saved" else "#source-picture", HalfBlockPicture)
            wanted = _wanted_key(screen)
            if wanted is None or picture.shown_key == wanted:
                return
        await pilot.pause(0.02)
    raise AssertionError(f"picture never arrived: wanted {_wanted_key(app.screen) if isinstance(app.screen, CaptureScreen) else app.screen}")


def _wanted_key(screen: CaptureScreen):
    if screen.view == "saved":
        selected = screen.selected_frame
        return None if selected is None else ("saved", selected.index)
    return ("source", screen.playback.frame)


def run_async(test):
    """Run an ``async def`` test on a fresh event loop (no asyncio plugin is required)."""
    import functools
    import inspect

    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        return asyncio.run(test(*args, **kwargs))

    wrapper.__signature__ = inspect.signature(test)
    return wrapper
