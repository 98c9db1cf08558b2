"""The scrubber: one line for the whole source, with the in..out range, grabbed frames and
the current frame; click or drag to go anywhere."""

from __future__ import annotations

from collections.abc import Iterable
from itertools import groupby

from rich.text import Text
from textual import events
from textual.widget import Widget

from ...playback import scrubber_column as column_of
from ...playback import scrubber_frame as frame_at
from ..messages import FrameSeek


def scrubber_glyphs(width: int, frame_count: int, current: int, mark_in: int | None, mark_out: int | None,
                    grabbed: Iterable[int]) -> list[tuple[str, str]]:
    """(character, role) per column; roles: track, range, grabbed, current.

    >>> "".join(c for c, _ in scrubber_glyphs(10, 100, 50, 20, 39, [80]))
    '──━━━●─┃──'
    """
    cells = [("─", "track")] * width
    if width <= 0 or frame_count <= 0:
        return cells
    first = column_of(mark_in if mark_in is not None else 0, frame_count, width)
    last = column_of(mark_out if mark_out is not None else frame_count - 1, frame_count, width)
    if mark_in is not None or mark_out is not None:
        for column in range(first, last + 1):
            cells[column] = ("━", "range")
    for index in grabbed:
        cells[column_of(index, frame_count, width)] = ("┃", "grabbed")
    cells[column_of(current, frame_count, width)] = ("●", "current")
    return cells


class RangeScrubber(Widget):
    """Posts :class:`RangeScrubber.Seek` when clicked or dragged."""

    DEFAULT_CSS = """
    RangeScrubber { height: 1; width: 1fr; }
    """

    class Seek(FrameSeek):
        pass

    ROLE_STYLES = {"track": "grey50", "range": "bold yellow", "grabbed": "bold green", "current": "bold white"}

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.frame_count = 0
        self.current = 0
        self.mark_in: int | None = None
        self.mark_out: int | None = None
        self.grabbed: list[int] = []

    def update_state(self, frame_count: int, current: int, mark_in: int | None, mark_out: int | None, grabbed: list[int]) -> None:
        state = (frame_count, current, mark_in, mark_out, grabbed)
        if state != (self.frame_count, self.current, self.mark_in, self.mark_out, self.grabbed):
            before = self._glyphs()
            self.frame_count, self.current, self.mark_in, self.mark_out, self.grabbed = frame_count, current, mark_in, mark_out, list(grabbed)
            if self._glyphs() != before:  # playing moves the dot one column every few frames
                self.refresh()

    def _glyphs(self) -> list[tuple[str, str]]:
        return scrubber_glyphs(self.size.width, self.frame_count, self.current, self.mark_in, self.mark_out, self.grabbed)

    def render(self) -> Text:
        # One span per run of a role: the terminal gets one colour sequence per run, not per cell.
        text = Text(no_wrap=True, overflow="crop")
        for (glyph, role), run in groupby(self._glyphs()):
            text.append(glyph * len(list(run)), self.ROLE_STYLES[role])
        return text

    def _seek_to(self, x: int) -> None:
        self.post_message(self.Seek(frame_at(x, self.frame_count, self.size.width)))

    def on_mouse_down(self, event: events.MouseDown) -> None:
        self.capture_mouse()
        self._seek_to(event.x)

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if self.app.mouse_captured is self:
            self._seek_to(max(0, min(event.x, self.size.width - 1)))

    def on_mouse_up(self, event: events.MouseUp) -> None:
        self.release_mouse()
