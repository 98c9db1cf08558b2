"""The reconstruction over the footage, one frame at a time in half blocks: the picture
``render PROJECT --overlay`` writes (marks, the skeleton projected back and coloured by its
error, the turned view beside it), one key away in the mark-up."""

from __future__ import annotations

import cv2
import numpy as np
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.screen import ModalScreen
from textual.widgets import Static

from ...markup_editor.session import MarkupSession
from ...playback import frame_label
from ...video.halfblock import fit_cells, to_cells
from ...workflows import ProjectWorkflowError, reconstruct_project
from ...workflows.overlay_check import OverlayCheck, OverlayPictures, overlay_check
from ..halfblock_picture import HalfBlockPicture, cells_to_strips
from .markup_keys import OVERLAY_KEY


class OverlayScreen(ModalScreen[int]):
    """Frame ``row`` of ``check`` over its grabbed picture; , and . step, escape or f closes
    (returning the row shown, so the mark-up can follow)."""

    DEFAULT_CSS = """
    OverlayScreen { background: $background 60%; }
    OverlayScreen HalfBlockPicture { height: 1fr; }
    OverlayScreen #overlay-hint { height: 1; color: $text-muted; }
    """
    BINDINGS = [Binding("comma", "step(-1)", "Prev", key_display=",", priority=True),
                Binding("full_stop", "step(1)", "Next", key_display=".", priority=True),
                Binding(f"escape,{OVERLAY_KEY}", "close", "Close", key_display="esc", priority=True)]

    def __init__(self, check: OverlayCheck, session: MarkupSession, row: int) -> None:
        super().__init__()
        self.check, self.session, self.row = check, session, row
        self.pictures = OverlayPictures(check)

    def compose(self) -> ComposeResult:
        yield HalfBlockPicture(id="overlay-picture")
        yield Static("", id="overlay-hint")

    def on_mount(self) -> None:
        self.paint()

    def on_resize(self) -> None:
        self.paint()

    def picture(self) -> np.ndarray:
        """This row's overlay as BGR (the half-block painter's order)."""
        image = self.session.images(self.row)
        rgb = np.zeros((360, 640, 3), np.uint8) if image is None else cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
        return cv2.cvtColor(self.pictures.picture(self.row, rgb), cv2.COLOR_RGB2BGR)

    def paint(self) -> None:
        widget = self.query_one(HalfBlockPicture)
        width, height = widget.size
        if width <= 0 or height <= 0:
            return
        bgr = self.picture()
        cols, rows = fit_cells(bgr.shape[1], bgr.shape[0], width, height)
        cells = to_cells(bgr, cols, rows)
        widget.show(("overlay", self.row, cols, rows), cells_to_strips(cells), cells.cols)
        self.query_one("#overlay-hint", Static).update(
            f"reconstruction over {frame_label(self.row, self.check.frame_count)} (source frame {self.check.source_frames[self.row]}): "
            "rings are your marks, dots the 3D joints projected back (green on the mark, red 10 px off)   , . step   esc close")

    def action_step(self, delta: int) -> None:
        self.row = min(max(self.row + delta, 0), self.check.frame_count - 1)
        self.paint()

    def action_close(self) -> None:
        self.dismiss(self.row)


class OverlayActions:
    """For the mark-up screen: it provides the session, its ``playback`` and ``_go_to(row)``; the key
    reconstructs the clip in a thread (from the camera-motion cache only, never reading the
    source) and opens the overlay on this frame."""

    session: MarkupSession

    def action_overlay_view(self) -> None:
        self.notify("reconstructing the clip for the overlay...", timeout=2)
        self._overlay_in_background(self.session.snapshot(), self.session.frame)

    @work(thread=True, exclusive=True, group="overlay")
    def _overlay_in_background(self, snapshot, row: int) -> None:
        try:
            outcome = reconstruct_project(snapshot, follow_camera=False)
            check = overlay_check(outcome)
        except ProjectWorkflowError as error:
            self.app.call_from_thread(self.notify, f"no overlay: {error}", severity="warning")
            return
        except Exception as error:  # noqa: BLE001 - a failed picture must not end the session
            self.app.call_from_thread(self.notify, f"no overlay: {type(error).__name__}: {error}", severity="error")
            return
        self.app.call_from_thread(self._open_overlay, check, row)

    def _open_overlay(self, check: OverlayCheck, row: int) -> None:
        self.app.push_screen(OverlayScreen(check, self.session, row), self._overlay_closed)

    def _overlay_closed(self, row: int | None) -> None:
        if row is not None and row != self.session.frame:
            self.playback.seek(row)
            self._go_to(row)
