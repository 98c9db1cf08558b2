"""Taking the camera's motion out of another tool's 2D labels, given the video they came from.

Each CSV row's index is its frame number in the video (DeepLabCut's analysis files number
their rows; an image name ending in a number, such as ``img0123.png``, counts too), so the
camera motion is computed over every frame from the first row's to the last row's.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import LabelsFileError, MotionFileError
from ..formats.dlc_csv import Labels, row_frame_numbers
from .apply import stabilize_points, transforms_for_frames
from .camera_motion import CameraMotionError, Progress, TrackingSettings
from .subject_mask import subject_mask_from_points


# The labels' points (rows, joints, 2) in the first row's frame, and notes: the ``prepare``
# step of tui_mocap.reconstruction.from_labels (the same shape, named here so stabilisation
# needs nothing of the reconstruction).
PreparePoints = Callable[[Labels, np.ndarray], tuple[np.ndarray, list[str]]]


def label_stabilizer(labels_path: str | Path, video: str | Path, settings: TrackingSettings | None = None,
                     progress: Progress | None = None) -> PreparePoints:
    """A ``prepare`` step for :func:`..reconstruction.from_labels.read_dlc_motion` mapping each row's
    points into the first row's frame."""
    from ..video.source import open_source
    from .source import source_camera_motion

    labels_path, video = Path(labels_path), Path(video)

    def prepare(labels: Labels, points: np.ndarray) -> tuple[np.ndarray, list[str]]:
        frames = row_frame_numbers(labels, labels_path)
        if frames.size == 0:
            return points, []
        with open_source(video) as source:
            count = source.info.frame_count
            if frames[-1] >= count:
                row = int(np.searchsorted(frames, count))
                raise LabelsFileError(labels_path, labels.frame_lines[row] if row < len(labels.frame_lines) else 0, 1,
                                      f"the row is frame {frames[row]} (0-based) but {video} has {count} frames "
                                      f"(0-{count - 1}); are these labels from this video?", found=labels.index[row])
            mask = subject_mask_from_points(frames, labels.points)
            try:
                motion = source_camera_motion(source, int(frames[0]), int(frames[-1]) + 1, mask, settings, progress)
                transforms = transforms_for_frames(motion, frames)
            except CameraMotionError as error:
                raise MotionFileError(video, 0, 0, f"cannot take the camera's motion out: {error.message}") from None
        notes = [f"camera motion taken out over frames {frames[0]}-{frames[-1]} of {video.name} ({motion.model})"]
        return stabilize_points(points, transforms), notes + motion.notes

    return prepare
