"""The transport bar: ``Frame N/M``, time, speed and direction, a scrubber, and VCR buttons."""

from __future__ import annotations

from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widget import Widget
from textual.widgets import Button, Static

from ..playback import Playback, scrubber_column
from ..playback import scrubber_frame as frame_at
from .messages import FrameSeek

# Button id -> the action it runs on the player screen: the same actions (and words) as
# the keys of ui/vcr.py.
BUTTONS: list[tuple[str, str, str, str]] = [
    ("first", "|<", "vcr_first", "First frame (g, Home)"),
    ("back", "-1", "vcr_step(-1)", "Previous frame (left)"),
    ("play-backward", "<", "vcr_play(-1)", "Play backwards"),
    ("pause", "||", "vcr_pause", "Pause (space plays / pauses)"),
    ("play-forward", ">", "vcr_play(1)", "Play forwards"),
    ("forward", "+1", "vcr_step(1)", "Next frame (right)"),
    ("last", ">|", "vcr_last", "Last frame (G, End)"),
    ("slower", "slower", "vcr_slower", "Slower ([)"),
    ("faster", "faster", "vcr_faster", "Faster (])"),
    ("loop", "loop", "vcr_loop", "Loop on / off (l)"),
    ("goto", "go to", "vcr_goto", "Go to frame... (:)"),
]


class Scrubber(Widget):
    """Click or drag to seek."""

    can_focus = False

    class Seek(FrameSeek):
        pass

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.frame, self.count = 0, 0
        self._dragging = False

    def show(self, frame: int, count: int) -> None:
        # Repaint only when the handle moves a column: most frames it does not.
        width = self.size.width
        moved = count != self.count or scrubber_column(frame, count, width) != scrubber_column(self.frame, self.count, width)
        self.frame, self.count = frame, count
        if moved:
            self.refresh()

    def render(self) -> Text:
        width = self.size.width
        handle = scrubber_column(self.frame, self.count, width)
        return Text.assemble(("━" * handle, "bold #5fafff"), ("●", "bold #ffffff"), ("─" * max(width - handle - 1, 0), "#6c6c6c"))

    def _seek(self, event: events.MouseEvent) -> None:
        offset = event.get_content_offset(self)
        if offset is not None:
            self.post_message(self.Seek(frame_at(offset.x, self.count, self.size.width)))

    def on_mouse_down(self, event: events.MouseDown) -> None:
        self._dragging = True
        self.capture_mouse()
        self._seek(event)

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if self._dragging and event.button:
            self._seek(event)

    def on_mouse_up(self, event: events.MouseUp) -> None:
        self._dragging = False
        self.release_mouse()


def widest_status(frame_count: int, fps: float) -> int:
    """Characters the status needs at most for this motion, so it never moves the scrubber.

    >>> widest_status(96, 30.0), widest_status(12000, 120.0)
    (48, 54)
    """
    widest = Playback(frame_count, fps, frame=max(frame_count - 1, 0), playing=True, speed=0.25)
    return len(widest.status())


STATUS_MIN_WIDTH = 52  # the stylesheet's width of #status, padding included


class TransportBar(Widget):
    """Two rows: status and scrubber, then the buttons."""

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self._status = ""
        self._sized_for: tuple[int, float] | None = None

    def compose(self) -> ComposeResult:
        with Horizontal(id="transport-top"):
            yield Static("", id="status", markup=False)
            yield Scrubber(id="scrubber")
        with Horizontal(id="transport-buttons"):
            for button_id, label, _, tooltip in BUTTONS:
                button = Button(label, id=f"vcr-{button_id}", compact=True, tooltip=tooltip)
                # Buttons ignore clicks while their pressed look lasts; every step click must count.
                button.active_effect_duration = 0
                yield button

    def show(self, playback: Playback) -> None:
        status = playback.status()
        if (playback.frame_count, playback.fps) != self._sized_for:
            # Long files have longer counters: widen the status rather than cut its end off.
            self._sized_for = (playback.frame_count, playback.fps)
            width = max(STATUS_MIN_WIDTH, widest_status(playback.frame_count, playback.fps) + 2)
            self.query_one("#status", Static).styles.width = width
        if status != self._status:
            self._status = status
            self.query_one("#status", Static).update(status, layout=False)
        self.query_one(Scrubber).show(playback.frame, playback.frame_count)
