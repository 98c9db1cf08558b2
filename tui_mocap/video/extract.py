"""Grab frames of a range into a project: the work behind ``tui-mocap extract`` and the
capture screen's ``enter``.

Frames are decoded sequentially from the start of the file, never by seeking, so the frame
saved as index n is exactly the n-th frame a decoder produces.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import selection
from .source import FrameSource

# progress(done, total, what): called often; cheap callbacks only.
Progress = Callable[[int, int, str], None]


class FrameSink(Protocol):
    """Where grabbed frames go: a project. The project knows about its video source,
    never the other way round, so video code names only what it calls."""

    def has(self, index: int) -> bool: ...

    def add(self, index: int, image_bgr: np.ndarray, source_name: str | None = None) -> bool: ...

    def save(self) -> None: ...


def _no_progress(done: int, total: int, what: str) -> None:
    pass


@dataclass(frozen=True)
class RangeRequest:
    """Frames ``start..stop-1`` (0-based), chosen by ``method``: "step" uses ``amount``
    as K, "uniform" and "kmeans" as N."""

    start: int
    stop: int
    method: str = "step"
    amount: int = 1

    def describe(self) -> str:
        """What the request grabs, in the words the UI and CLI report.

        >>> RangeRequest(0, 100, "kmeans", 20).describe()
        '20 frames picked by k-means from frames 1-100'
        """
        span = f"frames {self.start + 1}-{self.stop}"
        if self.method == "step":
            return f"every {ordinal(self.amount)} frame of {span}" if self.amount > 1 else f"every frame of {span}"
        how = "spread uniformly over" if self.method == "uniform" else "picked by k-means from"
        return f"{self.amount} frames {how} {span}"


def ordinal(number: int) -> str:
    """``2nd``, ``3rd``, ...

    >>> [ordinal(n) for n in (2, 3, 4, 11, 12, 21, 102)]
    ['2nd', '3rd', '4th', '11th', '12th', '21st', '102nd']
    """
    suffix = "th" if 10 <= number % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(number % 10, "th")
    return f"{number}{suffix}"


def clamp_range(start: int | None, stop: int | None, frame_count: int) -> tuple[int, int]:
    """A 0-based half-open range inside the source.

    >>> clamp_range(None, None, 50), clamp_range(-5, 999, 50), clamp_range(40, 10, 50)
    ((0, 50), (0, 50), (40, 40))
    """
    start = min(max(start or 0, 0), frame_count)
    stop = frame_count if stop is None else min(max(stop, 0), frame_count)
    return start, max(start, stop)


def choose_frames(source: FrameSource, request: RangeRequest, progress: Progress = _no_progress,
                  cancelled: Callable[[], bool] = lambda: False) -> list[int]:
    """The source indices a request selects; k-means decodes the range once for thumbnails."""
    if request.method == "step":
        return selection.every_kth(request.start, request.stop, request.amount)
    if request.method == "uniform":
        return selection.uniform(request.start, request.stop, request.amount)
    if request.method != "kmeans":
        raise ValueError(f"unknown method {request.method!r}; use one of {', '.join(selection.METHODS)}")
    if request.amount >= request.stop - request.start:
        return list(range(request.start, request.stop))
    indices, thumbnails = [], []
    total = request.stop - request.start
    for done, (index, frame) in enumerate(source.frames(request.start, request.stop), start=1):
        if cancelled():
            return []
        indices.append(index)
        thumbnails.append(selection.thumbnail(frame))
        progress(done, total, "thumbnails")
    return selection.kmeans_pick(indices, np.array(thumbnails), request.amount)


def decode_selected(source: FrameSource, indices: Sequence[int], progress: Progress = _no_progress,
                    cancelled: Callable[[], bool] = lambda: False):
    """Yield (index, frame) for each wanted index, decoding sequentially through the span."""
    wanted = sorted(set(indices))
    if not wanted:
        return
    wanted_set = set(wanted)
    done = 0
    for index, frame in source.frames(wanted[0], wanted[-1] + 1):
        if cancelled():
            return
        if index in wanted_set:
            done += 1
            progress(done, len(wanted), "frames")
            yield index, frame


def grab_into(project: FrameSink, source: FrameSource, indices: Sequence[int], progress: Progress = _no_progress,
              cancelled: Callable[[], bool] = lambda: False, save_every: float | None = None) -> list[int]:
    """Write every wanted frame not yet in the project and record it; returns those added.

    The project file is saved after the images (every ``save_every`` seconds while it
    runs, when given), so an interrupted grab leaves at most a few PNGs that
    ``project.json`` does not list yet, never a listed frame without its PNG.
    """
    missing = [index for index in sorted(set(indices)) if not project.has(index)]
    added = []
    saved_at = time.monotonic()
    for index, frame in decode_selected(source, missing, progress, cancelled):
        if project.add(index, frame, source.frame_name(index)):
            added.append(index)
        if save_every is not None and time.monotonic() - saved_at >= save_every:
            project.save()
            saved_at = time.monotonic()
    return added
