"""A text progress bar for standard error, redrawn in place with a carriage return."""

from __future__ import annotations

import sys
import time
from typing import TextIO


def progress_line(done: int, total: int, what: str, width: int = 30) -> str:
    """``[#######.......]  12/50 frames``.

    >>> progress_line(5, 10, "frames", width=10)
    '[#####.....]   5/10 frames'
    """
    filled = width * done // total if total else width
    digits = len(str(total))
    return f"[{'#' * filled}{'.' * (width - filled)}] {done:>{digits + 1}}/{total} {what}"


class ProgressBar:
    """Callable as ``progress(done, total, what)``; redraws at most 10 times a second."""

    def __init__(self, stream: TextIO | None = None, interval: float = 0.1) -> None:
        self.stream = stream or sys.stderr
        self.interval = interval
        self._last = 0.0
        self._shown = False

    def __call__(self, done: int, total: int, what: str) -> None:
        now = time.monotonic()
        if done < total and now - self._last < self.interval:
            return
        self._last = now
        self.stream.write("\r" + progress_line(done, total, what))
        self.stream.flush()
        self._shown = True
        if done >= total:
            self.finish()

    def clear(self) -> None:
        """Take the bar off its line (before other output there); the next call redraws it."""
        if self._shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self._shown = False
        self._last = 0.0

    def finish(self) -> None:
        if self._shown:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = False
