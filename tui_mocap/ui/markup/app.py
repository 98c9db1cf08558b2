"""``tui-mocap markup PROJECT``: the mark-up screen on its own."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from ...markup_editor.session import MarkupSession
from ..keys import ShellApp
from .screen import MarkupScreen


class MarkupApp(ShellApp):
    TITLE = "tui-mocap mark-up"

    def __init__(self, session: MarkupSession, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__()
        self.session = session
        self.clock = clock

    def on_mount(self) -> None:
        self.push_screen(MarkupScreen(self.session, self.clock))


def run_markup(folder: str | Path, read_only: bool = False) -> int:
    """Open the project's mark-up (errors in the project, or another session holding it,
    are raised before the UI starts)."""
    session = MarkupSession.open(folder, read_only)
    try:
        return MarkupApp(session).run() or 0
    finally:
        session.project.close()
