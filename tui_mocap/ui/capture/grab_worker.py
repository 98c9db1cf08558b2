"""Grabbing off the event loop: writing one frame (``c``) or a range of frames, and the
messages the workers post to the capture screen, which records the frames on its loop."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path

from textual.message import Message

from ...progress import progress_line
from ...project import GrabbedFrame, write_frame_image
from ...video.extract import RangeRequest, choose_frames, decode_selected
from ...video.source import FrameSource, open_source

Post = Callable[[Message], bool]
PROGRESS_EVERY = 0.2  # s between progress reports
RECORD_EVERY = 1.0  # s between batches of frames recorded in the project while a range grab runs


class FrameGrabbed(Message):
    """``c`` wrote the frame's image (``frame`` is None when it could not)."""

    def __init__(self, index: int, frame: GrabbedFrame | None, text: str) -> None:
        super().__init__()
        self.index = index
        self.frame = frame
        self.text = text


class GrabProgress(Message):
    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text


class FramesRecorded(Message):
    """Frames of a range grab written to disk, to record in the project; ``finished``
    with the last batch, whose ``text`` says what was grabbed."""

    def __init__(self, frames: list[GrabbedFrame], text: str | None, finished: bool) -> None:
        super().__init__()
        self.frames = frames
        self.text = text
        self.finished = finished


class GrabFailed(Message):
    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text


def grab_one(folder: Path, source: FrameSource, index: int, label: str, post: Post) -> None:
    """Write one frame's image; what went wrong is posted, never raised."""
    try:
        write_frame_image(folder, index, source.read(index))
        frame = GrabbedFrame(index, source.info.time_of(index), source.frame_name(index))
        post(FrameGrabbed(index, frame, f"Grabbed {label}"))
    except Exception as error:  # reported, never a traceback
        post(FrameGrabbed(index, None, f"Could not grab {label}: {error}"))


def grab_range(folder: Path, source_path: Path, already: Callable[[int], bool], request: RangeRequest,
               cancel: threading.Event, post: Post) -> None:
    """Choose the range's frames and write those not grabbed yet (``already``), posting
    them in batches; stops soon after ``cancel`` is set, keeping what was written."""
    shown = [0.0]

    def progress(done: int, total: int, what: str) -> None:
        if time.monotonic() - shown[0] > PROGRESS_EVERY or done == total:
            shown[0] = time.monotonic()
            post(GrabProgress(f"Grabbing {progress_line(done, total, what, width=12)} (escape stops)"))

    try:
        # A source of its own: playback moving the shared decoder would break sequential decoding.
        with open_source(source_path) as source:
            indices = choose_frames(source, request, progress, cancel.is_set)
            missing = [index for index in indices if not already(index)]
            batch: list[GrabbedFrame] = []
            saved_at = time.monotonic()
            written = 0
            for index, image in decode_selected(source, missing, progress, cancel.is_set):
                write_frame_image(folder, index, image)
                written += 1
                batch.append(GrabbedFrame(index, source.info.time_of(index), source.frame_name(index)))
                if time.monotonic() - saved_at > RECORD_EVERY:
                    post(FramesRecorded(batch, None, False))
                    batch, saved_at = [], time.monotonic()
        added = len(missing) if not cancel.is_set() else None
        summary = request.describe()
        if cancel.is_set():
            message = f"Stopped after {written} of {len(missing)} frames: {summary}"
        else:
            skipped = len(indices) - len(missing)
            message = f"Grabbed {added} frames: {summary}" + (f" ({skipped} were already grabbed)" if skipped else "")
        post(FramesRecorded(batch, message, True))
    except Exception as error:  # reported, never a traceback
        post(GrabFailed(f"Grab stopped: {error}"))
