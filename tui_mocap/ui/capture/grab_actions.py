"""Grabbing on the capture screen: ``c`` grabs this frame, enter a range of frames chosen in
a dialog (escape stops it); the images are written by workers, whose messages record the
frames in the project on the event loop."""

from __future__ import annotations

import threading
from collections.abc import Callable

from textual import work
from textual.app import App

from ...playback import Playback, frame_label
from ...project import Project
from ...video.extract import RangeRequest
from ...video.source import FrameSource
from .grab_dialogs import GrabRangeScreen
from .grab_worker import FrameGrabbed, FramesRecorded, GrabFailed, GrabProgress, grab_one, grab_range


class GrabActions:
    """For the capture screen: it provides the project, the source and its playback, the
    grabs' state (``_grab_cancel``, ``_single_grabs``, ``_range_choice``, ``grab_progress``),
    ``_changed`` (save and redraw), ``_refresh_all`` and ``_show_status``."""

    project: Project
    source: FrameSource
    playback: Playback
    app: App
    grab_progress: str
    _grab_cancel: threading.Event | None
    _single_grabs: set[int]
    _range_choice: tuple[str, int]
    _changed: Callable[..., bool]
    _refresh_all: Callable[[], None]
    _show_status: Callable[[], None]
    notify: Callable[..., None]
    post_message: Callable[..., bool]

    @property
    def grabbing(self) -> bool:
        return self._grab_cancel is not None

    def _refuse_while_grabbing(self) -> bool:
        """Changing the frames waits for a running grab, and never happens in a project
        opened read-only (another session holds it)."""
        if self.project.read_only:
            self.notify("This project is open read-only (another session holds it): nothing can change",
                        severity="warning", timeout=5)
            return True
        if self.grabbing:
            self.notify("A grab is running; escape stops it", severity="warning", timeout=3)
        return self.grabbing

    def action_grab(self) -> None:
        if self._refuse_while_grabbing():
            return
        index = self.playback.frame
        label = frame_label(index, self.source.info.frame_count)
        if self.project.has(index) or index in self._single_grabs:
            self.notify(f"{label} is already grabbed", timeout=3)
            return
        # Single grabs do not wait for one another: `c`, step, `c` as fast as keys repeat.
        self._single_grabs.add(index)
        self._grab_one(index, label)

    @work(thread=True, group="grab-one", exit_on_error=False)
    def _grab_one(self, index: int, label: str) -> None:
        grab_one(self.project.folder, self.source, index, label, self.post_message)

    def on_frame_grabbed(self, message: FrameGrabbed) -> None:
        self._single_grabs.discard(message.index)
        if message.frame is None:
            self.notify(message.text, severity="error", timeout=10)
            self._changed()
        else:
            self.project.record(message.frame)
            self._changed(message.text)

    def action_grab_range(self) -> None:
        if self._refuse_while_grabbing():
            return
        last = self.source.info.frame_count - 1
        start = self.project.mark_in if self.project.mark_in is not None else 0
        stop = (self.project.mark_out if self.project.mark_out is not None else last) + 1
        method, amount = self._range_choice
        self.app.push_screen(GrabRangeScreen(start, stop, method, amount), self._range_chosen)

    def _range_chosen(self, request: RangeRequest | None) -> None:
        if request is None:
            return
        self._range_choice = (request.method, request.amount)
        self._grab_cancel = threading.Event()
        self.grab_progress = "Grabbing..."
        self._refresh_all()
        self._grab_range(request, self._grab_cancel)

    @work(thread=True, group="grab", exit_on_error=False)
    def _grab_range(self, request: RangeRequest, cancel: threading.Event) -> None:
        grab_range(self.project.folder, self.source.info.path, self.project.has, request, cancel, self.post_message)

    def on_grab_progress(self, message: GrabProgress) -> None:
        self._show_progress(message.text)

    def _show_progress(self, text: str) -> None:
        self.grab_progress = text
        self._show_status()

    def on_frames_recorded(self, message: FramesRecorded) -> None:
        for frame in message.frames:
            self.project.record(frame)
        if message.finished:
            self._grab_cancel = None
            self.grab_progress = ""
        self._changed(message.text)

    def on_grab_failed(self, message: GrabFailed) -> None:
        self._grab_cancel = None
        self.grab_progress = ""
        self.notify(message.text, severity="error", timeout=10)
        self._changed()

    def action_stop_grab(self) -> None:
        if self._grab_cancel is not None:
            self._grab_cancel.set()
