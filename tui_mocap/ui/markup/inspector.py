"""The selected joint on the current frame: where it is, how it got there, how sure."""

from __future__ import annotations

from rich.table import Table
from textual.widgets import Static


class JointInspector(Static):
    """Six rows of details; ``compact`` (a short terminal) says the same in four short rows
    without labels, under a top border only, so the tree and the 3D check keep room to be used."""

    DEFAULT_CSS = """
    JointInspector { height: auto; border: round $primary-darken-2; border-title-color: $text-muted; padding: 0 1; }
    JointInspector.compact { border: none; border-top: round $primary-darken-2; padding: 0; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("", id=id)
        self.border_title = "Joint"
        self._details: dict[str, str] = {}

    @property
    def compact(self) -> bool:
        return self.has_class("compact")

    def set_compact(self, compact: bool) -> None:
        if compact != self.compact:
            self.set_class(compact, "compact")
            self.show(self._details)

    def show(self, details: dict[str, str]) -> None:
        self._details = details
        table = Table.grid(padding=(0, 0 if self.compact else 1))
        table.add_column(style="dim", no_wrap=True, min_width=0 if self.compact else 6)
        # Folded, not cut: the full joint name is here when the tree has to shorten it.
        table.add_column(overflow="fold", ratio=1)
        for label, value in (compact_rows(details) if self.compact else inspector_rows(details)):
            table.add_row(label, value)
        self.update(table)


def _depth(details: dict[str, str]) -> str:
    """A typed depth replaces the sign's guess, so it is what the inspector shows."""
    typed = details.get("typed_depth", "-")
    return f"typed {typed}" if typed != "-" else details.get("depth", "-")


def _place(details: dict[str, str]) -> str:
    return f"{details.get('x', '-')}, {details.get('y', '-')}" if details.get("x", "-") != "-" else "-"


def _state(details: dict[str, str]) -> str:
    by = details.get("by", "-")
    return details.get("state", "") + (f", by {by}" if by != "-" else "")


def _bone(details: dict[str, str]) -> str:
    return f"depth {_depth(details)}, length {details.get('length', '-')}" if details.get("parent") != "(root)" else "-"


def inspector_rows(details: dict[str, str]) -> list[tuple[str, str]]:
    """The inspector's rows, one thing each.

    >>> inspector_rows({"joint": "knee", "parent": "hip", "x": "1.00", "y": "2.00", "state": "visible", "by": "you",
    ...                 "confidence": "1.00", "review": "no", "depth": "auto", "length": "0.4"})[2:]
    [('at', '1.00, 2.00'), ('state', 'visible, by you'), ('sure', '1.00'), ('bone', 'depth auto, length 0.4')]
    """
    review = "  review!" if details.get("review") == "yes" else ""
    return [("joint", details.get("joint", "")), ("parent", details.get("parent", "")), ("at", _place(details)),
            ("state", _state(details)), ("sure", f"{details.get('confidence', '-')}{review}"), ("bone", _bone(details))]


def compact_rows(details: dict[str, str]) -> list[tuple[str, str]]:
    """The same without labels, in four short rows: the joint and its parent, where and
    how sure, the state, the bone.

    >>> compact_rows({"joint": "knee", "parent": "hip", "x": "1.00", "y": "2.00", "state": "visible", "by": "you",
    ...               "confidence": "1.00", "review": "yes", "depth": "auto", "length": "0.4"})
    [('', 'knee < hip'), ('', 'at 1.00, 2.00, sure 1.00 review!'), ('', 'visible, by you'), ('', 'depth auto, length 0.4')]
    """
    review = " review!" if details.get("review") == "yes" else ""
    sure = f", sure {details['confidence']}" if details.get("confidence", "-") != "-" else ""
    parent = details.get("parent", "")
    joint = details.get("joint", "") + (f" < {parent}" if parent and parent != "(root)" else " (root)" if parent else "")
    return [("", joint), ("", f"at {_place(details)}{sure}{review}"), ("", _state(details)), ("", _bone(details))]
