"""One source for every list of keys: the ``?`` help, the command palette and the footer
are all generated from the current screen's bindings (and the app's own), so none can
drift from what the keys do.

A screen may add ``HELP_EXTRA`` rows (the mouse, keys of a widget) and ``EXTRA_COMMANDS``
(actions that have no key, such as the player's renderers) as class attributes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator
from functools import partial

from rich.cells import cell_len
from textual import events
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding
from textual.screen import Screen
from textual.widgets import Footer

from .dialogs import HelpScreen

COMMON_HELP = [
    ("ctrl+p", "command palette: every action by name"),
    ("ctrl+q", "quit, from any dialog too"),
]
# Textual's own palette entries that ours replace (its "Keys" panel is not our key list; its
# "Quit" exits at once, past a screen's own quit, which stops a running grab first).
_REPLACED_SYSTEM_COMMANDS = {"Keys", "Quit"}


def title_of(binding: Binding) -> str:
    """What a binding does in words: the full sentence when there is one."""
    return binding.tooltip or binding.description


def key_display(app: App, binding: Binding) -> str:
    """``home / g`` for a binding of several keys, each as the terminal user types it."""
    keys = [key.strip() for key in binding.key.split(",")]
    if binding.key_display and len(keys) == 1:
        return binding.key_display
    return " / ".join(app.get_key_display(dataclasses.replace(binding, key=key, key_display=None)) for key in keys)


def app_bindings(app: App) -> list[Binding]:
    """The bindings our app classes declare themselves (not Textual's defaults)."""
    found: list[Binding] = []
    for cls in type(app).__mro__:
        if cls.__module__.startswith("tui_mocap") and "BINDINGS" in cls.__dict__:
            found += [b for b in cls.__dict__["BINDINGS"] if isinstance(b, Binding)]
    return found


def screen_bindings(screen: Screen) -> list[tuple[Binding, str]]:
    """Every binding of the screen, then the app's that apply to it, each with the
    namespace its action runs in (``""`` the screen, ``"app."`` the app)."""
    own = [(b, "") for b in type(screen).BINDINGS if isinstance(b, Binding)]
    app = screen.app
    return own + [(b, "app.") for b in app_bindings(app) if app.check_action(b.action.split("(")[0], ()) is not False]


def help_rows(screen: Screen) -> list[tuple[str, str]]:
    """(keys, what they do) for every binding of the screen, then the mouse and the rest."""
    rows = [(key_display(screen.app, b), title_of(b)) for b, _ in screen_bindings(screen)]
    return rows + list(getattr(screen, "HELP_EXTRA", [])) + COMMON_HELP


def palette_commands(screen: Screen) -> Iterator[tuple[str, str, str]]:
    """(title, help, action) for every action the screen can run now; an action of the
    app is written ``app.NAME``."""
    seen: set[str] = set()
    for binding, namespace in screen_bindings(screen):
        action = namespace + binding.action
        if action in seen or (not namespace and screen.check_action(binding.action.split("(")[0], ()) is False):
            continue
        seen.add(action)
        yield title_of(binding), f"key: {key_display(screen.app, binding)}", action
    for title, action in getattr(screen, "EXTRA_COMMANDS", []):
        yield title, "", action


class KeysAction:
    """``?``: the list of every key of this screen."""

    def action_keys(self) -> None:
        screen: Screen = self  # type: ignore[assignment]
        screen.app.push_screen(HelpScreen(help_rows(screen)))


class ShellApp(App):
    """The command palette reaches every action of the current screen, with its key."""

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        ours = list(palette_commands(screen)) if isinstance(screen, KeysAction) else []
        titles = {title for title, _, _ in ours} | (_REPLACED_SYSTEM_COMMANDS if ours else set())
        yield from (command for command in super().get_system_commands(screen) if command.title not in titles)
        for title, help_text, action in ours:
            run = partial(self.run_action, action.removeprefix("app.")) if action.startswith("app.") else partial(screen.run_action, action)
            yield SystemCommand(title, help_text, partial(self.call_later, run))


def fitting_keys(widths: list[int], room: int) -> int:
    """How many footer keys, in order, fit in ``room`` cells (each takes its width and a
    gap of one): the first ones are the most needed, the rest stay in ``?`` and ctrl+p.

    >>> fitting_keys([10, 8, 9], 20), fitting_keys([10, 8, 9], 30), fitting_keys([], 5)
    (2, 3, 0)
    """
    used = 0
    for count, width in enumerate(widths):
        used += width + 1
        if used > room + 1:  # the last key needs no gap after it
            return count
    return len(widths)


class FittingFooter(Footer):
    """A compact Footer that shows only the keys that read in full at this width, so
    no key is cut ("m Ma") and the palette key keeps its place on the right."""

    PALETTE_CELLS = 12  # "▏^p palette" and a gap

    def __init__(self) -> None:
        super().__init__(compact=True)
        self._laid_out_for = 0

    def compose(self) -> ComposeResult:
        widgets = list(super().compose())
        # Footer yields FooterKey widgets (key_display, description); the palette's is docked right.
        keys = [w for w in widgets if hasattr(w, "key_display") and not w.has_class("-command-palette")]
        others = [w for w in widgets if w not in keys]
        width = self.size.width or self.app.size.width
        self._laid_out_for = width
        widths = [cell_len(key.key_display) + 1 + cell_len(key.description) for key in keys]
        shown = fitting_keys(widths, width - self.PALETTE_CELLS)
        yield from keys[:shown]
        yield from others

    def on_resize(self, event: events.Resize) -> None:
        if event.size.width != self._laid_out_for:
            self.call_after_refresh(self.recompose)
