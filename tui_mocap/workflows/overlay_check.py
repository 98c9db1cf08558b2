"""A project's reconstruction checked against its footage: where each reconstructed joint
lands in each grabbed frame, how far from its mark, and the pictures that show it.

The command line's ``render PROJECT --overlay``, ``convert --report``'s worst frames and the
mark-up's overlay view all read an :class:`OverlayCheck`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..reconstruction.camera_model import CameraModel, project
from ..render.overlay import (caption, draw_reprojection, draw_turned, frame_summary, joint_errors, panel_mapping,
                              side_by_side, worst_frames)
from ..stabilize.apply import stabilize_points
from .project_bvh import ProjectReconstruction

WORST_FRAMES_LISTED = 5


def image_points(positions: np.ndarray, camera: CameraModel, origin: np.ndarray) -> np.ndarray:
    """Reconstructed ``positions (..., 3)`` back in the image the marks were in ``(..., 2)``.

    Orthographic reconstructions are in pixels about ``origin`` (X right, Y up); pinhole
    ones are camera coordinates projected through the lens.

    >>> image_points(np.array([[2.0, 20.0, 5.0]]), CameraModel(), np.array([10.0, 50.0])).tolist()
    [[12.0, 30.0]]
    """
    positions = np.asarray(positions, np.float64)
    if camera.is_pinhole:
        return project(camera, positions)
    return np.stack([origin[0] + positions[..., 0], origin[1] - positions[..., 1]], axis=-1)


def into_filmed(points: np.ndarray, transforms: np.ndarray | None) -> np.ndarray:
    """Points ``(frames, joints, 2)`` of the steadied image back in each filmed frame, undoing
    the stabiliser's per-frame ``transforms (frames, 3, 3)`` (None: the camera stood still).

    >>> shift = np.array([[[1.0, 0, 5], [0, 1, 0], [0, 0, 1]]])
    >>> into_filmed(np.array([[[6.0, 2.0]]]), shift).tolist()
    [[[1.0, 2.0]]]
    """
    if transforms is None:
        return np.asarray(points, np.float64)
    return stabilize_points(points, np.linalg.inv(np.asarray(transforms, np.float64)))


@dataclass(frozen=True)
class OverlayCheck:
    """Per grabbed frame (rows): the marks and the reconstruction in the filmed image."""

    marked: np.ndarray  # (frames, joints, 2) the user's marks, NaN where absent
    reprojected: np.ndarray  # (frames, joints, 2) the reconstruction projected back into each filmed frame
    errors: np.ndarray  # (frames, joints) pixels between the two, NaN where unmarked
    positions: np.ndarray  # (frames, joints, 3) the reconstruction (X right, Y up, Z towards the camera)
    parents: np.ndarray
    names: list[str]
    source_frames: list[int]  # each row's frame number in the source

    @property
    def frame_count(self) -> int:
        return int(self.marked.shape[0])

    def worst(self, count: int = WORST_FRAMES_LISTED) -> list[dict]:
        """The frames whose marks the reconstruction misses most, worst first (the report's entries)."""
        summary = frame_summary(self.errors)
        entries = []
        for row in worst_frames(self.errors, count):
            joint = int(np.nanargmax(self.errors[row]))
            entries.append({"frame": self.source_frames[row], "row": row, "mean_error_pixels": round(float(summary[row, 0]), 3),
                            "max_error_pixels": round(float(summary[row, 1]), 3), "worst_joint": self.names[joint]})
        return entries


def overlay_check(outcome: ProjectReconstruction) -> OverlayCheck:
    """The check of a reconstructed project, its rows named by the grabbed frames' numbers."""
    result = outcome.result
    steadied = image_points(result.positions, result.camera, result.origin)
    transforms = outcome.steady.transforms if outcome.steady.applied else None
    reprojected = into_filmed(steadied, transforms)
    # What the reconstruction used: a suggestion (tracked below its threshold, or pre-labelled)
    # is left out of it, so its distance is no error of the result.
    marked = np.where(outcome.markup.used[..., None], outcome.markup.points, np.nan)
    definition = outcome.markup.skeleton
    return OverlayCheck(marked, reprojected, joint_errors(reprojected, marked), np.asarray(result.positions, np.float64),
                        np.asarray(definition.parents), list(definition.names), list(outcome.source_frames))


def worst_frames_report(outcome: ProjectReconstruction) -> list[dict]:
    """``convert --report``'s list of the frames with the largest reprojection error."""
    return overlay_check(outcome).worst()


class OverlayPictures:
    """The overlay picture of any row: the frame with marks and reprojection, and the turned view."""

    def __init__(self, check: OverlayCheck, panel_width: int | None = None) -> None:
        self.check = check
        self.panel_width = panel_width
        self._mapping: dict[tuple[int, int], tuple[float, np.ndarray]] = {}

    def picture(self, row: int, image: np.ndarray) -> np.ndarray:
        """Row ``row`` drawn over ``image`` (RGB, the grabbed frame), its turned view beside it."""
        check = self.check
        left = draw_reprojection(image, check.marked[row], check.reprojected[row], check.errors[row], check.parents)
        height = image.shape[0]
        size = (self.panel_width or height, height)
        if size not in self._mapping:  # one mapping for the clip, so the view does not jump
            self._mapping[size] = panel_mapping(check.positions, size)
        right = draw_turned(check.positions[row], check.errors[row], check.parents, size, self._mapping[size])
        mean, largest = frame_summary(check.errors[row:row + 1])[0]
        text = f"frame {check.source_frames[row]}" + (f"  mean {mean:.1f} px  max {largest:.1f} px" if np.isfinite(mean) else "  no marks")
        return side_by_side(caption(left, text), right)


def read_rgb(path: Path) -> np.ndarray | None:
    """A grabbed frame's picture as RGB, or None when the file cannot be read."""
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    return None if image is None else cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def overlay_pictures(check: OverlayCheck, frame_files: list[Path], rows: range) -> Iterator[np.ndarray]:
    """The overlay pictures of ``rows``; a frame whose file is missing is drawn on black."""
    pictures = OverlayPictures(check)
    blank = None
    for row in rows:
        image = read_rgb(frame_files[row])
        if image is None:
            if blank is None:
                first = next((image for image in map(read_rgb, frame_files) if image is not None), None)
                blank = np.zeros_like(first) if first is not None else np.zeros((360, 640, 3), np.uint8)
            image = blank
        yield pictures.picture(row, image)
