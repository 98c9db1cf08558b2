"""Small modal forms of the capture screen: grab a range, confirm."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, RadioButton, RadioSet

from ...video.extract import RangeRequest

_DIALOG_CSS = """
{name} {{ align: center middle; }}
{name} > Vertical {{ width: 64; max-width: 95%; height: auto; max-height: 100%; border: round $accent; background: $surface; padding: 0 1; }}
{name} Horizontal {{ height: auto; margin-top: 1; }}
{name} Button {{ margin-right: 2; min-width: 12; }}
{name} Label {{ width: 100%; }}
{name} Input {{ margin: 0 0 0 2; width: 20; background: $boost; }}
{name} RadioSet {{ border: none; padding: 0; background: $surface; }}
"""


def parse_whole_number(text: str, low: int, high: int) -> int | None:
    """The number typed, if it is whole and within ``low..high``.

    >>> parse_whole_number(" 12 ", 1, 20), parse_whole_number("0", 1, 20), parse_whole_number("x", 1, 9)
    (12, None, None)
    """
    try:
        value = int(text.strip())
    except ValueError:
        return None
    return value if low <= value <= high else None


METHOD_LABELS = {"step": "every K-th frame", "uniform": "N frames, spread uniformly", "kmeans": "N frames, picked for variety (k-means)"}
DEFAULT_AMOUNTS = {"step": 10, "uniform": 20, "kmeans": 20}


def _quantity(method: str) -> str:
    return "K" if method == "step" else "N"


class GrabRangeScreen(ModalScreen[RangeRequest | None]):
    """How to grab the in..out range: every K-th, N uniform or N by k-means."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="GrabRangeScreen") + "GrabRangeScreen RadioSet { width: 100%; }"
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, start: int, stop: int, method: str = "step", amount: int | None = None) -> None:
        super().__init__()
        self.start, self.stop = start, stop
        self.method = method
        self.amount = amount or DEFAULT_AMOUNTS[method]
        # K (step) and N (uniform, k-means) are different quantities: each keeps its own value.
        self._amounts = {_quantity(m): str(DEFAULT_AMOUNTS[m]) for m in ("uniform", "step")}
        self._amounts[_quantity(method)] = str(self.amount)

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(f"Grab from frames {self.start + 1}-{self.stop} ({self.stop - self.start} frames):")
            with RadioSet(id="method"):
                for method, label in METHOD_LABELS.items():
                    yield RadioButton(label, value=method == self.method, id=f"method-{method}")
            yield Label(self._amount_label(), id="amount-label")
            yield Input(str(self.amount), id="amount", type="integer", compact=True)
            yield Label("", id="problem")
            with Horizontal():
                yield Button("Grab", variant="primary", id="grab", compact=True)
                yield Button("Cancel", id="cancel", compact=True)

    def on_mount(self) -> None:
        self.query_one("#amount", Input).focus()

    def _amount_label(self) -> str:
        return "K (grab every K-th frame):" if self.method == "step" else "N (how many frames):"

    def on_radio_set_changed(self, event: RadioSet.Changed) -> None:
        before = _quantity(self.method)
        self.method = (event.pressed.id or "method-step").removeprefix("method-")
        self.query_one("#amount-label", Label).update(self._amount_label())
        if _quantity(self.method) != before:
            amount = self.query_one("#amount", Input)
            self._amounts[before] = amount.value
            amount.value = self._amounts[_quantity(self.method)]

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self._submit()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "grab":
            self._submit()
        else:
            self.dismiss(None)

    def _submit(self) -> None:
        value = parse_whole_number(self.query_one("#amount", Input).value, 1, 1_000_000)
        if value is None:
            self.query_one("#problem", Label).update("Type a whole number, 1 or more.")
            return
        self.dismiss(RangeRequest(self.start, self.stop, self.method, value))

    def action_cancel(self) -> None:
        self.dismiss(None)


class ConfirmScreen(ModalScreen[bool]):
    """A yes/no question; ``y`` confirms, ``n`` or ``escape`` declines (No has the focus)."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="ConfirmScreen")
    BINDINGS = [Binding("y", "answer(True)", "Yes"), Binding("n,escape", "answer(False)", "No")]

    def __init__(self, question: str, yes: str = "Yes") -> None:
        super().__init__()
        self.question = question
        self.yes = yes

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(self.question)
            with Horizontal():
                yield Button(f"{self.yes} (y)", variant="error", id="yes", compact=True)
                yield Button("No (n)", id="no", compact=True)

    def on_mount(self) -> None:
        self.query_one("#no", Button).focus()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "yes")

    def action_answer(self, answer: bool) -> None:
        self.dismiss(answer)
