"""The joint inspector: plain text lines, repainted only where they change.

During playback only the channel values and the world position move; the name,
parent and OFFSET rows stay untouched on the terminal.
"""

from __future__ import annotations

from ..render.canvas import Raster
from .raster_widget import RasterWidget


def padded_lines(text: str, columns: int, rows: int) -> list[str]:
    """``text`` cut or padded to exactly ``rows`` lines of ``columns`` cells; the first
    line (the name) is folded, never cut, so a long name reads in full.

    >>> padded_lines("ab\\ncdef", 3, 3)
    ['ab ', 'cde', '   ']
    >>> padded_lines("abcdefg\\nxy", 3, 4)
    ['abc', 'def', 'g  ', 'xy ']
    """
    lines = text.split("\n")
    if columns > 0 and lines and len(lines[0]) > columns:
        name = lines[0]
        lines[:1] = [name[i : i + columns] for i in range(0, len(name), columns)]
    lines = lines[:rows]
    lines += [""] * (rows - len(lines))
    return [line[:columns].ljust(columns) for line in lines]


class ChannelInspector(RasterWidget):
    can_focus = False

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.text = ""

    def show_text(self, text: str) -> None:
        self.text = text
        columns, rows = self.size.width, self.size.height
        if columns > 0 and rows > 0:
            lines = padded_lines(text, columns, rows)
            self.set_raster(Raster(lines, [[] for _ in lines]))

    def on_resize(self) -> None:
        self.show_text(self.text)
