"""The learner: each part's labelled patches (and their mirror images) as its detector, the
skeleton tree as the spatial model, and prediction with a confidence per point."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import cv2
import numpy as np

from .exemplars import ExemplarSet, build_exemplars, score_maps
from .spatial import SpatialModel, best_configuration, learn_spatial, mirror_partners, sides_corrected, spanning_tree

MIN_FRAMES = 2  # fewer labelled frames than this give a learner nothing to generalise from
CANDIDATES = 128  # local maxima per part handed to the tree
UNARY_WEIGHT = 20.0  # a part's correlation of 1 against a bone off by ~6 spreads

Progress = Callable[[float, str], None]  # fraction done, what is being done; raises to cancel


class LearningError(ValueError):
    """What the learner cannot work with, said so the user can fix it."""


@dataclass
class PartModel:
    names: list[str]
    exemplars: ExemplarSet
    spatial: SpatialModel
    size: float  # the labelled pose's size in px
    frame_shape: tuple[int, int]  # (height, width) of the frames learnt from
    frames_learnt: int
    seconds: float


@dataclass(frozen=True)
class Prediction:
    points: np.ndarray  # (parts, 2) pixels
    confidence: np.ndarray  # (parts,) 0 (a guess) to 1 (as sure as on the labelled frames)


def no_progress(fraction: float, what: str) -> None:
    return None


def pose_size(points: np.ndarray) -> float:
    """The median extent (largest side of the bounding box) of labelled poses, in px.

    >>> pose_size(np.array([[[0, 0], [30, 10]], [[0, 0], [50, 5]]], float))
    40.0
    """
    lows, highs = np.nanmin(points, axis=1), np.nanmax(points, axis=1)
    extent = np.nanmax(highs - lows, axis=1)
    extent = extent[np.isfinite(extent)]
    return float(np.median(extent)) if extent.size else 0.0


def check_training_set(names: Sequence[str], points: np.ndarray, shapes: Sequence[tuple[int, int]]) -> None:
    """A :class:`LearningError` naming what makes the labelled frames unusable."""
    labelled = np.isfinite(points).all(axis=-1)
    frames = int(labelled.any(axis=1).sum())
    if frames < MIN_FRAMES:
        raise LearningError(f"{frames} labelled frame{'s' if frames != 1 else ''}: label at least {MIN_FRAMES} "
                            "frames (every part on each) before learning")
    never = [names[p] for p in range(len(names)) if not labelled[:, p].any()]
    if never:
        raise LearningError(f"never labelled: {', '.join(never)}; label each part on at least one frame")
    if len(set(shapes)) > 1:
        sizes = sorted({f"{w}x{h}" for h, w in shapes})
        raise LearningError(f"the labelled frames differ in size ({', '.join(sizes)}); learn from one video's frames")


def train(names: Sequence[str], parents: np.ndarray | None, images: Sequence[np.ndarray], points: np.ndarray,
          progress: Progress = no_progress) -> PartModel:
    """Learn from ``images`` and their ``(frames, parts, 2)`` labels (NaN = not placed).
    ``parents`` is the skeleton's tree (None: joined by how rigidly the labels move)."""
    started = time.perf_counter()
    names = list(names)
    check_training_set(names, points, [image.shape[:2] for image in images])
    labelled_frames = np.isfinite(points).all(axis=-1).any(axis=1)
    images = [image for image, keep in zip(images, labelled_frames) if keep]
    points = points[labelled_frames]
    progress(0.1, "learning the skeleton")
    if parents is None:
        parents = spanning_tree(points)
    partners = mirror_partners(names)
    spatial = learn_spatial(points, np.asarray(parents), partners)
    size = max(pose_size(points), 8.0)
    progress(0.3, "turning the labelled frames")
    exemplars = build_exemplars(list(images), points, partners, size)
    progress(1.0, "learnt")
    return PartModel(names, exemplars, spatial, size, images[0].shape[:2], len(images), time.perf_counter() - started)


def peak_candidates(response: np.ndarray, count: int = CANDIDATES) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` highest local maxima of a response map: ``(k, 2)`` integer x, y and values.

    >>> r = np.zeros((5, 5), np.float32); r[1, 3] = 2; r[4, 0] = 1
    >>> xy, v = peak_candidates(r, 2); xy.tolist(), v.tolist()
    ([[3, 1], [0, 4]], [2.0, 1.0])
    """
    dilated = cv2.dilate(response, np.ones((3, 3), np.uint8))
    ys, xs = np.nonzero(response >= dilated)
    values = response[ys, xs]
    top = np.argsort(-values, kind="stable")[:count]
    return np.stack([xs[top], ys[top]], axis=1), values[top]


def subpixel(response: np.ndarray, x: int, y: int) -> tuple[float, float]:
    """The peak near integer (x, y) refined by a parabola through each axis's neighbours.

    >>> r = np.array([[0, 0, 0], [1, 3, 2], [0, 0, 0]], np.float32)
    >>> subpixel(r, 1, 1)
    (1.1666666666666667, 1.0)
    """
    height, width = response.shape
    fx, fy = float(x), float(y)
    if 0 < x < width - 1:
        left, mid, right = (float(v) for v in response[y, x - 1:x + 2])
        bend = left - 2 * mid + right
        if bend < 0:
            fx += float(np.clip(0.5 * (left - right) / bend, -0.5, 0.5))
    if 0 < y < height - 1:
        up, mid, down = (float(v) for v in response[y - 1:y + 2, x])
        bend = up - 2 * mid + down
        if bend < 0:
            fy += float(np.clip(0.5 * (up - down) / bend, -0.5, 0.5))
    return fx, fy


def predict(model: PartModel, image: np.ndarray) -> Prediction:
    """Every part's point on one frame and how sure the model is of it: each part's best
    matches, of which the skeleton tree keeps the configuration whose bones fit."""
    if image.shape[:2] != model.frame_shape:
        h, w = model.frame_shape
        raise LearningError(f"a {image.shape[1]}x{image.shape[0]} frame; the model learnt from {w}x{h} frames")
    _, maps = score_maps(model.exemplars, image)
    spatial = _scaled_spatial(model.spatial, model.exemplars.scale)
    candidates, unary, values = [], [], []
    for part_map in maps:
        xy, value = peak_candidates(part_map, CANDIDATES)
        candidates.append(xy.astype(np.float64))
        values.append(value)
        unary.append(-UNARY_WEIGHT * value)
    picked, _ = best_configuration(spatial, candidates, unary)
    points = np.array([subpixel(maps[p], int(candidates[p][k, 0]), int(candidates[p][k, 1])) for p, k in enumerate(picked)])
    strength = np.array([values[p][k] for p, k in enumerate(picked)])
    points = sides_corrected(model.spatial, (points + 0.5) / model.exemplars.scale - 0.5)
    return Prediction(points, _confidence(model.spatial, points, strength))


def _scaled_spatial(spatial: SpatialModel, scale: float) -> SpatialModel:
    return replace(spatial, length=spatial.length * scale, spread=spatial.spread * scale,
                   offset_mean=spatial.offset_mean * scale, offset_precision=spatial.offset_precision / scale ** 2)


def _confidence(spatial: SpatialModel, points: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """Detector strength relative to training, times how well the point's bone fits."""
    parents = spatial.parents
    has_parent = parents >= 0
    fit = np.ones(len(points))
    distance = np.linalg.norm(points[has_parent] - points[parents[has_parent]], axis=-1)
    fit[has_parent] = np.exp(-0.5 * ((distance - spatial.length[has_parent]) / spatial.spread[has_parent]) ** 2 / 4.0)
    return np.clip(strength, 0.0, 1.0) * fit


def least_sure(confidences: np.ndarray, count: int) -> np.ndarray:
    """Rows of ``(frames, parts)`` confidences, least sure first: by the weakest point,
    then by the mean.

    >>> least_sure(np.array([[0.9, 0.8], [0.2, 0.9], [0.9, 0.9]]), 2).tolist()
    [1, 0]
    """
    order = np.lexsort((confidences.mean(axis=1), confidences.min(axis=1)))
    return order[:count]
