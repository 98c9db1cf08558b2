"""The reconstruction drawn over the footage it came from: the marks, the 3D skeleton
projected back through the camera, each joint coloured by how far it lands from its mark,
and beside it the same pose from a turned view.

Pure numpy and OpenCV drawing on RGB ``uint8`` images; :mod:`tui_mocap.workflows.overlay_check`
projects a project's reconstruction back into its frames, the command line writes the pictures and the
mark-up shows one frame at a time.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

# Reprojection errors up to GOOD_PIXELS are green (human labelling varies by ~2-3 px),
# BAD_PIXELS and beyond red, yellow in between.
GOOD_PIXELS, BAD_PIXELS = 2.0, 10.0
MARK_COLOUR = (255, 255, 255)
BONE_COLOUR = (90, 200, 255)
UNMARKED_COLOUR = (150, 150, 150)
PANEL_BACKGROUND = (24, 26, 32)
TURN_DEGREES = 90.0  # the turned view looks at the subject from its side


def joint_errors(reprojected: np.ndarray, marked: np.ndarray) -> np.ndarray:
    """Pixels between each reprojected joint and its mark ``(frames, joints)``; NaN where unmarked.

    >>> joint_errors(np.array([[[3.0, 4.0], [0, 0]]]), np.array([[[0.0, 0.0], [np.nan, np.nan]]])).tolist()
    [[5.0, nan]]
    """
    return np.linalg.norm(np.asarray(reprojected, np.float64) - np.asarray(marked, np.float64), axis=-1)


def error_colours(errors: np.ndarray) -> np.ndarray:
    """RGB ``uint8 (..., 3)``: green at :data:`GOOD_PIXELS` or less, yellow half way, red from
    :data:`BAD_PIXELS`; grey where the joint has no mark (NaN).

    >>> error_colours(np.array([0.0, 6.0, 50.0, np.nan])).tolist()
    [[0, 220, 0], [255, 220, 0], [255, 0, 0], [150, 150, 150]]
    """
    errors = np.asarray(errors, np.float64)
    t = np.clip((np.nan_to_num(errors, nan=0.0) - GOOD_PIXELS) / (BAD_PIXELS - GOOD_PIXELS), 0.0, 1.0)
    red = np.clip(2.0 * t, 0.0, 1.0) * 255.0
    green = np.clip(2.0 - 2.0 * t, 0.0, 1.0) * 220.0
    colours = np.stack([red, green, np.zeros_like(t)], axis=-1).round().astype(np.uint8)
    colours[np.isnan(errors)] = UNMARKED_COLOUR
    return colours


def frame_summary(errors: np.ndarray) -> np.ndarray:
    """Per frame ``(frames, 2)``: mean and largest error over its marked joints (NaN: none marked).

    >>> frame_summary(np.array([[1.0, 3.0], [np.nan, np.nan]])).tolist()
    [[2.0, 3.0], [nan, nan]]
    """
    errors = np.asarray(errors, np.float64)
    marked = np.isfinite(errors)
    count = marked.sum(axis=1)
    total = np.where(marked, errors, 0.0).sum(axis=1)
    largest = np.where(marked, errors, -np.inf).max(axis=1, initial=-np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return np.stack([mean, np.where(count > 0, largest, np.nan)], axis=-1)


def worst_frames(errors: np.ndarray, count: int = 5) -> list[int]:
    """Rows of the ``count`` frames with the largest mean error, worst first (unmarked frames never).

    >>> worst_frames(np.array([[1.0], [9.0], [np.nan], [4.0]]), 2)
    [1, 3]
    """
    mean = frame_summary(errors)[:, 0]
    rows = np.flatnonzero(np.isfinite(mean))
    return rows[np.argsort(-mean[rows], kind="stable")][:count].tolist()


def _line_width(image: np.ndarray) -> int:
    return max(1, round(min(image.shape[:2]) / 240))


def _pixel(point: np.ndarray) -> tuple[int, int]:
    return int(round(float(point[0]))), int(round(float(point[1])))


def draw_reprojection(image: np.ndarray, marked: np.ndarray, reprojected: np.ndarray, errors: np.ndarray,
                      parents: np.ndarray) -> np.ndarray:
    """A copy of ``image`` (RGB) with the marks as rings, the reprojected skeleton's bones and
    its joints filled in their error's colour, and a line from each mark to its joint."""
    picture = np.ascontiguousarray(image).copy()
    width = _line_width(picture)
    radius = 2 * width + 1
    colours = error_colours(errors)
    drawable = np.isfinite(reprojected).all(axis=-1)
    for joint, parent in enumerate(np.asarray(parents).tolist()):
        if parent >= 0 and drawable[joint] and drawable[parent]:
            cv2.line(picture, _pixel(reprojected[parent]), _pixel(reprojected[joint]), BONE_COLOUR, width, cv2.LINE_AA)
    has_mark = np.isfinite(marked).all(axis=-1)
    for joint in np.flatnonzero(has_mark & drawable).tolist():
        cv2.line(picture, _pixel(marked[joint]), _pixel(reprojected[joint]), tuple(int(c) for c in colours[joint]), 1, cv2.LINE_AA)
    for joint in np.flatnonzero(has_mark).tolist():
        cv2.circle(picture, _pixel(marked[joint]), radius + width, MARK_COLOUR, width, cv2.LINE_AA)
    for joint in np.flatnonzero(drawable).tolist():
        cv2.circle(picture, _pixel(reprojected[joint]), radius, tuple(int(c) for c in colours[joint]), -1, cv2.LINE_AA)
    return picture


def turned(positions: np.ndarray, degrees: float = TURN_DEGREES) -> np.ndarray:
    """``positions (..., 3)`` (X right, Y up, Z towards the camera) turned about the vertical
    axis, so that the old depth runs across: what a second camera beside the subject sees.

    >>> turned(np.array([1.0, 2.0, 3.0]), 90.0).round(9).tolist()
    [-3.0, 2.0, 1.0]
    """
    angle = math.radians(degrees)
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = positions[..., 0], positions[..., 1], positions[..., 2]
    return np.stack([c * x - s * z, y, s * x + c * z], axis=-1)


def panel_mapping(positions: np.ndarray, size: tuple[int, int], margin: float = 0.08) -> tuple[float, np.ndarray]:
    """Pixels per unit and the panel point of X = Y = 0 that fit the turned ``positions
    (frames, joints, 3)`` of the whole clip into a ``size`` (width, height) panel: one mapping
    for every frame, so the pose moves but the view does not jump.

    >>> scale, centre = panel_mapping(np.array([[[0.0, 0, 0], [0, 10, 0]]]), (100, 100))
    >>> round(scale, 3), centre.round(3).tolist()
    (8.4, [50.0, 92.0])
    """
    flat = turned(np.asarray(positions, np.float64)).reshape(-1, 3)[:, :2]
    flat = flat[np.isfinite(flat).all(axis=1)]
    width, height = size
    if flat.size == 0:
        return 1.0, np.array([width / 2.0, height / 2.0])
    low, high = flat.min(axis=0), flat.max(axis=0)
    span = np.maximum(high - low, 1e-9)
    scale = float(min(width * (1 - 2 * margin) / span[0], height * (1 - 2 * margin) / span[1]))
    middle = (low + high) / 2.0
    return scale, np.array([width / 2.0 - scale * middle[0], height / 2.0 + scale * middle[1]])


def draw_turned(positions: np.ndarray, errors: np.ndarray, parents: np.ndarray, size: tuple[int, int],
                mapping: tuple[float, np.ndarray]) -> np.ndarray:
    """One frame's pose ``(joints, 3)`` from the turned view on a dark ``size`` panel (RGB)."""
    width, height = size
    panel = np.empty((height, width, 3), np.uint8)
    panel[:] = PANEL_BACKGROUND
    scale, centre = mapping
    flat = turned(np.asarray(positions, np.float64))
    points = np.stack([centre[0] + scale * flat[:, 0], centre[1] - scale * flat[:, 1]], axis=-1)
    line = _line_width(panel)
    colours = error_colours(errors)
    drawable = np.isfinite(points).all(axis=-1)
    for joint, parent in enumerate(np.asarray(parents).tolist()):
        if parent >= 0 and drawable[joint] and drawable[parent]:
            cv2.line(panel, _pixel(points[parent]), _pixel(points[joint]), BONE_COLOUR, line, cv2.LINE_AA)
    for joint in np.flatnonzero(drawable).tolist():
        cv2.circle(panel, _pixel(points[joint]), 2 * line + 1, tuple(int(c) for c in colours[joint]), -1, cv2.LINE_AA)
    return caption(panel, f"turned {TURN_DEGREES:g} deg")


def caption(image: np.ndarray, text: str) -> np.ndarray:
    """``image`` with ``text`` on a dark strip along its top edge (in place; returned)."""
    line = _line_width(image)
    font = 0.4 * line
    (_, text_height), baseline = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, font, 1)
    strip = text_height + baseline + 6
    image[:strip] = (image[:strip].astype(np.uint16) * 2 // 5).astype(np.uint8)
    cv2.putText(image, text, (4, strip - baseline - 3), cv2.FONT_HERSHEY_SIMPLEX, font, (240, 240, 240), 1, cv2.LINE_AA)
    return image


def side_by_side(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Two RGB pictures of the same height as one.

    >>> side_by_side(np.zeros((2, 3, 3), np.uint8), np.ones((2, 1, 3), np.uint8)).shape
    (2, 4, 3)
    """
    return np.concatenate([left, right], axis=1)


def contact_sheet(pictures: list[np.ndarray], tile_width: int = 480, columns: int = 3) -> np.ndarray:
    """``pictures`` (RGB) scaled to ``tile_width`` and laid out in rows of ``columns``.

    >>> contact_sheet([np.zeros((10, 20, 3), np.uint8)] * 4, tile_width=10, columns=3).shape
    (10, 30, 3)
    """
    if not pictures:
        raise ValueError("a contact sheet needs at least one picture")
    tiles = [cv2.resize(p, (tile_width, max(1, round(p.shape[0] * tile_width / p.shape[1]))), interpolation=cv2.INTER_AREA)
             for p in pictures]
    tile_height = max(tile.shape[0] for tile in tiles)
    rows = math.ceil(len(tiles) / columns)
    sheet = np.zeros((rows * tile_height, min(columns, len(tiles)) * tile_width, 3), np.uint8)
    for number, tile in enumerate(tiles):
        row, column = divmod(number, columns)
        sheet[row * tile_height: row * tile_height + tile.shape[0], column * tile_width: (column + 1) * tile_width] = tile
    return sheet
