"""The selected joint on the current frame: where it is, how it got there, how sure."""

from __future__ import annotations

from rich.table import Table
from textual.widgets import Static


class JointInspector(Static):
    DEFAULT_CSS = """
    JointInspector { height: auto; border: round $primary-darken-2; border-title-color: $text-muted; padding: 0 1; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("", id=id)
        self.border_title = "Joint"

    def show(self, details: dict[str, str]) -> None:
        table = Table.grid(padding=(0, 1))
        table.add_column(style="dim", no_wrap=True, min_width=6)
        # Folded, not cut: the full joint name is here when the tree has to shorten it.
        table.add_column(overflow="fold", ratio=1)
        get = details.get
        review = "  review!" if get("review") == "yes" else ""
        rows = (
            ("joint", get("joint", "")),
            ("parent", get("parent", "")),
            ("at", f"{get('x', '-')}, {get('y', '-')}" if get("x", "-") != "-" else "-"),
            ("state", f"{get('state', '')}" + (f", by {get('by')}" if get("by", "-") != "-" else "")),
            ("sure", f"{get('confidence', '-')}{review}"),
            ("bone", f"depth {self._depth(details)}, length {get('length', '-')}" if get("parent") != "(root)" else "-"),
        )
        for label, value in rows:
            table.add_row(label, value)
        self.update(table)

    @staticmethod
    def _depth(details: dict[str, str]) -> str:
        """A typed depth replaces the sign's guess, so it is what the inspector shows."""
        typed = details.get("typed_depth", "-")
        return f"typed {typed}" if typed != "-" else details.get("depth", "-")
