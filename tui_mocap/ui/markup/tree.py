"""The skeleton as a tree; each joint shows its state on the current frame."""

from __future__ import annotations

from rich.text import Text
from textual.widgets.tree import TreeNode

from ..names import NameTree

SIDE_STYLES = {"L": "bold dodger_blue2", "R": "bold red3", "?": "bold yellow3"}  # a side written on the joint
SIDE_STYLES_DIM = {"L": "dodger_blue2", "R": "red3", "?": "yellow3"}  # from the names, above, or unknown
STATE_GLYPHS = {"visible": ("●", "green3"), "occluded": ("○", "dark_orange"), "absent": ("·", "grey50"),
                "suggested": ("◌", "grey62"),  # tracked, not accepted: not used until it is
                "predicted": ("◌", "medium_purple2")}  # learnt from the marked frames, not accepted


class SkeletonTree(NameTree):
    """Not focusable: the arrows belong to the cursor; joints are picked with j/J or a click.
    A name too long for the panel loses its middle; the inspector shows it in full."""

    can_focus = False
    DEFAULT_CSS = """
    SkeletonTree { height: 1fr; border: round $primary-darken-2; border-title-color: $text-muted; padding: 0;
                   overflow-x: hidden; scrollbar-size-vertical: 1; }
    SkeletonTree > .tree--cursor, SkeletonTree > .tree--highlight-line { background: transparent; text-style: none; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("skeleton", id=id)
        self.show_root = False
        self.guide_depth = 2
        self.border_title = "Skeleton"
        self._joint_nodes: list[TreeNode[int]] = []
        self._joint_shape: tuple = ()
        self._names: list[str] = []

    def full_name(self, node: TreeNode[int]) -> str:
        return self._names[node.data] if node.data is not None and node.data < len(self._names) else node.label.plain

    def show(self, names: list[str], parents: list[int], states: list[str], review: list[bool], selected: int,
             sides: list[tuple[str, bool]] | None = None) -> None:
        """``sides``: per joint a short marker (``L``, ``R``, ``?`` for a pair with no known
        side, empty) and whether the side is written on that joint."""
        self._names = list(names)
        shape = (tuple(names), tuple(parents))
        if shape != self._joint_shape:
            self._joint_shape = shape
            self.clear()
            self._joint_nodes = []
            for index, parent in enumerate(parents):
                under = self.root if parent < 0 else self._joint_nodes[parent]
                node = under.add(names[index], data=index, expand=True, allow_expand=False)
                self._joint_nodes.append(node)
        for index, node in enumerate(self._joint_nodes):
            glyph, colour = STATE_GLYPHS[states[index]]
            label = Text(glyph + " ", style=colour)
            marker, written = sides[index] if sides is not None and index < len(sides) else ("", False)
            if marker:
                label.append(marker + " ", style=(SIDE_STYLES if written else SIDE_STYLES_DIM)[marker])
            label.append(names[index], style="bold reverse" if index == selected else "")
            if review[index]:
                label.append(" !", style="bold red1")
            node.set_label(label)
        if 0 <= selected < len(self._joint_nodes):
            self.call_after_refresh(self.scroll_to_node, self._joint_nodes[selected], animate=False)
