"""Small modal forms of the mark-up screen: type a name, pick from a list."""

from __future__ import annotations

from collections.abc import Callable

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label, OptionList
from textual.widgets.option_list import Option

_DIALOG_CSS = """
{name} {{ align: center middle; }}
{name} > Vertical {{ width: 56; max-width: 100%; height: auto; max-height: 100%; border: thick $accent; background: $surface; padding: 0 1; }}
{name} Label {{ width: 100%; }}
{name} OptionList {{ height: auto; max-height: 16; }}
"""


class NamePrompt(ModalScreen[str | None]):
    """Asks for a name, pre-filled with a suggestion; escape cancels.

    With ``act``, enter runs it on the text and the dialog closes only when it worked:
    what ``act`` returns is the problem to fix (None: done), said under the field while the
    focus stays in it, so the next keys still go to the dialog and never to the screen.
    ``ask_first`` names a reason to think twice (a template that exists): said once, and
    enter again with the same text goes on."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="NamePrompt") + "NamePrompt .problem { color: $error; }"
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, question: str, suggestion: str = "", act: Callable[[str], str | None] | None = None,
                 ask_first: Callable[[str], str | None] | None = None) -> None:
        super().__init__()
        self.question, self.suggestion = question, suggestion
        self.act, self.ask_first = act, ask_first
        self._asked: str | None = None  # the text whose question was said: enter again goes on

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(self.question)
            yield Input(self.suggestion, id="name")
            yield Label("", id="problem", classes="problem")
            yield Label("enter: ok   escape: cancel", classes="hint")

    def on_mount(self) -> None:
        name = self.query_one(Input)
        name.focus()
        name.action_select_all()  # typing replaces the suggestion; an arrow key keeps it to edit

    def on_input_submitted(self, event: Input.Submitted) -> None:
        text = event.value
        question = self.ask_first(text) if self.ask_first is not None and text != self._asked else None
        if question:
            self._asked = text
            self._tell(question)
            return
        problem = self.act(text) if self.act is not None else None
        if problem:
            self._tell(problem)
            return
        self.dismiss(text)

    def _tell(self, text: str) -> None:
        """Say the problem under the field; the focus stays, and the next key edits the text
        at its end (nothing selected that a key would replace)."""
        self.query_one("#problem", Label).update(text)
        name = self.query_one(Input)
        name.focus()
        name.cursor_position = len(name.value)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ChoicePrompt(ModalScreen[str | None]):
    """Asks to pick one of a list (arrows and enter, or a click); escape cancels."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="ChoicePrompt")
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, question: str, choices: list[str], highlighted: str | None = None) -> None:
        super().__init__()
        self.question, self.choices, self.highlighted = question, choices, highlighted

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(self.question)
            yield OptionList(*(Option(choice, id=str(i)) for i, choice in enumerate(self.choices)), id="choices")

    def on_mount(self) -> None:
        options = self.query_one(OptionList)
        if self.highlighted in self.choices:
            options.highlighted = self.choices.index(self.highlighted)
        options.focus()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(self.choices[int(event.option.id or 0)])

    def action_cancel(self) -> None:
        self.dismiss(None)
