"""2D joint points of a clip to 3D positions and a BVH motion: the entry points, over the
stages of :mod:`.pipeline`.

Axes: image x is +X, image up is +Y, towards the camera is +Z. Units are source-image
pixels; ``origin`` is the image point that became X = 0, Y = 0 (the root's column in the
rest frame, and the lowest point of the clip, so the ground is near Y = 0).
"""

from __future__ import annotations

import numpy as np

from ..annotation.skeleton_definition import SkeletonDefinition
from . import pipeline
from .options import NEAR_PLANE_FRACTION, Reconstruction, ReconstructionError, ReconstructionOptions
from .points2d import image_to_world, world_to_image
from .settings import ReconstructionSettings, side_on_row

__all__ = ["NEAR_PLANE_FRACTION", "Reconstruction", "ReconstructionError", "ReconstructionOptions", "image_to_world",
           "reconstruct", "settings_options", "world_to_image"]


def reconstruct(points: np.ndarray, definition: SkeletonDefinition, present: np.ndarray | None = None,
                options: ReconstructionOptions | None = None) -> Reconstruction:
    """Reconstruct ``points (frames, joints, 2)`` (image pixels, NaN or ``~present`` where
    absent) for the joints of ``definition``."""
    return pipeline.run(points, definition, present, options or ReconstructionOptions())


def settings_options(settings: ReconstructionSettings, image_size: tuple[int, int] | None = None, frame_time: float = 1 / 30,
                     signs: np.ndarray | None = None, typed_depth: np.ndarray | None = None,
                     frame_indices: list[int] | None = None) -> ReconstructionOptions:
    """Options for what a user set (:class:`~.settings.ReconstructionSettings`) and the clip;
    ``frame_indices`` are the source frames of the points' rows (None: row n is frame n),
    for the side-on frame. A pinhole camera needs ``image_size``."""
    return ReconstructionOptions(scale=settings.scale, side_on_frame=side_on_row(settings.side_on_frame, frame_indices),
                                 smoothing=settings.smoothing, signs=signs, typed_depth=typed_depth, frame_time=frame_time,
                                 depth=settings.depth, camera=settings.camera_model(image_size),
                                 elevation_degrees=settings.elevation_degrees, refine=settings.refine)
