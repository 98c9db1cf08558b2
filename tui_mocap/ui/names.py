"""Names that do not fit: cut in the middle, never at the end, because the end is what
tells a joint from its End Site (``DEF_BN_Eye_L_03`` / ``DEF_BN_Eye_L_03_end``) and one
take from the next (``trot_01.mp4`` / ``trot_02.mp4``).

Also the side panel (skeleton tree over inspector) that the user can widen and narrow.
"""

from __future__ import annotations

from rich.style import Style
from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.widgets import Static, Tree
from textual.widgets.tree import TreeNode

ELLIPSIS = "…"


def elide_middle(text: str, width: int) -> str:
    """``text`` in at most ``width`` cells, its middle replaced by an ellipsis; the end
    keeps two thirds of the room.

    >>> elide_middle("DEF_BN_Eye_L_03_end", 12)
    'DEF…L_03_end'
    >>> elide_middle("short", 12), elide_middle("abc", 1), elide_middle("abc", 0)
    ('short', '…', '')
    """
    if len(text) <= width:
        return text
    if width <= 1:
        return ELLIPSIS[:width]
    room = width - 1
    head = room // 3
    return text[:head] + ELLIPSIS + text[len(text) - (room - head):]


def elide_text_middle(text: Text, width: int) -> Text:
    """:func:`elide_middle` for styled text: the pieces keep their styles."""
    if text.cell_len <= width:
        return text
    plain = elide_middle(text.plain, width)
    if width <= 1:
        return Text(plain)
    room = width - 1
    head = room // 3
    tail = room - head
    return Text.assemble(text[:head], ELLIPSIS, text[len(text.plain) - tail:])


def header_line(first: str, second: str, details: list[str], width: int) -> str:
    """One header line: ``first`` always (elided in the middle only if it alone is too
    long), then ``second`` elided to fit, then as many of ``details`` as fit.

    >>> header_line("trot.mocap", "← trot_from_the_left_side.mp4", ["640x480", "30 fps"], 36)
    'trot.mocap  ← trot_…he_left_side.mp4'
    >>> header_line("trot.mocap", "← trot.mp4", ["640x480", "30 fps", "96 frames"], 44)
    'trot.mocap  ← trot.mp4  640x480  30 fps'
    """
    if width <= 0:
        return ""
    line = elide_middle(first, width)
    room = width - len(line) - 2
    if room < 3:
        return line
    line += "  " + elide_middle(second, room)
    for detail in details:
        if len(line) + 2 + len(detail) > width:
            break
        line += "  " + detail
    return line


def tighten(line: str, width: int) -> str:
    """A status line whose fields are two spaces apart, with single spaces when that is
    what makes it fit.

    >>> tighten("Frame 1/9  paused  loop", 40), tighten("Frame 1/9  paused  loop", 20)
    ('Frame 1/9  paused  loop', 'Frame 1/9 paused loop')
    """
    return line if len(line) <= width or width <= 0 else line.replace("  ", " ")


class HeaderLine(Static):
    """A one-line header laid out again for every width (see :func:`header_line`)."""

    DEFAULT_CSS = "HeaderLine { height: 1; }"

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("", id=id, markup=False)
        self.parts: tuple[str, str, list[str]] = ("", "", [])

    def set_parts(self, first: str, second: str, details: list[str]) -> None:
        self.parts = (first, second, details)
        self._lay_out()

    @property
    def full_text(self) -> str:
        first, second, details = self.parts
        return "  ".join([first, second, *details])

    def _lay_out(self) -> None:
        width = self.content_size.width or self.size.width
        self.update(header_line(*self.parts, width) if width > 0 else self.full_text)

    def on_resize(self, event: events.Resize) -> None:
        self._lay_out()


class NameTree(Tree[int]):
    """A Tree whose labels that do not fit lose their middle, not their end."""

    # The scrollbar's column is kept whether it shows or not, so labels laid out before
    # the tree grew long enough to scroll still fit after.
    DEFAULT_CSS = "NameTree { scrollbar-gutter: stable; }"

    def _room_for(self, node: TreeNode[int]) -> int:
        """Cells the label (icon included) has beside the node's guides."""
        depth = 0
        parent = node.parent
        while parent is not None:
            depth += 1
            parent = parent.parent
        guides = max(0, depth - (0 if self.show_root else 1)) * self.guide_depth
        return self.scrollable_content_region.width - guides

    def render_label(self, node: TreeNode[int], base_style: Style, style: Style) -> Text:
        label = super().render_label(node, base_style, style)
        room = self._room_for(node)
        if room <= 0 or label.cell_len <= room:
            return label
        icon = self._icon_width(node)
        return Text.assemble(label[:icon], elide_text_middle(label[icon:], max(room - icon, 1)))

    def on_resize(self, event: events.Resize) -> None:
        self._invalidate()  # labels were laid out for the old width

    def watch_hover_line(self, previous_hover_line: int, hover_line: int) -> None:
        super().watch_hover_line(previous_hover_line, hover_line)
        # The mouse over a shortened name shows it whole.
        node = self.get_node_at_line(hover_line) if hover_line >= 0 else None
        cut = node is not None and node.label.cell_len > self._room_for(node) - self._icon_width(node)
        self.tooltip = self.full_name(node) if cut and node is not None else None

    def full_name(self, node: TreeNode[int]) -> str:
        """What the tooltip of a shortened label says."""
        return node.label.plain

    def _icon_width(self, node: TreeNode[int]) -> int:
        return len(self.ICON_NODE_EXPANDED) if node.allow_expand else 0


# The side panel's width: the user's choice if any, else a share of the terminal.
SIDE_MIN, SIDE_MAX, SIDE_STEP = 24, 80, 4


def side_width(terminal_width: int, chosen: int | None) -> int:
    """Columns of the side panel: ``chosen`` (kept within bounds and leaving the picture
    at least half the terminal), or 30% of the terminal between 32 and 48 columns.

    >>> side_width(80, None), side_width(120, None), side_width(250, None), side_width(80, 60), side_width(56, None)
    (32, 36, 48, 40, 28)
    """
    if chosen is None:
        return min(max(32, min(48, round(terminal_width * 0.3))), max(SIDE_MIN, terminal_width // 2))
    return max(SIDE_MIN, min(chosen, SIDE_MAX, terminal_width // 2))


SIDE_PANEL_HELP = ("{ / }", "narrow / widen the side panel (the tree and the inspector)")

SIDE_PANEL_BINDINGS = [
    Binding("left_curly_bracket", f"side_panel({-SIDE_STEP})", "Narrower", key_display="{", show=False, priority=True,
            tooltip="Narrow the side panel (the tree and the inspector)"),
    Binding("right_curly_bracket", f"side_panel({SIDE_STEP})", "Wider", key_display="}", show=False, priority=True,
            tooltip="Widen the side panel, so long joint names show in full"),
]


class SidePanelActions:
    """For a Screen with a ``#side`` panel: it widens with the terminal, and ``{`` ``}``
    set its width by hand."""

    side_chosen: int | None = None

    def apply_side_width(self) -> int:
        screen = self  # a Screen
        width = side_width(screen.size.width, self.side_chosen)  # type: ignore[attr-defined]
        for side in screen.query("#side"):  # type: ignore[attr-defined]
            side.styles.width = width
        return width

    def action_side_panel(self, delta: int) -> None:
        terminal = self.size.width  # type: ignore[attr-defined]
        self.side_chosen = side_width(terminal, side_width(terminal, self.side_chosen) + delta)
        width = self.apply_side_width()
        self.notify(f"Side panel {width} columns", timeout=1.5)  # type: ignore[attr-defined]
