"""The capture screen in an app of its own (``tui-mocap annotate`` adds the mark-up:
:mod:`tui_mocap.ui.annotate`)."""

from __future__ import annotations

import time
from collections.abc import Callable

from ...project import Project
from ...video.source import FrameSource
from ..keys import ShellApp
from .screen import CaptureScreen


class CaptureApp(ShellApp):
    TITLE = "tui-mocap capture"

    def __init__(self, source: FrameSource, project: Project, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__()
        self.source = source
        self.project = project
        self.clock = clock

    def on_mount(self) -> None:
        self.push_screen(CaptureScreen(self.source, self.project, self.clock))
