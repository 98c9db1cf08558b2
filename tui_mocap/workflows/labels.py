"""2D labels (a DeepLabCut CSV) and a skeleton to a BVH motion, with the camera's motion
taken out first when the video they came from is given."""

from __future__ import annotations

from pathlib import Path

from ..annotation.skeleton_definition import SkeletonDefinition
from ..reconstruction.from_labels import reconstruct_dlc
from ..reconstruction.from_points import Reconstruction, settings_options
from ..reconstruction.settings import ReconstructionSettings
from ..stabilize.camera_motion import Progress
from ..stabilize.labels import label_stabilizer
from ..stabilize.project_link import camera_tracking_settings


def reconstruct_labels(labels: str | Path, skeleton: str | Path, settings: ReconstructionSettings, fps: float,
                       likelihood_threshold: float, image_size: tuple[int, int] | None = None,
                       video: str | Path | None = None,
                       progress: Progress | None = None) -> tuple[Reconstruction, SkeletonDefinition]:
    """The labels reconstructed with ``settings`` (``side_on_frame`` is a row of the
    labels); with ``video``, the camera's motion is taken out first, followed with the
    model the settings' camera calls for (rotation for a pinhole). Raises the readers'
    errors and :class:`~tui_mocap.reconstruction.settings.SettingsError` (a pinhole
    camera without ``image_size``)."""
    options = settings_options(settings, image_size, 1.0 / fps)
    prepare = None
    if video is not None:
        tracking = camera_tracking_settings(settings.camera, settings.fov_degrees)
        prepare = label_stabilizer(labels, video, tracking, progress)
    return reconstruct_dlc(labels, skeleton, likelihood_threshold, options, prepare)
