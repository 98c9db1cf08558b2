"""2D joint points of a clip to 3D positions and a BVH motion: the entry points, over the
stages of :mod:`.pipeline`.

Axes: image x is +X, image up is +Y, towards the camera is +Z. Units are source-image
pixels; ``origin`` is the image point that became X = 0, Y = 0 (the root's column in the
rest frame, and the lowest point of the clip, so the ground is near Y = 0).
"""

from __future__ import annotations

import numpy as np

from ..annotation.markup import Markup
from ..annotation.skeleton_definition import SkeletonDefinition
from . import pipeline
from .options import NEAR_PLANE_FRACTION, Reconstruction, ReconstructionError, ReconstructionOptions
from .points2d import image_to_world, world_to_image

__all__ = ["NEAR_PLANE_FRACTION", "Reconstruction", "ReconstructionError", "ReconstructionOptions", "image_to_world",
           "markup_options", "reconstruct", "reconstruct_markup", "settings_options", "world_to_image"]


def reconstruct(points: np.ndarray, definition: SkeletonDefinition, present: np.ndarray | None = None,
                options: ReconstructionOptions | None = None) -> Reconstruction:
    """Reconstruct ``points (frames, joints, 2)`` (image pixels, NaN or ``~present`` where
    absent) for the joints of ``definition``."""
    return pipeline.run(points, definition, present, options or ReconstructionOptions())


def markup_options(markup: Markup, frame_time: float = 1 / 30, image_size: tuple[int, int] | None = None) -> ReconstructionOptions:
    """The reconstruction settings the user made in the mark-up (a pinhole camera needs
    ``image_size``; without it the camera is taken as orthographic)."""
    from .settings import ORTHOGRAPHIC, markup_settings

    settings = markup_settings(markup)
    if image_size is None and settings.camera != ORTHOGRAPHIC:
        settings = settings.with_overrides(camera=ORTHOGRAPHIC)
    return settings_options(settings, image_size, frame_time, markup.depth_signs, markup.typed_depth)


def settings_options(settings, image_size: tuple[int, int] | None = None, frame_time: float = 1 / 30,
                     signs: np.ndarray | None = None, typed_depth: np.ndarray | None = None) -> ReconstructionOptions:
    """Options for :class:`~.settings.ReconstructionSettings` (what a user set) and the clip."""
    return ReconstructionOptions(scale=settings.scale, side_on_frame=settings.side_on_frame, smoothing=settings.smoothing,
                                 signs=signs, typed_depth=typed_depth, frame_time=frame_time, depth=settings.depth,
                                 camera=settings.camera_model(image_size), elevation_degrees=settings.elevation_degrees,
                                 refine=settings.refine)


def reconstruct_markup(markup: Markup, frame_time: float = 1 / 30, points: np.ndarray | None = None,
                       image_size: tuple[int, int] | None = None) -> Reconstruction:
    """Reconstruct a mark-up with the user's signs, typed depths and settings; ``points``
    replaces the mark-up's own (e.g. with the camera's motion taken out). Tracking
    suggestions the user has not accepted are left out, as if absent."""
    return reconstruct(markup.points if points is None else points, markup.skeleton, markup.used,
                       markup_options(markup, frame_time, image_size))
