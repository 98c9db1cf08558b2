"""``tui-mocap annotate``: the capture screen and, on the same project, the mark-up screen.

``m`` on the capture screen opens the mark-up of the frames grabbed so far; ``escape``
there goes back to capture (grab more, remove some: the mark-up follows by frame index).
A project that already has frames opens in mark-up.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from textual.binding import Binding

from ..markup_editor.session import MarkupActionError, MarkupSession
from ..project import Project
from ..video.source import FrameSource
from .capture.app import CaptureApp
from .capture.screen import CaptureScreen
from .markup.screen import MarkupScreen


class AnnotateApp(CaptureApp):
    TITLE = "tui-mocap annotate"
    BINDINGS = [Binding("m", "markup", "Mark up", tooltip="Mark up the skeleton on the grabbed frames")]

    def __init__(self, source: FrameSource, project: Project, clock: Callable[[], float] = time.monotonic,
                 open_markup: bool = False) -> None:
        super().__init__(source, project, clock)
        self.open_markup = open_markup

    def on_mount(self) -> None:
        super().on_mount()
        if self.open_markup:
            self.call_after_refresh(self.action_markup)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "markup":
            return isinstance(self.screen, CaptureScreen)
        return super().check_action(action, parameters)

    def action_markup(self) -> None:
        try:
            session = MarkupSession.for_project(self.project)
        except MarkupActionError as error:
            self.notify(error.message, severity="warning")
            return
        self.push_screen(MarkupScreen(session, self.clock, can_go_back=True))


def run_capture(source: FrameSource, project: Project) -> int:
    """Run the capture screen until the user quits; the project is saved throughout.
    The app also holds the mark-up screen (``m``); a project with frames opens there."""
    try:
        result = AnnotateApp(source, project, open_markup=bool(project.frames)).run()
    finally:
        source.close()
    return result or 0
