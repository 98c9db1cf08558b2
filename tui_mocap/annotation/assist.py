"""Tracking applied to a mark-up: which frames to fill from which keyframes, as edits."""

from __future__ import annotations

import numpy as np

from ..tracking.tracker import FrameSource, Track, track_between, track_forward
from .history import Edit, fill_tracked
from .markup import Markup


def surrounding_keyframes(markup: Markup, frame: int) -> tuple[int | None, int | None]:
    """The nearest keyframe at or before ``frame`` and the nearest one after it."""
    keys = np.flatnonzero(markup.keyframes)
    before = keys[keys <= frame]
    after = keys[keys > frame]
    return (int(before[-1]) if before.size else None, int(after[0]) if after.size else None)


def _start_points(markup: Markup, frame: int) -> np.ndarray:
    return np.where(markup.present[frame, :, None], markup.points[frame], np.nan)


def track_between_keyframes(markup: Markup, frames: FrameSource, first: int, last: int) -> Edit:
    """An edit filling the frames strictly between keyframes ``first`` and ``last``."""
    track = track_between(frames, first, last, _start_points(markup, first), _start_points(markup, last))
    edit = fill_tracked(markup, slice(first + 1, last), track.points[1:-1], track.confidence[1:-1], track.review[1:-1])
    return Edit(f"track frames {first + 1}-{last - 1}", edit.patches)


def track_previous(markup: Markup, frames: FrameSource, frame: int) -> Track:
    """``frame - 1``'s points tracked onto ``frame`` (row 1 of the track); appearance is
    compared with the nearest keyframe before (when there is one) and confidence carries
    on from ``frame - 1``'s."""
    key, _ = surrounding_keyframes(markup, frame - 1)
    keyframe = None if key is None else (key, _start_points(markup, key))
    start_confidence = np.where(markup.present[frame - 1], markup.confidence[frame - 1], 0.0)
    return track_forward(frames, frame - 1, frame + 1, _start_points(markup, frame - 1), start_confidence, keyframe)


def track_from_previous(markup: Markup, frames: FrameSource, frame: int) -> Edit:
    """An edit filling ``frame`` by tracking from ``frame - 1`` (see :func:`track_previous`)."""
    track = track_previous(markup, frames, frame)
    edit = fill_tracked(markup, slice(frame, frame + 1), track.points[1:], track.confidence[1:], track.review[1:])
    return Edit(f"track frame {frame}", edit.patches)
