"""The capture screen: watch the source, mark in/out, grab frames, edit the saved sequence.

All project changes happen on the event loop and are saved at once (autosave); decoding
and PNG writing run in threads so the interface never waits for them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.message import Message
from textual.screen import Screen
from textual.strip import Strip
from textual.widgets import ContentSwitcher, Static

from ...playback import Playback, frame_label, timecode
from ...progress import progress_line
from ...project import GrabbedFrame, Project, write_frame_image
from ...video.extract import RangeRequest, choose_frames, decode_selected
from ...video.fetcher import PictureFetcher, PictureRequest
from ...video.halfblock import CellImage, fit_cells
from ...video.source import FrameSource, open_source
from ..halfblock import HalfBlockPicture, cells_to_strips
from ..keys import FittingFooter, KeysAction
from ..names import HeaderLine, tighten
from ..picture_budget import BANDWIDTH_HELP, ScreenBudget
from ..vcr import VCR_BINDINGS, VcrActions
from .dialogs import DEFAULT_AMOUNTS, ConfirmScreen, GrabRangeScreen
from .scrubber import Scrubber
from .steady import SteadyPicture
from .strip import SavedStrip

SAVED_REVIEW_FPS = 4.0  # playing the saved view steps through grabbed frames this fast

# Every key is a priority binding, like the VCR keys: a priority binding acts as soon as its
# key arrives while the others wait in the screen's queue, so `c` then `right` arriving in one
# read (over SSH, key repeat) would otherwise step first and grab the next frame.
# The Footer shows the keys with show=True; at 80 columns every one of them reads in full.
CAPTURE_BINDINGS: list[Binding] = [replace(b, priority=True) for b in [
    *VCR_BINDINGS,
    Binding("i", "mark_in", "In", tooltip="Mark in: the range starts at this frame"),
    Binding("o", "mark_out", "Out", tooltip="Mark out: the range ends at this frame"),
    Binding("c", "grab", "Grab", tooltip="Grab this frame"),
    Binding("enter", "grab_range", "Range", tooltip="Grab frames of the in..out range..."),
    Binding("v", "toggle_view", "View", tooltip="Switch between the source and the saved frames"),
    Binding("x", "remove", "Remove", tooltip="Remove this frame from the saved frames"),
    Binding("X", "remove_all", "Remove all", show=False, tooltip="Remove all saved frames..."),
    Binding("u", "undo_remove", "Undo", tooltip="Undo the last removal"),
    Binding("escape", "stop_grab", "Stop grab", show=False, tooltip="Stop the running grab"),
    Binding("ctrl+s", "save", "Save", show=False, tooltip="Save the project now (it autosaves too)"),
    Binding("S", "steady", "Steady", show=False, tooltip="Steady picture: take the camera's own motion out (on / off)"),
    Binding("question_mark", "keys", "Keys", tooltip="Show every key of this screen"),
    Binding("q", "quit_capture", "Quit", tooltip="Quit (the project is saved)"),
]]
_SOURCE_ONLY = {"mark_in", "mark_out", "grab", "grab_range"}
_SAVED_ONLY = {"remove", "remove_all", "undo_remove"}


@dataclass
class PictureReady(Message):
    """A decoded picture (or why there is none), posted from the decoding thread."""

    key: Hashable
    strips: list[Strip]
    width: int
    error: str | None
    keys: np.ndarray | None = None  # the cells, so that the painter repaints only what changed


class PictureResized(Message):
    pass


class ResizingPicture(HalfBlockPicture):
    def on_resize(self) -> None:
        self.post_message(PictureResized())


class CaptureScreen(VcrActions, KeysAction, Screen):
    BINDINGS = CAPTURE_BINDINGS
    HELP_EXTRA = [BANDWIDTH_HELP]
    DEFAULT_CSS = """
    CaptureScreen #info, CaptureScreen #status { height: 1; background: $panel; color: $text; padding: 0 1; }
    CaptureScreen ContentSwitcher { height: 1fr; }
    CaptureScreen ContentSwitcher > Vertical { height: 1fr; }
    """

    def __init__(self, source: FrameSource, project: Project, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__()
        self.source = source
        self.project = project
        info = source.info
        self.playback = Playback(frame_count=info.frame_count, fps=info.fps, clock=clock)
        self.saved_playback = Playback(frame_count=len(project.frames), fps=SAVED_REVIEW_FPS, clock=clock)
        # Without its source a project can still be reviewed and edited in the saved view.
        self.view = "source" if source.available else "saved"
        self.fetcher = PictureFetcher(self._deliver)
        self.grab_progress = ""
        self._grab_cancel: threading.Event | None = None  # set while a range grab runs
        self._single_grabs: set[int] = set()  # frames of `c` being written
        self._range_choice = ("step", DEFAULT_AMOUNTS["step"])
        self._status_shown = ""
        self.steady = SteadyPicture(self)
        self.picture_budget: ScreenBudget | None = None  # made on mount, when the terminal is known
        self._budget_header = ""

    # -- layout
    def compose(self) -> ComposeResult:
        yield HeaderLine(id="info")
        with ContentSwitcher(initial=f"{self.view}-view"):
            with Vertical(id="source-view"):
                yield ResizingPicture(id="source-picture")
                yield Scrubber(id="scrubber")
            with Vertical(id="saved-view"):
                yield ResizingPicture(id="saved-picture")
                yield SavedStrip(id="strip")
        yield Static("", id="status")
        yield FittingFooter()

    def _show_header(self) -> None:
        """The project first, in full; then the source, its middle elided if need be; then
        what fits of its details."""
        info = self.source.info
        if info.kind == "images":
            source = f"{info.path.name}/"
            details = [f"{info.frame_count} images", f"{info.width}x{info.height}", f"shown at {info.fps:g} fps"]
        else:
            source = info.path.name
            details = [f"{info.width}x{info.height}", f"{info.fps:.4g} fps", *([info.codec] if info.codec else []),
                       f"{info.frame_count} frames"]
        if self._budget_header:
            details.insert(0, self._budget_header)
        self.query_one(HeaderLine).set_parts(self.project.folder.name, f"← {source}", details)

    def on_mount(self) -> None:
        self.picture_budget = ScreenBudget(self.app)
        self._show_header()
        for warning in self.source.warnings:
            self.notify(warning, title=self.source.info.path.name, severity="warning", timeout=10)
        # Ticks twice per frame of a 30 fps video, so a late tick does not skip a frame; a
        # tick that finds the same frame costs next to nothing.
        self.set_interval(1 / 60, self._tick)
        self._refresh_all()

    def on_resize(self) -> None:
        self._show_status()

    def on_unmount(self) -> None:
        self.fetcher.close()

    # -- state shown
    @property
    def active(self) -> Playback:
        return self.saved_playback if self.view == "saved" else self.playback

    @property
    def selected_frame(self) -> GrabbedFrame | None:
        frames = self.project.frames
        return frames[min(self.saved_playback.frame, len(frames) - 1)] if frames else None

    def _tick(self) -> None:
        playback = self.active
        if playback.playing:
            before = playback.frame
            playback.update()
            if playback.frame != before or not playback.playing:
                self._refresh_all()

    def _refresh_all(self) -> None:
        project = self.project
        self.query_one(Scrubber).update_state(
            self.source.info.frame_count, self.playback.frame, project.mark_in, project.mark_out, project.indices)
        self.query_one(SavedStrip).update_state(project.indices, self.saved_playback.frame)
        self._show_status()
        self._request_picture()

    def _show_status(self) -> None:
        status = self.query_one("#status", Static)
        text = tighten(self._status_text(), status.content_size.width)
        if text != self._status_shown:
            self._status_shown = text
            # One line that never changes height: skip the layout pass, it costs frames.
            status.update(text, layout=False)

    def _status_text(self) -> str:
        project, info = self.project, self.source.info
        if self.view == "saved":
            selected = self.selected_frame
            if selected is None:
                text = "Saved 0/0  nothing grabbed yet"
            else:
                text = (f"Saved {self.saved_playback.frame + 1}/{len(project.frames)}  "
                        f"{frame_label(selected.index, info.frame_count)}  {timecode(selected.time)}  "
                        f"{self.saved_playback.state_text()}")
        else:
            text = self.playback.status()
            marks = []
            if project.mark_in is not None:
                marks.append(f"in {project.mark_in + 1}")
            if project.mark_out is not None:
                marks.append(f"out {project.mark_out + 1}")
            if marks:
                text += "  " + " ".join(marks)
            text += f"  {len(project.frames)} grabbed" + (" (this one)" if project.has(self.playback.frame) else "")
        if self.steady.status():
            text += f"  {self.steady.status()}"
        if self.grab_progress:
            # First, so that a narrow terminal still shows it (and that escape stops it).
            text = f"{self.grab_progress}  {text}"
        return text

    # -- pictures
    def _request_picture(self) -> None:
        if self.view == "saved":
            picture = self.query_one("#saved-picture", HalfBlockPicture)
            selected = self.selected_frame
            if selected is None:
                picture.show_message("No frames grabbed yet. Press v for the source, c to grab a frame.")
                return
            key: Hashable = ("saved", selected.index)
            path = self.project.folder / selected.file
            load = lambda: _read_image(path)  # noqa: E731 - bound late on purpose
            key, load = self.steady.wrap(key, load, selected.index)
        else:
            picture = self.query_one("#source-picture", HalfBlockPicture)
            index = self.playback.frame
            key = ("source", index)
            if self.picture_budget is not None and not self.picture_budget.may_send(self.playback.playing):
                return  # over budget or the terminal is behind: this frame is skipped
            load = lambda: self.source.read(index)  # noqa: E731
            key, load = self.steady.wrap(key, load, index)
        cols, rows = fit_cells(self.source.info.width, self.source.info.height, picture.size.width, picture.size.height)
        if self.view == "source" and self.picture_budget is not None:
            cols, rows = self.picture_budget.cells_for(cols, rows)
        if cols and rows and (picture.shown_key != key or picture.message or picture.size_shown != (cols, rows)):
            self.fetcher.request(PictureRequest(key, load, cols, rows))

    def _deliver(self, request: PictureRequest, cells: CellImage | None, error: str | None) -> None:
        """In the decoding thread: strips of the picture, reduced to the budget's quality
        (over what the painter shows) when it is the source playing."""
        if cells is None:
            self.post_message(PictureReady(request.key, [], request.cols, error))
            return
        if request.key[0] == "source" and self.picture_budget is not None:
            strips, keys = self.picture_budget.reduce(cells)
        else:
            strips, keys = cells_to_strips(cells), cells.keys
        self.post_message(PictureReady(request.key, strips, request.cols, error, keys))

    def on_picture_ready(self, message: PictureReady) -> None:
        kind = message.key[0] if isinstance(message.key, tuple) else ""
        picture = self.query_one("#saved-picture" if kind == "saved" else "#source-picture", HalfBlockPicture)
        if message.error:
            picture.show_message(message.error, message.key)
            return
        ends = picture.show(message.key, message.strips, message.width, message.keys)
        if kind == "source" and self.picture_budget is not None:
            self.picture_budget.shown(message.keys, ends)
            if (header := self.picture_budget.header()) != self._budget_header:
                self._budget_header = header
                self._show_header()

    def on_picture_resized(self, message: PictureResized) -> None:
        self._request_picture()

    # -- VCR (the actions are the shared ones of ui/vcr.py)
    def vcr_playback(self) -> Playback:
        return self.active

    def vcr_show(self) -> None:
        self._refresh_all()

    def vcr_goto_frame(self) -> tuple[int, int]:
        # Frames are numbered as in the source in both views.
        selected = self.selected_frame
        current = selected.index if self.view == "saved" and selected is not None else self.playback.frame
        return current, self.source.info.frame_count

    def vcr_seek(self, frame: int) -> None:
        if self.view == "saved" and self.project.frames:
            # The grabbed frame nearest the one asked for: the saved view only holds those.
            self._select_nearest_saved(frame)
        else:
            self.playback.seek(frame)

    def on_scrubber_seek(self, message: Scrubber.Seek) -> None:
        self.playback.seek(message.frame)
        self._refresh_all()

    # -- marks
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in _SOURCE_ONLY and self.view != "source":
            return False
        if action in _SAVED_ONLY and self.view != "saved":
            return False
        return True

    def action_mark_in(self) -> None:
        project = self.project
        project.mark_in = self.playback.frame
        if project.mark_out is not None and project.mark_out < project.mark_in:
            project.mark_out = None  # an in after the out starts a new range, as editors do
        self._changed(f"In at {frame_label(project.mark_in, self.source.info.frame_count)}")

    def action_mark_out(self) -> None:
        project = self.project
        project.mark_out = self.playback.frame
        if project.mark_in is not None and project.mark_in > project.mark_out:
            project.mark_in = None
        self._changed(f"Out at {frame_label(project.mark_out, self.source.info.frame_count)}")

    # -- saving
    def _changed(self, message: str | None = None) -> bool:
        """Autosave after every change; a failed write is reported and nothing is lost in memory."""
        self.saved_playback.frame_count = len(self.project.frames)
        self.saved_playback.frame = min(self.saved_playback.frame, max(len(self.project.frames) - 1, 0))
        try:
            self.project.save()
        except OSError as error:
            self.notify(f"Could not save {self.project.folder}: {error.strerror or error}", severity="error", timeout=10)
            return False
        finally:
            self._refresh_all()
        if message:
            self.notify(message, timeout=3)
        return True

    def action_save(self) -> None:
        if self._changed():
            self.notify(f"Saved {self.project.folder.name} ({len(self.project.frames)} frames)", timeout=3)

    # -- grabbing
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
        try:
            write_frame_image(self.project.folder, index, self.source.read(index))
            frame = GrabbedFrame(index, self.source.info.time_of(index), self.source.frame_name(index))
            self.app.call_from_thread(self._grabbed_one, index, frame, f"Grabbed {label}")
        except Exception as error:  # reported, never a traceback
            self.app.call_from_thread(self._grabbed_one, index, None, f"Could not grab {label}: {error}")

    def _grabbed_one(self, index: int, frame: GrabbedFrame | None, message: str) -> None:
        self._single_grabs.discard(index)
        if frame is None:
            self.notify(message, severity="error", timeout=10)
            self._changed()
        else:
            self.project.record(frame)
            self._changed(message)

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
        call = self.app.call_from_thread
        shown = [0.0]

        def progress(done: int, total: int, what: str) -> None:
            if time.monotonic() - shown[0] > 0.2 or done == total:
                shown[0] = time.monotonic()
                call(self._show_progress, f"Grabbing {progress_line(done, total, what, width=12)} (escape stops)")

        try:
            # A source of its own: playback moving the shared decoder would break sequential decoding.
            with open_source(self.source.info.path) as source:
                indices = choose_frames(source, request, progress, cancel.is_set)
                missing = [index for index in indices if not self.project.has(index)]
                batch: list[GrabbedFrame] = []
                saved_at = time.monotonic()
                written = 0
                for index, image in decode_selected(source, missing, progress, cancel.is_set):
                    write_frame_image(self.project.folder, index, image)
                    written += 1
                    batch.append(GrabbedFrame(index, source.info.time_of(index), source.frame_name(index)))
                    if time.monotonic() - saved_at > 1.0:
                        call(self._recorded, batch, None, False)
                        batch, saved_at = [], time.monotonic()
            added = len(missing) if not cancel.is_set() else None
            summary = request.describe()
            if cancel.is_set():
                message = f"Stopped after {written} of {len(missing)} frames: {summary}"
            else:
                already = len(indices) - len(missing)
                message = f"Grabbed {added} frames: {summary}" + (f" ({already} were already grabbed)" if already else "")
            call(self._recorded, batch, message, True)
        except Exception as error:  # reported, never a traceback
            call(self._grab_failed, f"Grab stopped: {error}")

    def _show_progress(self, text: str) -> None:
        self.grab_progress = text
        self._show_status()

    def _recorded(self, frames: list[GrabbedFrame], message: str | None, finished: bool) -> None:
        for frame in frames:
            self.project.record(frame)
        if finished:
            self._grab_cancel = None
            self.grab_progress = ""
        self._changed(message)

    def _grab_failed(self, message: str) -> None:
        self._grab_cancel = None
        self.grab_progress = ""
        self.notify(message, severity="error", timeout=10)
        self._changed()

    def action_stop_grab(self) -> None:
        if self._grab_cancel is not None:
            self._grab_cancel.set()

    # -- the saved sequence
    def action_toggle_view(self) -> None:
        self.active.pause()
        self.view = "saved" if self.view == "source" else "source"
        if self.view == "saved" and self.project.frames:
            self._select_nearest_saved(self.playback.frame)
        self.query_one(ContentSwitcher).current = f"{self.view}-view"
        self.refresh_bindings()
        self._refresh_all()

    def _select_nearest_saved(self, index: int) -> None:
        indices = self.project.indices
        self.saved_playback.frame_count = len(indices)
        self.saved_playback.seek(min(range(len(indices)), key=lambda i: abs(indices[i] - index)))

    def action_remove(self) -> None:
        if self._refuse_while_grabbing():
            return
        selected = self.selected_frame
        if selected is None:
            self.notify("Nothing to remove", timeout=3)
            return
        self.project.remove([selected.index])
        self.fetcher.forget(("saved", selected.index))
        self._changed(f"Removed {frame_label(selected.index, self.source.info.frame_count)} (u puts it back)")

    def action_remove_all(self) -> None:
        if self._refuse_while_grabbing():
            return
        count = len(self.project.frames)
        if not count:
            self.notify("Nothing to remove", timeout=3)
            return
        question = f"Remove all {count} grabbed frames? (u puts them back)"
        self.app.push_screen(ConfirmScreen(question, yes="Remove all"), self._remove_all_confirmed)

    def _remove_all_confirmed(self, yes: bool | None) -> None:
        if yes:
            removed = self.project.remove(self.project.indices)
            self._changed(f"Removed all {len(removed)} frames (u puts them back)")

    def action_undo_remove(self) -> None:
        if self._refuse_while_grabbing():
            return
        restored = self.project.undo_remove()
        if not restored:
            self.notify("Nothing to undo", timeout=3)
            return
        self._select_nearest_saved(restored[0].index)
        count = len(restored)
        what = frame_label(restored[0].index, self.source.info.frame_count) if count == 1 else f"{count} frames"
        self._changed(f"Put back {what}")

    # -- the steadied picture
    def action_steady(self) -> None:
        self.steady.toggle()

    def refresh_picture(self) -> None:
        self._show_status()
        self._request_picture()

    def refresh_status(self) -> None:
        self._show_status()

    # -- leaving
    async def action_quit_capture(self) -> None:
        if self.grabbing:
            self.app.push_screen(
                ConfirmScreen("A grab is running. Stop it and quit? Frames grabbed so far are kept.", yes="Quit"),
                self._quit_confirmed)
            return
        await self._quit_confirmed(True)

    async def _quit_confirmed(self, yes: bool | None) -> None:
        if not yes:
            return
        if self._grab_cancel is not None or self._single_grabs:
            # Let the grabs record what they already wrote before the project is saved.
            if self._grab_cancel is not None:
                self._grab_cancel.set()
            await self.app.workers.wait_for_complete()
        self._changed()
        self.app.exit(0)


def _read_image(path: Path) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise OSError(f"{path.name} is missing or unreadable")
    return image
