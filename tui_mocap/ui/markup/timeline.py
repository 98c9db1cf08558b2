"""One line of frames: done, keyframe, partly marked, needs review; click to go there."""

from __future__ import annotations

import numpy as np
from rich.style import Style
from rich.text import Text
from textual import events
from textual.widget import Widget

from ...markup_editor.timeline_cells import LEGEND, FrameState, frame_at_column, timeline_cells
from ..messages import FrameSeek

STATE_STYLES = {
    FrameState.EMPTY: Style(color="grey50"),
    FrameState.DONE: Style(color="green3"),
    FrameState.KEYFRAME: Style(color="deep_sky_blue1", bold=True),
    FrameState.PARTIAL: Style(color="yellow3"),
    FrameState.REVIEW: Style(color="red1", bold=True),
    FrameState.KEYFRAME_REVIEW: Style(color="red1", bold=True),
}


class Timeline(Widget):
    DEFAULT_CSS = """
    Timeline { height: 1; width: 1fr; background: $panel; }
    """

    class Seek(FrameSeek):
        pass

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.states = np.zeros(0, np.int8)
        self.current = 0

    def show(self, states: np.ndarray, current: int) -> None:
        self.states, self.current = states, current
        self.refresh()

    def render(self) -> Text:
        text = Text(no_wrap=True, overflow="crop")
        width = self.size.width
        frames_width = self._frames_width()
        for glyph, state, is_current in timeline_cells(self.states, frames_width, self.current):
            style = STATE_STYLES[state]
            text.append(glyph, style + Style(reverse=True) if is_current else style)
        if frames_width < width:
            text.append(" " * (width - len(text) - len(LEGEND)))
            text.append(LEGEND, Style(dim=True))
        return text

    def _frames_width(self) -> int:
        """Room for the frames; the legend takes the rest when the frames are few."""
        width = self.size.width
        legend_room = len(LEGEND) + 2
        return width - legend_room if len(self.states) * 2 + legend_room <= width else width

    def on_click(self, event: events.Click) -> None:
        offset = event.get_content_offset(self)
        if offset is None:
            return
        frame = frame_at_column(offset.x, len(self.states), self._frames_width())
        if frame is not None:
            self.post_message(self.Seek(frame))
