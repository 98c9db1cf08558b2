"""Motion: a skeleton and its per-frame channel values."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .skeleton import Skeleton


@dataclass
class Motion:
    """``values`` is float64 ``(frames, channels)`` in the skeleton's channel order."""

    skeleton: Skeleton
    values: np.ndarray
    frame_time: float = 1 / 30
    warnings: list[str] = field(default_factory=list)
    source: Path | None = None
    format: str = "bvh"

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=np.float64)
        channels = self.skeleton.channel_count
        if values.ndim != 2 or values.shape[1] != channels:
            if channels == 0:
                raise ValueError("a skeleton without channels needs values shaped (frames, 0)")
            values = values.reshape(-1, channels)
        self.values = values

    @property
    def frame_count(self) -> int:
        return int(self.values.shape[0])

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time if self.frame_time > 0 else 0.0

    @property
    def duration(self) -> float:
        return self.frame_count * self.frame_time

    def joint_values(self, index: int) -> np.ndarray:
        """``(frames, len(channels))`` values of one joint."""
        start = int(self.skeleton.channel_starts[index])
        return self.values[:, start : start + len(self.skeleton.joints[index].channels)]


def _rounded(array: np.ndarray, digits: int = 6) -> list:
    return np.round(array, digits).tolist()


def motion_summary(motion: Motion) -> dict:
    """Everything about a motion but its frames, as JSON-ready values (what ``info`` prints).

    >>> from tui_mocap.skeleton import Joint, Skeleton
    >>> hips = Joint("hips", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition"))
    >>> summary = motion_summary(Motion(Skeleton([hips]), np.zeros((2, 3)), frame_time=0.5))
    >>> summary["frames"], summary["fps"], summary["joints"][0]["channels"]
    (2, 2.0, ['Xposition', 'Yposition', 'Zposition'])
    """
    skeleton = motion.skeleton
    return {
        "path": str(motion.source) if motion.source else None,
        "format": motion.format,
        "frames": motion.frame_count,
        "frame_time": motion.frame_time,
        "fps": motion.fps,
        "duration": motion.duration,
        "joint_count": len(skeleton.joints),
        "channel_count": skeleton.channel_count,
        "joints": [
            {"name": j.name, "parent": None if j.parent < 0 else skeleton.joints[j.parent].name,
             "offset": _rounded(j.offset), "channels": list(j.channels)}
            for j in skeleton.joints
        ],
        "end_sites": [
            {"parent": skeleton.joints[s.parent].name, "offset": _rounded(s.offset)} for s in skeleton.end_sites
        ],
        "warnings": list(motion.warnings),
    }


class FrameRangeError(ValueError):
    """A frame range that does not parse or selects nothing; the message follows the
    name under which the range was given (``--frames 100: selects no frame ...``)."""


def parse_frame_range(text: str, frame_count: int) -> slice:
    """``START:STOP`` (0-based, STOP exclusive, either may be empty or negative) to a slice.

    >>> parse_frame_range("10:20", 100)
    slice(10, 20, None)
    >>> parse_frame_range(":-1", 100)
    slice(0, 99, None)
    >>> parse_frame_range("100:", 100)
    Traceback (most recent call last):
    ...
    tui_mocap.motion.FrameRangeError: 100: selects no frame of the 100 frames (0-based, STOP exclusive)
    """
    if ":" not in text:
        raise FrameRangeError(f"expects START:STOP, got {text!r}")
    start_text, stop_text = text.split(":", 1)
    try:
        start = int(start_text) if start_text.strip() else 0
        stop = int(stop_text) if stop_text.strip() else frame_count
    except ValueError:
        raise FrameRangeError(f"expects whole numbers START:STOP, got {text!r}") from None
    start, stop, _ = slice(start, stop).indices(frame_count)
    if stop <= start:
        raise FrameRangeError(f"{text} selects no frame of the {frame_count} frames (0-based, STOP exclusive)")
    return slice(start, stop)
