"""A mark-up reconstructed with the user's signs, typed depths and settings: the one place
the mark-up model meets the reconstruction (which knows only arrays and a skeleton)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..annotation.markup import Markup
from ..reconstruction.from_points import Reconstruction, reconstruct, settings_options
from ..reconstruction.settings import ReconstructionSettings


def reconstruct_markup(markup: Markup, settings: ReconstructionSettings | None = None, frame_time: float = 1 / 30,
                       points: np.ndarray | None = None, image_size: tuple[int, int] | None = None,
                       frame_indices: list[int] | None = None, rows: slice = slice(None),
                       start_signs: np.ndarray | None = None, lengths: np.ndarray | None = None) -> Reconstruction:
    """Reconstruct ``markup`` (default settings when none are given); ``points`` replaces
    its own (e.g. with the camera's motion taken out); ``frame_indices`` are the source
    frames of its rows, for the side-on frame (None: row n is frame n). ``rows``: only
    these rows, as if the clip were that long (the 3D check's window); ``start_signs``
    (those rows' signs from a solve of the whole clip): the sign solve starts from them in
    one pass, the whole clip's scale given in ``settings`` and its relative ``lengths``. Tracking
    suggestions the user has not accepted are left out, as if absent.
    Raises :class:`~tui_mocap.reconstruction.ReconstructionError` or
    :class:`~tui_mocap.reconstruction.settings.SettingsError`."""
    indices = None if frame_indices is None else list(frame_indices)[rows]
    options = settings_options(settings or ReconstructionSettings(), image_size, frame_time, markup.depth_signs[rows],
                               markup.typed_depth[rows], indices)
    if start_signs is not None:
        options = dataclasses.replace(options, start_signs=np.asarray(start_signs, np.int8), second_pass=False,
                                      lengths=lengths)
    return reconstruct((markup.points if points is None else points)[rows], markup.skeleton, markup.used[rows], options)
