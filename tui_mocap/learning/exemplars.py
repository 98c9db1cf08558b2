"""Labelled frames as exemplars: each part's image patches from every labelled frame (and
from its mirror image, where the left and right parts trade places) are matched over a
new frame by normalised correlation, at a scale where the pose spans a fixed size; the
best match per pixel is the part's score map."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .features import grey

FINE_POSE_PX = 64.0  # frames are matched scaled so that the labelled pose spans about this
PATCH_RATIOS = (0.2,)  # patch sides over the pose's size (a second, larger one gained 2% PCK@10 at twice the time)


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


def odd(value: float) -> int:
    """The nearest odd integer of at least 3.

    >>> odd(4.2), odd(1.0)
    (5, 3)
    """
    return max(3, int(round(value)) // 2 * 2 + 1)


def window(image: np.ndarray, x0: int, y0: int, side: int) -> np.ndarray:
    """A ``side`` square of ``image`` from (x0, y0), its edge pixels repeated past the border.

    >>> window(np.arange(4, dtype=np.float32).reshape(2, 2), -1, 0, 3).tolist()
    [[0.0, 0.0, 1.0], [2.0, 2.0, 3.0], [2.0, 2.0, 3.0]]
    """
    height, width = image.shape
    ys = np.clip(np.arange(y0, y0 + side), 0, height - 1)
    xs = np.clip(np.arange(x0, x0 + side), 0, width - 1)
    return np.ascontiguousarray(image[np.ix_(ys, xs)])


@dataclass
class ExemplarSet:
    patches: list[list[list[np.ndarray]]]  # per patch size, per part, its patches (float32, fine scale)
    scale: float  # the fine scale over the frame's
    halves: list[int]  # half a patch's side, per patch size


def build_exemplars(images: list[np.ndarray], points: np.ndarray, partners: np.ndarray, size: float,
                    mirror: bool = True) -> ExemplarSet:
    """Every labelled point's patch, and (with ``mirror``) the mirror image's, in which a
    left part's patch is its right partner's flipped."""
    scale = min(1.0, FINE_POSE_PX / size)
    halves = [odd(ratio * size * scale) // 2 for ratio in PATCH_RATIOS]
    patches: list[list[list[np.ndarray]]] = [[[] for _ in range(points.shape[1])] for _ in halves]
    for image, labels in zip(images, points):
        fine = scaled(grey(image), scale)
        for part, point in enumerate(labels * scale):
            if not np.isfinite(point).all():
                continue
            x, y = int(round(point[0])), int(round(point[1]))
            for half, sized in zip(halves, patches):
                patch = window(fine, x - half, y - half, 2 * half + 1)
                sized[part].append(patch)
                if mirror:
                    sized[int(partners[part])].append(np.ascontiguousarray(patch[:, ::-1]))
    return ExemplarSet(patches, scale, halves)


def score_maps(exemplars: ExemplarSet, image: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """The frame at the fine scale and each part's score map: the best normalised
    correlation of any of its patches centred on each pixel, averaged over the patch
    sizes. The frame's edge pixels are
    repeated outwards, as for the patches, so that a part at the very edge is found too."""
    fine = scaled(grey(image), exemplars.scale)
    maps = [np.zeros(fine.shape, np.float32) for _ in exemplars.patches[0]]
    for half, sized in zip(exemplars.halves, exemplars.patches):
        padded = cv2.copyMakeBorder(fine, half, half, half, half, cv2.BORDER_REPLICATE)
        for part_map, patches in zip(maps, sized):
            best = np.full(fine.shape, -1.0, np.float32)
            for patch in patches:
                np.maximum(best, cv2.matchTemplate(padded, patch, cv2.TM_CCOEFF_NORMED), out=best)
            part_map += np.nan_to_num(best, nan=-1.0) / len(exemplars.halves)
    return fine, maps
