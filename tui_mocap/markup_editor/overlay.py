"""A frame with its skeleton painted over it, as half-block cells.

Everything is drawn at displayed-pixel resolution (two pixels per cell, stacked), so bones,
joint markers and the cursor line up with the picture exactly; zoomed in, source pixels
are shown as crisp blocks so a point can be put on the right one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from ..video.halfblock import CellImage, pack_colours
from .viewport import ImageViewport

BGR = tuple[int, int, int]

BACKGROUND: BGR = (24, 24, 24)
BONE: BGR = (230, 200, 80)
BONE_SELECTED: BGR = (40, 220, 255)
JOINT_VISIBLE: BGR = (80, 230, 80)
JOINT_OCCLUDED: BGR = (0, 150, 255)
JOINT_REVIEW: BGR = (60, 60, 255)
JOINT_SELECTED: BGR = (0, 255, 255)
CURSOR: BGR = (255, 80, 255)
# Tracking suggestions (not used until accepted) are drawn dim, so they read as proposals.
JOINT_SUGGESTED: BGR = (120, 130, 120)
BONE_SUGGESTED: BGR = (100, 90, 45)
JOINT_SELECTED_SUGGESTED: BGR = (0, 140, 140)
CARRIED: BGR = (140, 140, 140)


@dataclass(frozen=True)
class SkeletonOverlay:
    """What to draw for one frame. ``points`` are source pixels, NaN where absent."""

    points: np.ndarray  # (joints, 2)
    parents: np.ndarray  # (joints,) -1 for the root
    occluded: np.ndarray  # (joints,) bool
    review: np.ndarray  # (joints,) bool
    selected: int | None = None
    cursor: tuple[float, float] | None = None
    carried: np.ndarray | None = field(default=None)  # (joints, 2) previous frame's points, drawn faintly
    suggested: np.ndarray | None = field(default=None)  # (joints,) bool: tracking suggestions, drawn dim


def joint_colour(overlay: SkeletonOverlay, joint: int) -> BGR:
    """The colour of a joint's marker: suggestions dim whatever else holds for them.

    >>> o = SkeletonOverlay(np.zeros((2, 2)), np.array([-1, 0]), np.zeros(2, bool), np.zeros(2, bool), 0,
    ...                     suggested=np.array([False, True]))
    >>> joint_colour(o, 0) == JOINT_SELECTED, joint_colour(o, 1) == JOINT_SUGGESTED
    (True, True)
    """
    suggested = overlay.suggested is not None and bool(overlay.suggested[joint])
    if joint == overlay.selected:
        return JOINT_SELECTED_SUGGESTED if suggested else JOINT_SELECTED
    if suggested:
        return JOINT_SUGGESTED
    return JOINT_REVIEW if overlay.review[joint] else JOINT_OCCLUDED if overlay.occluded[joint] else JOINT_VISIBLE


def sample_frame(image_bgr: np.ndarray, view: ImageViewport) -> np.ndarray:
    """The displayed pixels of ``image_bgr`` (``pixel_height x pixel_width x 3``).

    Zoomed out, the image is area-averaged first so fine texture does not alias; zoomed
    in, each source pixel becomes a block (nearest neighbour)."""
    ox, oy = view.origin
    scale = view.scale
    size = (view.pixel_width, view.pixel_height)
    if image_bgr.ndim == 2:
        image_bgr = cv2.cvtColor(image_bgr, cv2.COLOR_GRAY2BGR)
    if scale < 1.0:
        small_w = max(1, round(image_bgr.shape[1] * scale))
        small_h = max(1, round(image_bgr.shape[0] * scale))
        small = cv2.resize(image_bgr[..., :3], (small_w, small_h), interpolation=cv2.INTER_AREA)
        sx, sy = small_w / image_bgr.shape[1], small_h / image_bgr.shape[0]
        matrix = np.array([[sx / scale, 0, ox * sx], [0, sy / scale, oy * sy]], np.float64)
        return cv2.warpAffine(small, matrix, size, flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=BACKGROUND)
    # Displayed pixel i covers source i/scale..(i+1)/scale; sample its middle.
    matrix = np.array([[1 / scale, 0, ox + 0.5 / scale - 0.5], [0, 1 / scale, oy + 0.5 / scale - 0.5]], np.float64)
    return cv2.warpAffine(image_bgr[..., :3], matrix, size, flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=BACKGROUND)


def _pixel(view: ImageViewport, point: np.ndarray) -> tuple[int, int] | None:
    if not np.isfinite(point).all():
        return None
    px, py = view.to_display(float(point[0]), float(point[1]))
    if not (-10_000 < px < 10_000 and -10_000 < py < 10_000):
        return None
    return int(px // 1), int(py // 1)


def _put(canvas: np.ndarray, x: int, y: int, colour: BGR) -> None:
    if 0 <= y < canvas.shape[0] and 0 <= x < canvas.shape[1]:
        canvas[y, x] = colour


def _marker(canvas: np.ndarray, x: int, y: int, colour: BGR, radius: int, hollow: bool = False) -> None:
    """A plus sign; hollow markers (occluded joints) leave the middle pixel alone."""
    for offset in range(-radius, radius + 1):
        if hollow and offset == 0:
            continue
        _put(canvas, x + offset, y, colour)
        _put(canvas, x, y + offset, colour)


def _cursor(canvas: np.ndarray, x: int, y: int) -> None:
    """Four arms with a gap, so the pixel under the cursor stays visible; it is inverted."""
    for gap in (2, 3):
        for dx, dy in ((gap, 0), (-gap, 0), (0, gap), (0, -gap)):
            _put(canvas, x + dx, y + dy, CURSOR)
    if 0 <= y < canvas.shape[0] and 0 <= x < canvas.shape[1]:
        canvas[y, x] = 255 - canvas[y, x]


def draw_overlay(canvas: np.ndarray, view: ImageViewport, overlay: SkeletonOverlay) -> np.ndarray:
    """Paint bones, joints and the cursor onto the displayed pixels ``canvas`` (in place)."""
    pixels = [_pixel(view, point) for point in overlay.points]
    if overlay.carried is not None:
        for joint, point in enumerate(overlay.carried):
            if pixels[joint] is None and (spot := _pixel(view, point)) is not None:
                _marker(canvas, *spot, CARRIED, 1, hollow=True)
    suggested = np.zeros(len(pixels), bool) if overlay.suggested is None else np.asarray(overlay.suggested, bool)
    for joint, parent in enumerate(overlay.parents.tolist()):
        if parent < 0 or pixels[joint] is None or pixels[parent] is None:
            continue
        colour = BONE_SELECTED if joint == overlay.selected else BONE_SUGGESTED if suggested[joint] | suggested[parent] else BONE
        cv2.line(canvas, pixels[parent], pixels[joint], colour, 1, lineType=cv2.LINE_8)
    for joint, spot in enumerate(pixels):
        if spot is None or joint == overlay.selected:
            continue
        _marker(canvas, *spot, joint_colour(overlay, joint), 1, hollow=bool(overlay.occluded[joint]))
    if overlay.selected is not None and overlay.selected < len(pixels) and pixels[overlay.selected] is not None:
        _marker(canvas, *pixels[overlay.selected], joint_colour(overlay, overlay.selected), 2,
                hollow=bool(overlay.occluded[overlay.selected]))
    if overlay.cursor is not None and (spot := _pixel(view, np.asarray(overlay.cursor, float))) is not None:
        _cursor(canvas, *spot)
    return canvas


def pixels_to_cells(pixels_bgr: np.ndarray) -> CellImage:
    """Stack pairs of displayed-pixel rows into half-block cells (no resampling)."""
    if pixels_bgr.shape[0] % 2:
        pixels_bgr = np.concatenate([pixels_bgr, np.zeros_like(pixels_bgr[:1])], axis=0)
    colours = pack_colours(np.ascontiguousarray(pixels_bgr))
    return CellImage((colours[0::2] << 15) | colours[1::2])


def render_markup_view(image_bgr: np.ndarray | None, view: ImageViewport, overlay: SkeletonOverlay | None) -> CellImage:
    """The cells of the mark-up picture: the frame (or a blank when it cannot be read) with
    its skeleton and the cursor.

    >>> view = ImageViewport(40, 40, 20, 10)
    >>> cells = render_markup_view(np.zeros((40, 40, 3), np.uint8), view, None)
    >>> cells.cols, cells.rows
    (20, 10)
    """
    if image_bgr is None:
        canvas = np.full((view.pixel_height, view.pixel_width, 3), BACKGROUND, np.uint8)
    else:
        canvas = np.ascontiguousarray(sample_frame(image_bgr, view))
    if overlay is not None:
        draw_overlay(canvas, view, overlay)
    return pixels_to_cells(canvas)
