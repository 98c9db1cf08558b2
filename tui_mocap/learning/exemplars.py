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
PATCH_RATIO = 0.2  # a patch's side over the pose's size, unless the labels choose one per part
SEARCH_MARGIN = 0.2  # of the pose's size: how far past where the labels put a part it is looked for
REDUNDANT_CORRELATION = 0.97  # a patch this like one already kept adds nothing but time
CONFUSER_WEIGHT = 1.0  # how much a confuser's better correlation takes off a part's score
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
    patches: list[np.ndarray]  # per part, (k, side, side) float32 patches in the body's frame, fine scale
    scale: float  # the fine scale over the frame's
    halves: np.ndarray  # (parts,) half a patch's side, per part
    crop: tuple[int, int]  # (height, width) of the body's frame at the fine scale
    origin: np.ndarray  # (2,) where the body's centre lies in that crop
    windows: np.ndarray  # (parts, 4) x0, y0, x1, y1: the crop pixels a part's centre is looked for in
    confusers: list[np.ndarray] | None = None  # per part, (k, side, side) patches like it where it was not


@dataclass(frozen=True)
class BodyFrames:
    """The labelled frames at the fine scale with their bodies' poses, ready for cutting patches."""
    fines: list[np.ndarray]  # grey frames at the fine scale
    centres: np.ndarray  # (frames, 2) body centres in fine pixels
    angles: np.ndarray  # (frames,)
    offsets: np.ndarray  # (frames, parts, 2) labels from the centre in the body's frame, fine pixels
    mirrored: np.ndarray  # the same for the mirror images
    scale: float


def body_frames(images: list[np.ndarray], points: np.ndarray, partners: np.ndarray, size: float,
                centres: np.ndarray, angles: np.ndarray) -> BodyFrames:
    scale = min(1.0, FINE_POSE_PX / size)
    offsets = body_offsets(points, centres, angles) * scale
    return BodyFrames([scaled(grey(image), scale) for image in images], to_scaled(centres, scale), angles, offsets,
                      mirrored_parts(offsets, partners), scale)


def cut_patches(frames: BodyFrames, part: int, half: int, turns: tuple[float, ...] = TURNS
                ) -> tuple[np.ndarray, np.ndarray]:
    """``part``'s patches of side ``2 * half + 1`` from every frame where it is labelled, and
    from the mirror images, in the body's frame turned by each of ``turns`` (degrees); and
    the frame each came from."""
    side = (2 * half + 1, 2 * half + 1)
    patches, sources = [], []
    for frame, (fine, at, angle) in enumerate(zip(frames.fines, frames.centres, frames.angles)):
        for flipped, offset in ((False, frames.offsets[frame, part]), (True, frames.mirrored[frame, part])):
            if not np.isfinite(offset).all():
                continue
            for degrees in turns:
                heading = np.radians(degrees)
                placed = np.array([half, half], float) - turn(heading) @ offset
                patches.append(warp(fine, body_affine(at, float(angle), 1.0, placed, flipped, heading), side))
                sources.append(frame)
    stacked = np.stack(patches).astype(np.float32) if patches else np.zeros((0,) + side, np.float32)
    return stacked, np.array(sources, np.int64)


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


def distinct(patches: np.ndarray, redundant: float | None = None) -> np.ndarray:
    """``patches`` without those that correlate ``redundant`` (:data:`REDUNDANT_CORRELATION`)
    or more with one kept before them: they would score every pixel almost alike.

    >>> a = np.array([[[0.0, 1.0, 2.0]], [[0.0, 1.1, 2.0]], [[2.0, 0.0, 1.0]]])
    >>> len(distinct(a, 0.97))
    2
    """
    redundant = REDUNDANT_CORRELATION if redundant is None else redundant
    flat = patches.reshape(len(patches), -1).astype(np.float64)
    flat = flat - flat.mean(axis=1, keepdims=True)
    flat /= np.maximum(np.linalg.norm(flat, axis=1, keepdims=True), 1e-9)
    similar = flat @ flat.T
    kept: list[int] = []
    for index in range(len(patches)):
        if not kept or similar[index, kept].max() < redundant:
            kept.append(index)
    return patches[kept]


def part_windows(frames: BodyFrames, size: float, room: int) -> tuple[np.ndarray, tuple[int, int], np.ndarray]:
    """:func:`search_windows` for the labels of ``frames`` and their mirror images, with
    ``room`` fine pixels for half a patch about each window."""
    return search_windows(np.concatenate([frames.offsets, frames.mirrored]), 1.0,
                          SEARCH_MARGIN * size * frames.scale, room)


def default_halves(frames: BodyFrames, size: float) -> np.ndarray:
    return np.full(frames.offsets.shape[1], odd(PATCH_RATIO * size * frames.scale) // 2)


def build_exemplars(frames: BodyFrames, halves: np.ndarray,
                    layout: tuple[np.ndarray, tuple[int, int], np.ndarray]) -> ExemplarSet:
    """Every labelled point's patch in its body's frame (turned by each of :data:`TURNS`), and
    its mirror image's, in which a left part's patch is its right partner's reflected; each
    part's patches ``2 * halves[part] + 1`` px; ``layout`` is :func:`part_windows`' answer."""
    windows, crop, origin = layout
    patches = [distinct(cut_patches(frames, part, int(half))[0]) for part, half in enumerate(halves)]
    return ExemplarSet(patches, frames.scale, np.asarray(halves, np.int64), crop, origin, windows)


def body_crop(exemplars: ExemplarSet, fine: np.ndarray, centre: np.ndarray, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """The fine frame turned into the body's frame about ``centre`` (frame pixels) and
    ``angle``, and the affine that did it (fine pixels to crop pixels)."""
    matrix = body_affine(to_scaled(centre, exemplars.scale), angle, 1.0, exemplars.origin)
    return warp(fine, matrix, exemplars.crop), matrix


def window_scores(crop: np.ndarray, window: np.ndarray, half: int, patches: np.ndarray) -> np.ndarray:
    """The best normalised correlation of any of ``patches`` centred on each pixel of
    ``window`` (x0, y0, x1, y1) of ``crop`` (rows and columns from the window's corner).

    >>> crop = np.zeros((9, 9), np.float32); crop[4, 4] = 1
    >>> scores = window_scores(crop, np.array([2, 2, 7, 7]), 1, crop[None, 3:6, 3:6].copy())
    >>> [int(v) for v in np.unravel_index(int(np.argmax(scores)), scores.shape)]
    [2, 2]
    """
    x0, y0, x1, y1 = (int(v) for v in window)
    region = np.ascontiguousarray(crop[y0 - half:y1 + half, x0 - half:x1 + half])
    best = np.full((y1 - y0, x1 - x0), -1.0, np.float32)
    for patch in patches:
        np.maximum(best, cv2.matchTemplate(region, patch, cv2.TM_CCOEFF_NORMED), out=best)
    return np.nan_to_num(best, nan=-1.0)


def part_scores(exemplars: ExemplarSet, crop: np.ndarray, part: int) -> np.ndarray:
    """``part``'s score map over its search window of the body's frame: its best correlation,
    less what a confuser correlates better (where the pixel looks more like a place the part
    was mistaken for than like the part)."""
    window, half = exemplars.windows[part], int(exemplars.halves[part])
    scores = window_scores(crop, window, half, exemplars.patches[part])
    if exemplars.confusers is None or not len(exemplars.confusers[part]):
        return scores
    rivals = window_scores(crop, window, half, exemplars.confusers[part])
    return scores - CONFUSER_WEIGHT * np.maximum(rivals - scores, 0.0)
