"""Camera motion of a range of a frame source, decoded sequentially through every frame."""

from __future__ import annotations

from ..video.source import FrameSource
from .camera_motion import CameraMotion, CameraMotionError, Progress, TrackingSettings, estimate_camera_motion
from .subject_mask import SubjectMask


def source_camera_motion(source: FrameSource, start: int, stop: int, subject: SubjectMask | None = None,
                         settings: TrackingSettings | None = None, progress: Progress | None = None) -> CameraMotion:
    """The camera motion of source frames ``start .. stop - 1``, the first one the reference."""
    info = source.info
    if not 0 <= start < stop <= info.frame_count:
        raise CameraMotionError(f"frames {start + 1}-{stop} are not all in the source's {info.frame_count} frames")
    frames = (image for _, image in source.frames(start, stop))
    return estimate_camera_motion(frames, stop - start, (info.width, info.height), subject, settings, start, progress)
