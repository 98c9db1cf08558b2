"""The one half-block painter: a widget showing a :class:`CellImage` as half blocks,
centred and letterboxed. The capture view paints video frames with it, the mark-up its
frame with the skeleton drawn in.

Strips are built once per picture (in the decoding thread) from runs of equal cells with
one cached Style per colour pair; painting a line is then a lookup, which keeps video at
15+ frames a second where building Rich renderables per frame does not.

Given the picture's cell keys, the painter repaints only the rows that changed, up to
their last changed cell: a marker moved or a still background costs the terminal only the
rows it touches (see :mod:`tui_mocap.video.bandwidth`).
"""

from __future__ import annotations

import threading
from collections.abc import Hashable

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.app import App
from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget

from ..video.bandwidth import changed_ends
from ..video.halfblock import UPPER_HALF_BLOCK, CellImage, key_colours

_STYLE_CACHE_LIMIT = 100_000
_cells: dict[int, tuple[str, Style]] = {}


def cell_look(key: int) -> tuple[str, Style]:
    """The character and style of a cell: a half block, or a space on the background
    when both halves are one colour (a flat field, the area around a zoomed picture).
    The space is a third of the bytes, and in pictures of the screen, whose fonts may draw
    a block wider than its cell, a flat area cannot spill over its neighbours.

    >>> [cell_look(key)[0] for key in (0, 1 << 15)]
    [' ', '▀']
    """
    look = _cells.get(key)
    if look is None:
        if len(_cells) > _STYLE_CACHE_LIMIT:
            _cells.clear()
        (tr, tg, tb), (br, bg, bb) = key_colours(key)
        if (tr, tg, tb) == (br, bg, bb):
            look = (" ", Style.parse(f"on #{br:02x}{bg:02x}{bb:02x}"))
        else:
            look = (UPPER_HALF_BLOCK, Style.parse(f"#{tr:02x}{tg:02x}{tb:02x} on #{br:02x}{bg:02x}{bb:02x}"))
        _cells[key] = look
    return look


def cells_to_strips(cells: CellImage) -> list[Strip]:
    """One Strip per row; safe to call outside the event loop."""
    strips = []
    for row in range(cells.rows):
        segments = []
        for key, length in cells.runs(row):
            character, style = cell_look(key)
            segments.append(Segment(character * length, style))
        strips.append(Strip(segments, cells.cols))
    return strips


class HalfBlockPicture(Widget):
    """Shows the strips of one picture, or a one-line message when there is none."""

    DEFAULT_CSS = """
    HalfBlockPicture { height: 1fr; width: 1fr; background: black; color: $text-muted; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.shown_key: Hashable | None = None
        self.message = ""
        self.painted_frames = 0  # distinct pictures painted (the benchmark counts these)
        self._strips: list[Strip] = []
        self._width = 0
        self._last_painted: Hashable | None = None
        self._padded: list[Strip] = []
        self._padded_for: tuple | None = None
        self.shown_keys: np.ndarray | None = None  # the cells on the terminal, when known

    @property
    def size_shown(self) -> tuple[int, int]:
        """(cols, rows) of the picture shown."""
        return (self._width, len(self._strips)) if self._strips else (0, 0)

    def show(self, key: Hashable, strips: list[Strip], width: int, keys: np.ndarray | None = None) -> np.ndarray | None:
        """Show a picture; with its ``keys``, repaint only what differs from the picture
        shown in the same place. Returns the row ends repainted (None: all of it)."""
        ends = None
        # Rows changed by a picture not painted yet are still marked dirty: the union is right.
        if keys is not None and self.shown_keys is not None and self.shown_keys.shape == keys.shape \
                and self._width == width and not self.message:
            ends = changed_ends(self.shown_keys, keys)
        self.shown_key, self._strips, self._width, self.message = key, strips, width, ""
        self.shown_keys = keys
        self._padded_for = None
        if ends is None:
            self.refresh()
        elif not ends.any():  # the terminal shows it already: painted at no cost
            self._last_painted = key
            self.painted_frames += 1
        else:
            top, left = self._origin(*self.size)
            rows = np.flatnonzero(ends)
            self.refresh(*(Region(0, top + int(row), left + int(ends[row]), 1) for row in rows))
        return ends

    def show_message(self, message: str, key: Hashable | None = None) -> None:
        self.shown_key, self._strips, self.message = key, [], message
        self.shown_keys = None
        self._padded_for = None
        self.refresh()

    def _origin(self, width: int, height: int) -> tuple[int, int]:
        """(top, left) of the picture centred in the widget."""
        return max(0, (height - len(self._strips)) // 2), max(0, (width - self._width) // 2)

    def _lines(self, width: int, height: int) -> list[Strip]:
        """The picture padded to the widget, computed once per picture and size."""
        if self._padded_for == (self.shown_key, width, height, len(self._strips)):
            return self._padded
        blank = self.rich_style
        lines = [Strip.blank(width, blank) for _ in range(height)]
        if self._strips:
            top, left = self._origin(width, height)
            padding = [Segment(" " * left, blank)] if left else []
            for row, strip in enumerate(self._strips[: max(0, height - top)]):
                lines[top + row] = Strip([*padding, *strip], left + self._width).extend_cell_length(width, blank).crop(0, width)
        elif self.message and height:
            text = self.message[:width]
            left = (width - len(text)) // 2
            lines[height // 2] = Strip([Segment(" " * left, blank), Segment(text, blank)], left + len(text)).extend_cell_length(width, blank)
        self._padded, self._padded_for = lines, (self.shown_key, width, height, len(self._strips))
        return lines

    def render_line(self, y: int) -> Strip:
        width, height = self.size
        if self._last_painted != self.shown_key:  # any row: only changed rows are painted
            self._last_painted = self.shown_key
            self.painted_frames += 1
        lines = self._lines(width, height)
        return lines[y] if 0 <= y < len(lines) else Strip.blank(width, self.rich_style)


def terminal_backlog(app: App) -> int:
    """Writes handed to the terminal and not finished yet: the queue of Textual's writer
    thread plus the write it is in (blocked while a slow link drains). The back-pressure
    of :class:`~tui_mocap.video.budget.LinkMonitor`; 0 where it cannot be seen.

    A pty's own output queue cannot be read (TIOCOUTQ is always 0 on one), so the write in
    progress is watched instead: the writer thread takes an item (``_get``) and asks the
    queue's size once it is written (``_qsize``)."""
    writer = getattr(getattr(app, "_driver", None), "_writer_thread", None)
    queue = getattr(writer, "_queue", None)
    if queue is None or not hasattr(queue, "_get") or not hasattr(queue, "_qsize"):
        return 0
    watch = getattr(queue, "_tui_mocap_watch", None)
    if watch is None:
        watch = _WriteWatch(queue, writer)
    return queue.qsize() + watch.writing


class _WriteWatch:
    """Marks the writer thread's item as in progress from taking it until it asks the
    queue's size again, by wrapping the two methods the queue calls under its lock."""

    def __init__(self, queue, writer) -> None:
        self.writing = 0
        take, size = queue._get, queue._qsize

        def taking():
            self.writing = 1
            return take()

        def sizing():
            if threading.current_thread() is writer:
                self.writing = 0
            return size()

        queue._get, queue._qsize = taking, sizing
        queue._tui_mocap_watch = self
