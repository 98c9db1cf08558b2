"""Small modal screens every screen shares: go to frame, and the list of every key."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Input, Label, Static

from ..playback import frame_label

_DIALOG_CSS = """
{name} {{ align: center middle; }}
{name} > Vertical {{ width: 90%; max-width: {width}; height: auto; max-height: 90%; border: thick $primary;
                     background: $surface; padding: 0 1; }}
{name} Label {{ width: 100%; }}
"""


def parse_frame_number(text: str, count: int) -> int:
    """A 1-based frame number as typed to a 0-based index; ValueError says what is wrong.

    >>> parse_frame_number(" 12 ", 96)
    11
    >>> parse_frame_number("0", 96)
    Traceback (most recent call last):
    ...
    ValueError: frame 0 is outside 1..96: type a number from 1 to 96
    """
    try:
        number = int(text.strip())
    except ValueError:
        raise ValueError(f"{text.strip()!r} is not a frame number: type a number from 1 to {count}") from None
    if not 1 <= number <= count:
        raise ValueError(f"frame {number} is outside 1..{count}: type a number from 1 to {count}")
    return number - 1


class GotoFrameScreen(ModalScreen[int | None]):
    """Type a frame number, counted from 1 as every ``Frame N/M`` counter shows it;
    dismisses with the 0-based frame, or None."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="GotoFrameScreen", width=60) + """
    GotoFrameScreen Input { width: 20; }
    GotoFrameScreen #problem { color: $error; }
    GotoFrameScreen .hint { color: $text-muted; }
    """
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, frame: int, count: int) -> None:
        super().__init__()
        self.frame, self.count = frame, count

    def compose(self) -> ComposeResult:
        with Vertical(id="goto-box"):
            yield Label(f"Go to frame (1-{self.count}), now {frame_label(self.frame, self.count)}:")
            yield Input(str(self.frame + 1), placeholder=f"1-{self.count}", id="goto-input", compact=True)
            yield Label("", id="problem")
            yield Label("Enter to go, Esc to cancel", classes="hint")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        try:
            self.dismiss(parse_frame_number(event.value, self.count))
        except ValueError as error:
            self.query_one("#problem", Label).update(str(error))

    def action_cancel(self) -> None:
        self.dismiss(None)


def key_table(rows: list[tuple[str, str]]) -> Table:
    """Keys in one column, what they do in the other: a sentence too long for a narrow
    terminal wraps under itself instead of being cut."""
    table = Table.grid(padding=(0, 2))
    table.add_column(no_wrap=True)
    table.add_column(overflow="fold")
    for keys, what in rows:
        table.add_row(Text(keys), Text(what))
    return table


class HelpScreen(ModalScreen[None]):
    """Every key of the screen it was opened from, and what the mouse does."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="HelpScreen", width=100) + """
    HelpScreen #help-scroll { height: auto; max-height: 1fr; }
    HelpScreen #help-text { width: 1fr; }
    """
    BINDINGS = [Binding("escape,q,question_mark", "close", "Close")]

    def __init__(self, rows: list[tuple[str, str]], title: str = "Keys") -> None:
        super().__init__()
        self.rows = rows
        self.title_text = title

    def compose(self) -> ComposeResult:
        with Vertical(id="help-box"):
            yield Label(f"{self.title_text} (Esc, q or ? to close)")
            with VerticalScroll(id="help-scroll"):
                yield Static(key_table(self.rows), id="help-text")

    def on_mount(self) -> None:
        self.query_one("#help-scroll").focus()  # so up/down and page keys scroll the list

    @property
    def text(self) -> str:
        return "\n".join(f"{keys}  {what}" for keys, what in self.rows)

    def action_close(self) -> None:
        self.dismiss(None)
