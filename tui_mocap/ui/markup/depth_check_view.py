"""The mark-up screen's live 3D check: a braille view of this frame's reconstruction with
the root's path over the clip, and the form for the reconstruction settings."""

from __future__ import annotations

import numpy as np
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Checkbox, Input, Label

from ...markup_editor.depth_check import FramePose
from ...playback import frame_label
from ...reconstruction.settings import ORTHOGRAPHIC, ReconstructionSettings, SettingsError, settings_from_text, side_on_row
from ...render.camera import Camera
from ...render.depth_view import THREE_QUARTER, depth_raster
from ..raster_widget import RasterWidget
from .prompts import _DIALOG_CSS

ORBIT_STEP = 30.0
TITLE = "3D check"


class DepthCheckView(RasterWidget):
    """This frame in 3D, turned 60 degrees from the picture (depth runs across) or from
    above, over the root's path through the clip; the title says which frames the last
    solve covered, the subtitle whether the path has the camera's motion taken out."""

    DEFAULT_CSS = "DepthCheckView { height: 1fr; min-height: 6; border: round $panel-lighten-2; }"

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.camera = Camera(*THREE_QUARTER)
        self.pose: FramePose | None = None
        self.parents = np.zeros(0, np.int64)
        self.selected = -1
        self.trail: np.ndarray | None = None
        self.border_title = TITLE

    def show(self, pose: FramePose, parents: np.ndarray, selected: int, trail: np.ndarray | None = None) -> None:
        self.pose, self.parents, self.selected, self.trail = pose, parents, selected, trail
        self._paint()

    def show_path_note(self, subtitle: str, note: str, span: str = "") -> None:
        """Which frames the shown solve covers (``window 31-91``, ``whole clip``: in the
        title) and what the root's path is drawn from: a few words under the view, the
        whole story in its tooltip."""
        self.border_title = f"{TITLE} · {span}" if span else TITLE
        self.border_subtitle = subtitle
        self.tooltip = note or None

    def orbit(self, degrees: float) -> None:
        self.camera = self.camera.orbit(degrees, 0.0)
        self._paint()

    def toggle_top(self) -> str:
        """Top view <-> three-quarter view; returns which."""
        top = self.camera.pitch < 45
        self.camera = self.camera.preset("top") if top else Camera(*THREE_QUARTER)
        self._paint()
        return "top view" if top else "three-quarter view"

    def on_resize(self) -> None:
        self._paint()

    def _paint(self) -> None:
        if self.pose is None:
            return
        self.set_raster(depth_raster(self.pose.positions, self.parents, self.pose.unsure, self.selected,
                                     self.size.width, self.size.height, self.camera, self.trail))


class ReconstructionSettingsPrompt(ModalScreen[ReconstructionSettings | None]):
    """Scale, side-on frame, smoothing, camera (a field of view makes it a pinhole),
    elevation and the least-squares refinement; an empty field means "found by the
    reconstruction". The side-on frame is a source frame, as everywhere (the frame numbers
    the mark-up shows). Enter saves, escape cancels; a value the settings' table refuses is
    said under the fields with what is allowed."""

    DEFAULT_CSS = _DIALOG_CSS.format(name="ReconstructionSettingsPrompt") + \
        "ReconstructionSettingsPrompt .error { color: $error; }"
    BINDINGS = [Binding("escape", "cancel", "Cancel")]
    FIELDS = (("scale", "Scale (pixels per unit of length; empty: fitted)"),
              ("side_on_frame", "Side-on source frame (empty: none)"),
              ("smoothing", "Smoothing (frames, odd; 0: off)"),
              ("fov_degrees", "Field of view, degrees (empty: orthographic camera)"),
              ("elevation_degrees", "Camera elevation, degrees (empty: estimated)"))

    def __init__(self, settings: ReconstructionSettings, frame_indices: list[int] | None = None,
                 here: int | None = None) -> None:
        """``frame_indices``: the grabbed source frames (a side-on frame must be one);
        ``here``: the source frame on screen, named beside the question."""
        super().__init__()
        self.settings = settings
        self.frame_indices = frame_indices
        self.here = here

    def compose(self) -> ComposeResult:
        values = self.settings.to_dict()
        if values["camera"] == ORTHOGRAPHIC:
            values["fov_degrees"] = None
        with Vertical():
            yield Label("Reconstruction settings (saved in the project)")
            for key, question in self.FIELDS:
                if key == "side_on_frame" and self.here is not None:
                    question = question.replace("(empty", f"({self.here_text()}; empty")
                yield Label(question)
                value = values[key]
                yield Input("" if value is None else f"{value:g}", id=key, compact=True)
            yield Checkbox("Refine by least squares (fits the scale)", self.settings.refine, id="refine", compact=True)
            yield Label("", id="error", classes="error")
            yield Label("enter: save   escape: cancel", classes="hint")

    def here_text(self) -> str:
        """The frame on screen as the question counts it (its 0-based source index, as
        project.json keeps it) and as the mark-up shows it (Frame N/M, N from 1)."""
        if self.frame_indices and self.here in self.frame_indices:
            return f"this one: {self.here}, {frame_label(self.frame_indices.index(self.here), len(self.frame_indices))}"
        return f"this one: {self.here}"

    def on_mount(self) -> None:
        self.query_one(Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        try:
            self.dismiss(self.read())
        except SettingsError as error:
            self.query_one("#error", Label).update(str(error))

    def read(self) -> ReconstructionSettings:
        texts = {key: self.query_one(f"#{key}", Input).value for key, _ in self.FIELDS}
        chosen = settings_from_text(self.settings, texts)
        side_on_row(chosen.side_on_frame, self.frame_indices)  # a frame that is grabbed, or SettingsError
        return chosen.with_overrides(refine=self.query_one("#refine", Checkbox).value)

    def action_cancel(self) -> None:
        self.dismiss(None)
