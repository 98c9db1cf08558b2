"""The bandwidth budget of a screen's video picture: the glue between a Textual screen and
:class:`~tui_mocap.video.budget.PictureBudget` (the decisions are all there).

A screen asks :meth:`ScreenBudget.may_send` before it requests a frame while playing,
builds its strips from :meth:`ScreenBudget.reduce` (in the decoding thread), and reports
what the painter repainted with :meth:`ScreenBudget.shown`.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from textual.app import App
from textual.strip import Strip

from ..video.bandwidth import Quality, estimate_bytes, reduce_picture
from ..bandwidth_setting import configured_rate
from ..video.budget import PictureBudget
from ..video.halfblock import CellImage
from .halfblock_picture import cells_to_strips, terminal_backlog

BANDWIDTH_HELP = ("--bandwidth 250k", "pictures within this many bytes a second (or TUI_MOCAP_BANDWIDTH; off: no limit)")

_COLOUR_SYSTEMS = {"truecolor": "truecolor", "256": "256", "standard": "standard", "windows": "standard"}


class ScreenBudget:
    """One budget per screen, made when the app knows its terminal."""

    def __init__(self, app: App, clock: Callable[[], float] = time.monotonic) -> None:
        self.app = app
        self.clock = clock
        colour_system = _COLOUR_SYSTEMS.get(app.console.color_system or "truecolor", "truecolor")
        try:
            rate = configured_rate(None, *app.size)
        except ValueError as error:  # a bad TUI_MOCAP_BANDWIDTH: say so, play without a budget
            app.notify(str(error), title="TUI_MOCAP_BANDWIDTH", severity="warning", timeout=10)
            rate = 0
        self.budget = PictureBudget(rate, colour_system)
        self.playing = False
        self._shown: np.ndarray | None = None  # the keys on the terminal (set on the event loop)

    @property
    def quality(self) -> Quality:
        """The ladder's quality while playing; a still picture is shown in full."""
        return self.budget.quality if self.playing else Quality()

    def may_send(self, playing: bool) -> bool:
        """Whether a new frame may be requested now (always, for a still picture)."""
        self.playing = playing
        return not playing or self.budget.may_send(self.clock(), terminal_backlog(self.app))

    def cells_for(self, cols: int, rows: int) -> tuple[int, int]:
        """The picture's size in cells at the current quality (smaller on the last steps)."""
        scale = self.quality.scale
        return max(1, round(cols * scale)), max(1, round(rows * scale))

    def reduce(self, cells: CellImage) -> tuple[list[Strip], np.ndarray]:
        """Strips and keys of ``cells`` at the current quality over what is shown (safe
        in the decoding thread: it only reads the last keys shown)."""
        reduced = reduce_picture(self._shown, cells.keys, self.quality, self.budget.colour_system)
        return cells_to_strips(CellImage(reduced.keys)), reduced.keys

    def shown(self, keys: np.ndarray | None, ends: np.ndarray | None) -> None:
        """The painter repainted ``ends`` of ``keys`` (None: all of it)."""
        self._shown = keys
        if keys is None:
            return
        if not self.playing:  # a still picture: what a full one costs tells where to start playing
            self.budget.full_picture(estimate_bytes(keys, np.full(keys.shape[0], keys.shape[1]), self.budget.colour_system))
            return
        if ends is None:
            ends = np.full(keys.shape[0], keys.shape[1])
        self.budget.spent(self.clock(), estimate_bytes(keys, ends, self.budget.colour_system))

    def header(self) -> str:
        """The header's words while playing reduced; a still picture is never reduced."""
        return self.budget.state().header() if self.playing else ""
