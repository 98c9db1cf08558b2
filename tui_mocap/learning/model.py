"""The learner: each part's labelled patches (and their mirror images) as its detector, the
skeleton tree as the spatial model, and prediction with a confidence per point."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from .body_frame import apply_affine, body_poses, inverse_affine
from .exemplars import (ExemplarSet, body_crop, body_frames, body_offsets, build_exemplars, default_halves, from_scaled,
                        part_scores, part_windows, scaled, to_scaled)
from .features import grey
from .locate import BodyTemplates, body_hypotheses, located_templates
from .held_out import MISS_RATIO, chosen_halves, chosen_unary_weight, confusers, largest_half
from .peaks import peak_candidates, subpixel
from .spatial import (SpatialModel, clamped, held_parts, learn_spatial, mirror_partners, scaled_spatial, sides_kept,
                      solve_tree_either_way, spanning_tree)

MIN_FRAMES = 2  # fewer labelled frames than this give a learner nothing to generalise from
CANDIDATES = 32  # local maxima per part (in its window of the body's frame) handed to the tree
FINE_HEADINGS = np.radians(np.arange(-30.0, 31.0, 5.0))  # the body's heading about the coarse pass's
BODY_MARGIN = 0.15  # of the pose's size: the whole-body template's reach past the outermost labels
UNARY_WEIGHT = 20.0  # a part's correlation of 1 against a bone off by ~6 spreads, unless the labels choose
EVEN_GAP = 0.05  # a rival placing whose parts correlate 0.05 worse: an even bet

Progress = Callable[[float, str], None]  # fraction done, what is being done; raises to cancel


class LearningError(ValueError):
    """What the learner cannot work with, said so the user can fix it."""


@dataclass
class PartModel:
    names: list[str]
    exemplars: ExemplarSet
    body: BodyTemplates
    spatial: SpatialModel
    size: float  # the labelled pose's size in px
    frame_shape: tuple[int, int]  # (height, width) of the frames learnt from
    frames_learnt: int
    seconds: float
    unary_weight: float = UNARY_WEIGHT  # the parts' correlations against the bones' costs, chosen on the labels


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
    if len(names) < 2:
        raise LearningError(f"one part ({names[0] if names else 'none'}) to learn from: label at least 2 parts, "
                            "which tell the learner which way the body faces")
    never = [names[p] for p in range(len(names)) if not labelled[:, p].any()]
    if never:
        raise LearningError(f"never labelled: {', '.join(never)}; label each part on at least one frame")
    if len(set(shapes)) > 1:
        sizes = sorted({f"{w}x{h}" for h, w in shapes})
        raise LearningError(f"the labelled frames differ in size ({', '.join(sizes)}); learn from one video's frames")


@dataclass(frozen=True)
class TrainingSet:
    """What both learners start from: the labelled frames and the skeleton they show."""
    names: list[str]
    images: list[np.ndarray]  # the frames with labels
    points: np.ndarray  # (frames, parts, 2) their labels, NaN where not placed
    parents: np.ndarray  # the tree the parts hang in
    partners: np.ndarray  # each part's left/right partner (itself if none)
    spatial: SpatialModel
    size: float  # the labelled pose's size in px


def training_set(names: Sequence[str], parents: np.ndarray | None, images: Sequence[np.ndarray],
                 points: np.ndarray) -> TrainingSet:
    """The frames that have labels, checked (:func:`check_training_set`), and the skeleton's
    tree (``parents``, or when None the parts joined by how rigidly their labels move)."""
    names = list(names)
    check_training_set(names, points, [image.shape[:2] for image in images])
    labelled_frames = np.isfinite(points).all(axis=-1).any(axis=1)
    images = [image for image, keep in zip(images, labelled_frames) if keep]
    points = points[labelled_frames]
    tree = spanning_tree(points) if parents is None else np.asarray(parents)
    partners = mirror_partners(names)
    return TrainingSet(names, images, points, tree, partners, learn_spatial(points, tree, partners),
                       max(pose_size(points), 8.0))


def train(names: Sequence[str], parents: np.ndarray | None, images: Sequence[np.ndarray], points: np.ndarray,
          progress: Progress = no_progress) -> PartModel:
    """Learn from ``images`` and their ``(frames, parts, 2)`` labels (NaN = not placed).
    ``parents`` is the skeleton's tree (None: joined by how rigidly the labels move)."""
    started = time.perf_counter()
    progress(0.1, "learning the skeleton")
    labelled = training_set(names, parents, images, points)
    names, images, points, parents = labelled.names, labelled.images, labelled.points, labelled.parents
    partners, spatial, size = labelled.partners, labelled.spatial, labelled.size
    centres, angles, known = body_poses(points, spatial.heading)
    if not known.any():
        first, second = (names[p] for p in spatial.heading)
        raise LearningError(f"{first} and {second} are never labelled on one frame; label both on at least one "
                            "frame, they say which way the body faces")
    learnt = len(images)
    # A frame without both heading parts cannot be turned into the body's frame: it teaches the
    # skeleton only.
    images = [image for image, keep in zip(images, known) if keep]
    points, centres, angles = points[known], centres[known], angles[known]
    _check_parts_on_turnable_frames(names, points, partners, spatial.heading)
    progress(0.3, "learning the whole body")
    offsets = body_offsets(points, centres, angles)
    reach = np.nanmax(np.abs(offsets), axis=(0, 1)) + BODY_MARGIN * size
    body = located_templates(images, centres, angles, reach, size)
    progress(0.4, "turning the labelled frames")
    frames = body_frames(images, points, partners, size, centres, angles)
    layout = part_windows(frames, size, largest_half(size, frames.scale))
    progress(0.5, "choosing each part's patch size")
    halves = chosen_halves(frames, *layout, size)
    exemplars = build_exemplars(frames, default_halves(frames, size) if halves is None else halves, layout)
    progress(0.7, "weighing the parts against the bones")
    weight = chosen_unary_weight(frames, *layout, exemplars.halves, size, np.asarray(parents), partners, CANDIDATES,
                                 FINE_HEADINGS, UNARY_WEIGHT)
    if len(images) >= 2:
        progress(0.8, "finding what each part is mistaken for")
        exemplars = replace(exemplars, confusers=confusers(frames, *layout, exemplars.halves, size))
    progress(1.0, "learnt")
    return PartModel(names, exemplars, body, spatial, size, images[0].shape[:2], learnt, time.perf_counter() - started,
                     weight)


def _check_parts_on_turnable_frames(names: list[str], points: np.ndarray, partners: np.ndarray,
                                    heading: tuple[int, int]) -> None:
    """A :class:`LearningError` when a part (and its mirror partner, whose mirrored patches
    stand in for it) is labelled only on frames that lack a heading part: nothing would show
    what it looks like."""
    labelled = np.isfinite(points).all(axis=-1).any(axis=0)
    missing = [names[p] for p in range(len(names)) if not (labelled[p] or labelled[partners[p]])]
    if missing:
        first, second = (names[p] for p in heading)
        raise LearningError(f"{', '.join(missing)}: labelled only on frames without both {first} and {second}; "
                            f"label {'it' if len(missing) == 1 else 'them'} on a frame that has both")


@dataclass(frozen=True)
class Placement:
    """The parts found about one place and heading of the body."""
    cost: float
    points: np.ndarray  # (parts, 2) frame pixels
    strength: np.ndarray  # (parts,) each chosen point's correlation
    rival: np.ndarray  # (parts,) the least cost of a configuration with the part a miss away (inf: none)


def place_parts(model: PartModel, fine: np.ndarray, centre: np.ndarray, angle: float, fixed: np.ndarray | None = None
                ) -> Placement:
    """The parts about a body at ``centre`` facing ``angle``: each part's best matches in its
    window of the body's frame, of which the tree keeps the configuration whose bones fit
    (each part in ``fixed`` held where it is, as a perfect match)."""
    exemplars = model.exemplars
    crop, matrix = body_crop(exemplars, fine, centre, angle)
    spatial = scaled_spatial(model.spatial, exemplars.scale)
    maps = [part_scores(exemplars, crop, part) for part in range(len(model.names))]
    found = [peak_candidates(part_map, CANDIDATES) for part_map in maps]
    corners = exemplars.windows[:, :2]
    held = held_parts(fixed, len(model.names))
    fixed_crop = None if fixed is None else apply_affine(matrix, to_scaled(fixed, exemplars.scale))
    candidates = [(xy + corner).astype(np.float64) for (xy, _), corner in zip(found, corners)]
    unary = [-model.unary_weight * values for _, values in found]
    candidates, unary = clamped(candidates, unary, fixed_crop, -model.unary_weight)
    found = [(np.zeros((1, 2)), np.ones(1)) if held[p] else f for p, f in enumerate(found)]  # a held part: one perfect match
    solution = solve_tree_either_way(spatial, candidates, unary, FINE_HEADINGS)
    picked = solution.picked
    chosen = np.array([fixed_crop[p] - corners[p] if held[p] else subpixel(part_map, xy[k:k + 1])[0]
                       for p, (part_map, (xy, _), k) in enumerate(zip(maps, found, picked))])
    strength = np.array([values[k] for (_, values), k in zip(found, picked)])
    miss = MISS_RATIO * model.size * exemplars.scale
    rival = np.array([np.inf if held[p] else _rival(xy, marginal, k, miss)
                      for p, ((xy, _), marginal, k) in enumerate(zip(found, solution.marginals, picked))])
    in_fine = apply_affine(inverse_affine(matrix), chosen + corners)
    return Placement(solution.cost, from_scaled(in_fine, exemplars.scale), strength, rival)


def _rival(xy: np.ndarray, marginal: np.ndarray, chosen: int, miss: float) -> float:
    """The least of a part's min-marginal costs over its candidates at least ``miss`` from
    the chosen one (inf when there are none).

    >>> _rival(np.array([[0, 0], [1, 0], [9, 0]]), np.array([-9.0, -8.5, -7.0]), 0, 5.0)
    -7.0
    """
    far = np.hypot(*(xy - xy[chosen]).T) >= miss
    return float(marginal[far].min()) if far.any() else np.inf


def check_frame_shape(learnt: tuple[int, int], image: np.ndarray) -> None:
    """A :class:`LearningError` when ``image`` is not the ``(height, width)`` a model learnt from.

    >>> check_frame_shape((2, 3), np.zeros((2, 4)))
    Traceback (most recent call last):
    ...
    tui_mocap.learning.model.LearningError: a 4x2 frame; the model learnt from 3x2 frames
    """
    if tuple(image.shape[:2]) != tuple(learnt):
        h, w = learnt
        raise LearningError(f"a {image.shape[1]}x{image.shape[0]} frame; the model learnt from {w}x{h} frames")


def predict(model: PartModel, image: np.ndarray, fixed: np.ndarray | None = None) -> Prediction:
    """Every part's point on one frame and how sure the model is of it: the body found at a
    coarse scale (a few places and headings), then at each the parts in the body's own frame;
    the place whose parts and bones fit best wins. ``fixed`` (``(parts, 2)``, NaN where
    free) holds the parts the user placed where they are (sure), and the rest are solved
    around them."""
    check_frame_shape(model.frame_shape, image)
    fine = scaled(grey(image), model.exemplars.scale)
    placements = sorted((place_parts(model, fine, np.array([x, y]), float(angle), fixed)
                         for x, y, angle, _ in body_hypotheses(model.body, image)), key=lambda placement: placement.cost)
    best = placements[0]
    points = sides_kept(model.spatial, best.points, fixed)
    sure = confidence(best, placements[1:], MISS_RATIO * model.size, model.unary_weight)
    return Prediction(points, np.where(held_parts(fixed, len(points)), 1.0, sure))


def confidence(best: Placement, others: Sequence[Placement], miss: float, weight: float = UNARY_WEIGHT
               ) -> np.ndarray:
    """(parts,) how much costlier the best configuration that puts each part a miss (``miss``
    px) away is, within this placement or another, in correlations (costs over ``weight``,
    the parts' weight), mapped to 0..1 (one half at :data:`EVEN_GAP`).

    >>> best = Placement(-10.0, np.zeros((2, 2)), np.ones(2), np.array([-9.0, np.inf]))
    >>> other = Placement(-8.0, np.array([[0.0, 0.0], [50.0, 0.0]]), np.ones(2), np.full(2, np.inf))
    >>> confidence(best, [other], 5.0).round(2).tolist()
    [0.5, 0.67]
    """
    rival = best.rival.copy()
    for other in others:
        apart = np.linalg.norm(other.points - best.points, axis=1) >= miss
        rival[apart] = np.minimum(rival[apart], other.cost)
    gap = np.maximum(rival - best.cost, 0.0) / weight
    finite = np.isfinite(gap)
    gap = np.where(finite, gap, 0.0)  # no rival (a part held where the user put it): sure
    return np.where(finite, gap / (gap + EVEN_GAP), 1.0)


def least_sure(confidences: np.ndarray, count: int) -> np.ndarray:
    """Rows of ``(frames, parts)`` confidences, least sure first: by the weakest point,
    then by the mean.

    >>> least_sure(np.array([[0.9, 0.8], [0.2, 0.9], [0.9, 0.9]]), 2).tolist()
    [1, 0]
    """
    order = np.lexsort((confidences.mean(axis=1), confidences.min(axis=1)))
    return order[:count]
