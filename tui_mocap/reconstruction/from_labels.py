"""A BVH motion from another tool's 2D labels: a DeepLabCut CSV and a SKELETON.json.

It lives with the reconstruction, not with the file formats: reading the CSV is a format's
job (:mod:`tui_mocap.formats.dlc_csv`), turning its points into rotations is this one's."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..annotation.skeleton_definition import SkeletonDefinition
from ..annotation.skeleton_json import read_skeleton
from ..errors import LabelsFileError
from ..formats.dlc_csv import DEFAULT_LIKELIHOOD_THRESHOLD, Labels, read_dlc_csv
from ..motion import Motion
from .from_points import ReconstructionError, ReconstructionOptions, reconstruct

PreparePoints = Callable[[Labels, np.ndarray], tuple[np.ndarray, list[str]]]


def points_for_skeleton(labels: Labels, definition: SkeletonDefinition,
                        path: str | Path = "<labels>") -> tuple[np.ndarray, list[str]]:
    """The labels' points in the skeleton's joint order ``(frames, joints, 2)``, and
    warnings (body parts the skeleton does not use)."""
    missing = [name for name in definition.names if name not in labels.bodyparts]
    if missing:
        raise LabelsFileError(path, labels.bodyparts_line, 1,
                              f"skeleton joint{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))} "
                              f"not among the body parts ({', '.join(labels.bodyparts)})")
    unused = [part for part in labels.bodyparts if part not in definition.names]
    warnings = [f"{path}: body parts not in the skeleton, ignored: {', '.join(unused)}"] if unused else []
    columns = [labels.bodyparts.index(name) for name in definition.names]
    return labels.points[:, columns], warnings


def read_dlc_motion(path: str | Path, skeleton: str | Path | None = None,
                    likelihood_threshold: float = DEFAULT_LIKELIHOOD_THRESHOLD, fps: float = 30.0,
                    scale: float | None = None, side_on_frame: int | None = None, smoothing: int = 0,
                    prepare: PreparePoints | None = None) -> Motion:
    """Reconstruct the motion in a DeepLabCut CSV with the joints of ``skeleton``
    (``scale``, ``side_on_frame`` and ``smoothing`` as in ReconstructionOptions);
    ``prepare`` may change the points first (taking the camera's motion out) and add warnings."""
    options = ReconstructionOptions(scale=scale, side_on_frame=side_on_frame, smoothing=smoothing, frame_time=1.0 / fps)
    return reconstruct_dlc(path, skeleton, likelihood_threshold, options, prepare)[0].motion


def reconstruct_dlc(path: str | Path, skeleton: str | Path | None, likelihood_threshold: float, options,
                    prepare: PreparePoints | None = None):
    """The reconstruction of a DeepLabCut CSV with ``options`` (ReconstructionOptions), and
    its skeleton definition; ``prepare`` as for :func:`read_dlc_motion`."""
    path = Path(path)
    if skeleton is None:
        raise LabelsFileError(path, 0, 0, "2D labels need a skeleton to become motion: add --skeleton SKELETON.json")
    skeleton = Path(skeleton)
    if skeleton.suffix.lower() != ".json":
        raise LabelsFileError(skeleton, 0, 0, "a DeepLabCut CSV takes a SKELETON.json skeleton", found=skeleton.suffix)
    definition = read_skeleton(skeleton)
    labels = read_dlc_csv(path, likelihood_threshold)
    points, warnings = points_for_skeleton(labels, definition, path)
    if prepare is not None:
        points, notes = prepare(labels, points)
        warnings = warnings + notes
    side_on_frame = options.side_on_frame
    if side_on_frame is not None and not 0 <= side_on_frame < points.shape[0]:
        raise LabelsFileError(path, 0, 0, f"side-on frame {side_on_frame} is not among the {points.shape[0]} frames")
    try:
        result = reconstruct(points, definition, options=options)
    except ReconstructionError as error:
        raise LabelsFileError(path, labels.frame_lines[0] if labels.frame_lines else 4, 1, str(error)) from None
    motion = result.motion
    motion.warnings[:0] = warnings
    motion.source = path
    motion.format = "dlc-csv"
    return result, definition
