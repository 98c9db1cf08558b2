"""The VCR vocabulary of every screen that plays frames: the player, the capture view and
the mark-up. One table of keys, one implementation of each action, one set of messages.

A focused Tree or list swallows space, enter and the arrows, so the bindings are
``priority=True``. A screen mixes in :class:`VcrActions` and says which :class:`Playback`
the keys move and how to show a change; everything else is here. ``description`` is the
short word the Footer shows, ``tooltip`` the full sentence of ``?`` and the palette.
"""

from __future__ import annotations

from dataclasses import replace

from textual.binding import Binding

from ..playback import Playback
from .dialogs import GotoFrameScreen

BIG_STEP = 10


def _vcr(keys: str, action: str, short: str, long: str, show: bool = False, key_display: str | None = None) -> Binding:
    return Binding(keys, action, short, show=show, priority=True, tooltip=long, key_display=key_display)


VCR_BINDINGS: list[Binding] = [
    _vcr("space", "vcr_toggle", "Play", "Play / pause", show=True),
    _vcr("r", "vcr_reverse", "Reverse", "Reverse the playing direction"),
    _vcr("left", "vcr_step(-1)", "Back", "Previous frame"),
    _vcr("right", "vcr_step(1)", "Next", "Next frame"),
    _vcr("shift+left", f"vcr_step({-BIG_STEP})", "-10", f"Back {BIG_STEP} frames"),
    _vcr("shift+right", f"vcr_step({BIG_STEP})", "+10", f"Forward {BIG_STEP} frames"),
    # Home and End are unreliable in tmux: g and G always work.
    _vcr("home,g", "vcr_first", "First", "First frame"),
    _vcr("end,G", "vcr_last", "Last", "Last frame"),
    _vcr("left_square_bracket", "vcr_slower", "Slower", "Slower"),
    _vcr("right_square_bracket", "vcr_faster", "Faster", "Faster"),
    _vcr("l", "vcr_loop", "Loop", "Loop on / off"),
    _vcr("s", "vcr_stop", "Stop", "Stop (back to the first frame)"),
    _vcr("colon", "vcr_goto", "Go to", "Go to frame...", key_display=":"),
]

# Where the arrows move a cursor (the mark-up), frames step with , and . (< and > by ten).
_STEP_KEYS = {"vcr_step(-1)": ("comma", ","), "vcr_step(1)": ("full_stop", "."),
              f"vcr_step({-BIG_STEP})": ("less_than_sign", "<"), f"vcr_step({BIG_STEP})": ("greater_than_sign", ">")}
VCR_BINDINGS_BESIDE_A_CURSOR: list[Binding] = [
    replace(b, key=_STEP_KEYS[b.action][0], key_display=_STEP_KEYS[b.action][1]) if b.action in _STEP_KEYS else b
    for b in VCR_BINDINGS
]


def speed_message(speed: float) -> str:
    """What the speed keys say.

    >>> speed_message(1.5)
    'Speed 1.5x'
    """
    return f"Speed {speed:g}x"


def loop_message(loop: bool) -> str:
    """What the loop key says.

    >>> loop_message(True), loop_message(False)
    ('Loop on', 'Loop off: playing stops at the end')
    """
    return "Loop on" if loop else "Loop off: playing stops at the end"


def direction_message(direction: int) -> str:
    """What the reverse key says.

    >>> direction_message(-1)
    'Playing direction: reverse'
    """
    return f"Playing direction: {'forward' if direction > 0 else 'reverse'}"


NOTE_SECONDS = 1.5


class VcrActions:
    """The ``vcr_*`` actions, for a Screen that defines :meth:`vcr_playback` and :meth:`vcr_show`.

    Frame changes are shown by the screen's own counter (``Frame N/M``); what the counter
    does not show (speed, loop, direction) is told in a short notification.
    """

    def vcr_playback(self) -> Playback:
        """The playback the keys move now."""
        raise NotImplementedError

    def vcr_show(self) -> None:
        """Show the playback's frame and state after a change."""
        raise NotImplementedError

    def vcr_goto_frame(self) -> tuple[int, int]:
        """(current frame, frame count) the go-to dialog offers, 0-based."""
        playback = self.vcr_playback()
        return playback.frame, playback.frame_count

    def vcr_seek(self, frame: int) -> None:
        """Go to ``frame`` as typed in the go-to dialog (0-based)."""
        self.vcr_playback().seek(frame)

    def _vcr_note(self, message: str) -> None:
        self.notify(message, timeout=NOTE_SECONDS)  # type: ignore[attr-defined]

    def action_vcr_toggle(self) -> None:
        self.vcr_playback().toggle()
        self.vcr_show()

    def action_vcr_play(self, direction: int) -> None:
        playback = self.vcr_playback()
        if playback.direction != direction:
            playback.reverse()
        playback.play()
        self.vcr_show()

    def action_vcr_pause(self) -> None:
        self.vcr_playback().pause()
        self.vcr_show()

    def action_vcr_reverse(self) -> None:
        playback = self.vcr_playback()
        playback.reverse()
        self._vcr_note(direction_message(playback.direction))
        self.vcr_show()

    def action_vcr_step(self, frames: int) -> None:
        self.vcr_playback().step(frames)
        self.vcr_show()

    def action_vcr_first(self) -> None:
        self.vcr_playback().first()
        self.vcr_show()

    def action_vcr_last(self) -> None:
        self.vcr_playback().last()
        self.vcr_show()

    def action_vcr_slower(self) -> None:
        self._vcr_note(speed_message(self.vcr_playback().slower()))
        self.vcr_show()

    def action_vcr_faster(self) -> None:
        self._vcr_note(speed_message(self.vcr_playback().faster()))
        self.vcr_show()

    def action_vcr_loop(self) -> None:
        self._vcr_note(loop_message(self.vcr_playback().toggle_loop()))
        self.vcr_show()

    def action_vcr_stop(self) -> None:
        self.vcr_playback().stop()
        self.vcr_show()

    def action_vcr_goto(self) -> None:
        frame, count = self.vcr_goto_frame()
        if count <= 0:
            self._vcr_note("No frames to go to")
            return

        def went(chosen: int | None) -> None:
            if chosen is not None:
                self.vcr_seek(chosen)
                self.vcr_show()

        self.app.push_screen(GotoFrameScreen(frame, count), went)  # type: ignore[attr-defined]


__all__ = ["BIG_STEP", "VCR_BINDINGS", "VCR_BINDINGS_BESIDE_A_CURSOR", "VcrActions"]
