"""The capture screen: watch the source, mark in/out, grab frames, edit the saved sequence.

All project changes happen on the event loop and are saved at once (autosave); decoding
and PNG writing run in threads so the interface never waits for them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from textual import work
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.message import Message
from textual.screen import Screen
from textual.strip import Strip
from textual.widgets import ContentSwitcher, Static

from ...playback import Playback, frame_label, timecode
from ...project import GrabbedFrame, Project
from ...video.fetcher import PictureFetcher, PictureRequest
from ...video.halfblock import CellImage, fit_cells
from ...video.source import FrameSource
from ..halfblock_picture import HalfBlockPicture, cells_to_strips
from ..keys import FittingFooter, KeysAction
from ..names import HeaderLine, tighten
from ..picture_budget import BANDWIDTH_HELP, ScreenBudget
from ..vcr import VcrActions
from .capture_keys import CAPTURE_BINDINGS, SAVED_ONLY, SOURCE_ONLY
from .grab_dialogs import DEFAULT_AMOUNTS, ConfirmScreen
from .grab_actions import GrabActions
from .scrubber import RangeScrubber
from .steady import SteadyComputed, SteadyPicture, SteadyProgress, follow_camera
from .strip import SavedStrip

SAVED_REVIEW_FPS = 4.0  # playing the saved view steps through grabbed frames this fast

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


class ReadyToQuit(Message):
    """Quitting, once the messages of the workers that were running have been handled."""


class ResizingPicture(HalfBlockPicture):
    def on_resize(self) -> None:
        self.post_message(PictureResized())


def undo_remove_message(restored: list[GrabbedFrame], again: list[GrabbedFrame], frame_count: int) -> str:
    """What undoing a removal did: the frames put back, and those it could not put back
    because they were grabbed again since (their removed copies are deleted).

    >>> undo_remove_message([], [GrabbedFrame(40, 4.0)], 330)
    'Nothing put back: Frame 41/330 was grabbed again after the removal (its removed copy is deleted)'
    >>> undo_remove_message([GrabbedFrame(3, 0.3), GrabbedFrame(5, 0.5)], [], 330)
    'Put back 2 frames'
    """
    def frames(group: list[GrabbedFrame]) -> str:
        return frame_label(group[0].index, frame_count) if len(group) == 1 else f"{len(group)} frames"

    said = f"Put back {frames(restored)}" if restored else "Nothing put back"
    if again:
        one = len(again) == 1
        said += (f"{'; ' if restored else ': '}{frames(again)} {'was' if one else 'were'} grabbed again after the removal "
                 f"({'its removed copy is' if one else 'their removed copies are'} deleted)")
    return said


class CaptureScreen(GrabActions, VcrActions, KeysAction, Screen):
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
        self.steady = SteadyPicture(project, self)
        self.picture_budget: ScreenBudget | None = None  # made on mount, when the terminal is known
        self._budget_header = ""

    # -- layout
    def compose(self) -> ComposeResult:
        yield HeaderLine(id="info")
        with ContentSwitcher(initial=f"{self.view}-view"):
            with Vertical(id="source-view"):
                yield ResizingPicture(id="source-picture")
                yield RangeScrubber(id="scrubber")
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
        # Read-only from the start, beside the name, which is never cut: not first learnt from a refused edit.
        name = self.project.folder.name + ("  read-only" if self.project.read_only else "")
        self.query_one(HeaderLine).set_parts(name, f"← {source}", details)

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
        self.query_one(RangeScrubber).update_state(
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

    def on_range_scrubber_seek(self, message: RangeScrubber.Seek) -> None:
        self.playback.seek(message.frame)
        self._refresh_all()

    # -- marks
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in SOURCE_ONLY and self.view != "source":
            return False
        if action in SAVED_ONLY and self.view != "saved":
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
        again = self.project.grabbed_again()
        restored = self.project.undo_remove()
        if not restored and not again:
            self.notify("Nothing to undo", timeout=3)
            return
        self._select_nearest_saved((restored or again)[0].index)
        self._changed(undo_remove_message(restored, again, self.source.info.frame_count))

    # -- the steadied picture
    def action_steady(self) -> None:
        self.steady.toggle()

    def refresh_picture(self) -> None:
        self._show_status()
        self._request_picture()

    def refresh_status(self) -> None:
        self._show_status()

    def start_following_camera(self) -> None:
        self._follow_camera()

    @work(thread=True, group="steady", exclusive=True, exit_on_error=False)
    def _follow_camera(self) -> None:
        follow_camera(self.project, self.post_message)

    def on_steady_progress(self, message: SteadyProgress) -> None:
        self.steady.show_progress(message.text)

    def on_steady_computed(self, message: SteadyComputed) -> None:
        self.steady.done(message.result)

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
        # After what the grabs posted: their frames are recorded before the project is saved.
        self.post_message(ReadyToQuit())

    def on_ready_to_quit(self, message: ReadyToQuit) -> None:
        self._changed()
        self.app.exit(0)


def _read_image(path: Path) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise OSError(f"{path.name} is missing or unreadable")
    return image
