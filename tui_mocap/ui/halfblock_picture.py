"""The one half-block painter: a widget showing a :class:`CellImage` as half blocks,
centred and letterboxed. The capture view paints video frames with it, the mark-up its
frame with the skeleton drawn in.

Strips are built once per picture (in the decoding thread) from runs of equal cells with
one cached Style per colour pair; painting a line is then a lookup, which keeps video at
15+ frames a second where building Rich renderables per frame does not.
"""

from __future__ import annotations

from collections.abc import Hashable

from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip
from textual.widget import Widget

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

    @property
    def size_shown(self) -> tuple[int, int]:
        """(cols, rows) of the picture shown."""
        return (self._width, len(self._strips)) if self._strips else (0, 0)

    def show(self, key: Hashable, strips: list[Strip], width: int) -> None:
        self.shown_key, self._strips, self._width, self.message = key, strips, width, ""
        self._padded_for = None
        self.refresh()

    def show_message(self, message: str, key: Hashable | None = None) -> None:
        self.shown_key, self._strips, self.message = key, [], message
        self._padded_for = None
        self.refresh()

    def _lines(self, width: int, height: int) -> list[Strip]:
        """The picture padded to the widget, computed once per picture and size."""
        if self._padded_for == (self.shown_key, width, height, len(self._strips)):
            return self._padded
        blank = self.rich_style
        lines = [Strip.blank(width, blank) for _ in range(height)]
        if self._strips:
            top = max(0, (height - len(self._strips)) // 2)
            left = max(0, (width - self._width) // 2)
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
        if y == 0 and self._last_painted != self.shown_key:
            self._last_painted = self.shown_key
            self.painted_frames += 1
        lines = self._lines(width, height)
        return lines[y] if 0 <= y < len(lines) else Strip.blank(width, self.rich_style)
