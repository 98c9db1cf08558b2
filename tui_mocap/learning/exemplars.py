"""Labelled frames as exemplars, in the body's own frame: each part's image patch from every
labelled frame (and from its mirror image, where the left and right parts trade places),
cut with the body turned so that its heading points along +x (and slightly either side of
it), at a scale where the pose spans a fixed size. A new frame, turned the same way about
where the body was found, is matched by normalised correlation, each part only over the
window of the body's frame where the labels put it."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .body_frame import body_affine, mirrored_parts, turn, warp
from .features import grey

FINE_POSE_PX = 96.0  # frames are matched scaled so that the labelled pose spans about this
PATCH_RATIOS = (0.2,)  # patch sides over the pose's size (adding 0.4 gained nothing at twice the time)
SEARCH_MARGIN = 0.2  # of the pose's size: how far past where the labels put a part it is looked for
TURNS = (-12.0, 0.0, 12.0)  # degrees: each patch is also cut with the body turned this much


def scaled(image: np.ndarray, scale: float) -> np.ndarray:
    """``image`` resized by ``scale`` (area averaging when shrinking).

    >>> scaled(np.zeros((10, 20), np.float32), 0.5).shape
    (5, 10)
    """
    if scale == 1.0:
        return image
    height, width = image.shape[:2]
    size = (max(1, round(width * scale)), max(1, round(height * scale)))
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)


def to_scaled(points: np.ndarray, scale: float) -> np.ndarray:
    """Frame pixel coordinates in the frame resized by ``scale`` (pixel centres kept).

    >>> to_scaled(np.array([1.0, 3.0]), 0.5).tolist()
    [0.25, 1.25]
    """
    return (np.asarray(points, float) + 0.5) * scale - 0.5


def from_scaled(points: np.ndarray, scale: float) -> np.ndarray:
    """The inverse of :func:`to_scaled`.

    >>> from_scaled(np.array([0.25, 1.25]), 0.5).tolist()
    [1.0, 3.0]
    """
    return (np.asarray(points, float) + 0.5) / scale - 0.5


def odd(value: float) -> int:
    """The nearest odd integer of at least 3.

    >>> odd(4.2), odd(1.0)
    (5, 3)
    """
    return max(3, int(round(value)) // 2 * 2 + 1)


@dataclass
class ExemplarSet:
    patches: list[list[np.ndarray]]  # per patch size, per part (k, side, side) float32 patches in the body's frame
    scale: float  # the fine scale over the frame's
    halves: list[int]  # half a patch's side, per patch size
    crop: tuple[int, int]  # (height, width) of the body's frame at the fine scale
    origin: np.ndarray  # (2,) where the body's centre lies in that crop
    windows: np.ndarray  # (parts, 4) x0, y0, x1, y1: the crop pixels a part's centre is looked for in


def body_offsets(points: np.ndarray, centres: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """``(frames, parts, 2)`` labels as offsets from each frame's body centre in its frame.

    >>> body_offsets(np.array([[[1.0, 3.0]]]), np.array([[1.0, 1.0]]), np.array([np.pi / 2])).round(6).tolist()
    [[[2.0, 0.0]]]
    """
    rotations = np.stack([turn(-float(angle)) for angle in angles])
    return np.einsum("fij,fpj->fpi", rotations, points - centres[:, None])


def search_windows(offsets: np.ndarray, scale: float, margin: float, half: int) -> tuple[np.ndarray, tuple[int, int], np.ndarray]:
    """Each part's search window (x0, y0, x1, y1) in a crop of the body's frame that holds
    every window with room for a patch about its pixels, the crop's (height, width) and where
    the body's centre lies in it; ``offsets`` are the labels' and their mirror images',
    ``(frames, parts, 2)`` px, ``margin`` px past them.

    >>> w, crop, origin = search_windows(np.array([[[-10.0, 0.0], [10.0, 0.0]]]), 1.0, 2.0, 1)
    >>> w.tolist(), crop, origin.tolist()
    ([[1, 1, 6, 6], [21, 1, 26, 6]], (7, 27), [13.0, 3.0])
    """
    low = np.nanmin(offsets, axis=0) * scale - margin * scale  # (parts, 2)
    high = np.nanmax(offsets, axis=0) * scale + margin * scale
    corner = np.floor(low.min(axis=0)) - half
    origin = -corner
    windows = np.concatenate([np.floor(low + origin), np.ceil(high + origin) + 1], axis=1).astype(np.int64)
    far = windows[:, 2:].max(axis=0) + half
    return windows, (int(far[1]), int(far[0])), origin.astype(float)


def build_exemplars(images: list[np.ndarray], points: np.ndarray, partners: np.ndarray, size: float,
                    centres: np.ndarray, angles: np.ndarray) -> ExemplarSet:
    """Every labelled point's patch in its body's frame (turned by each of :data:`TURNS`), and
    its mirror image's, in which a left part's patch is its right partner's reflected."""
    scale = min(1.0, FINE_POSE_PX / size)
    halves = [odd(ratio * size * scale) // 2 for ratio in PATCH_RATIOS]
    offsets = body_offsets(points, centres, angles)
    mirrored = mirrored_parts(offsets, partners)
    windows, crop, origin = search_windows(np.concatenate([offsets, mirrored]), scale, SEARCH_MARGIN * size,
                                           max(halves))
    patches: list[list[list[np.ndarray]]] = [[[] for _ in range(points.shape[1])] for _ in halves]
    for image, centre, angle, plain, mirror in zip(images, centres, angles, offsets, mirrored):
        fine = scaled(grey(image), scale)
        at = to_scaled(centre, scale)
        for flipped, labels in ((False, plain), (True, mirror)):
            for degrees in TURNS:
                heading = np.radians(degrees)
                for part, offset in enumerate(labels):
                    if not np.isfinite(offset).all():
                        continue
                    for half, sized in zip(halves, patches):
                        placed = np.array([half, half], float) - turn(heading) @ (offset * scale)
                        matrix = body_affine(at, float(angle), 1.0, placed, flipped, heading)
                        sized[part].append(warp(fine, matrix, (2 * half + 1, 2 * half + 1)))
    stacked = [[np.stack(found).astype(np.float32) if found else np.zeros((0, 2 * half + 1, 2 * half + 1), np.float32)
                for found in sized] for half, sized in zip(halves, patches)]
    return ExemplarSet(stacked, scale, halves, crop, origin, windows)


def body_crop(exemplars: ExemplarSet, fine: np.ndarray, centre: np.ndarray, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """The fine frame turned into the body's frame about ``centre`` (frame pixels) and
    ``angle``, and the affine that did it (fine pixels to crop pixels)."""
    matrix = body_affine(to_scaled(centre, exemplars.scale), angle, 1.0, exemplars.origin)
    return warp(fine, matrix, exemplars.crop), matrix


def part_scores(exemplars: ExemplarSet, crop: np.ndarray, part: int) -> np.ndarray:
    """The best normalised correlation of any of ``part``'s patches centred on each pixel of
    its search window (rows and columns from the window's corner), averaged over the patch
    sizes."""
    x0, y0, x1, y1 = (int(v) for v in exemplars.windows[part])
    total = np.zeros((y1 - y0, x1 - x0), np.float32)
    for half, sized in zip(exemplars.halves, exemplars.patches):
        region = np.ascontiguousarray(crop[y0 - half:y1 + half, x0 - half:x1 + half])
        best = np.full((y1 - y0, x1 - x0), -1.0, np.float32)
        for patch in sized[part]:
            np.maximum(best, cv2.matchTemplate(region, patch, cv2.TM_CCOEFF_NORMED), out=best)
        total += np.nan_to_num(best, nan=-1.0)
    return total / len(exemplars.halves)
