"""The skeleton as a spatial model: bone lengths learnt from the labels and exact dynamic
programming over the tree (pictorial structures) on each part's candidate points, then the
left/right of paired parts checked against the side the labels put them on."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..annotation.sides import name_side

MIN_SPREAD_PX = 2.0  # bone length spread floor: labels a hand placed are ~2-3 px apart run to run
MIN_SPREAD_RATIO = 0.08  # and a tenth of the bone, for poses the few labels did not show


def spanning_tree(points: np.ndarray) -> np.ndarray:
    """Parents (-1 at the root) of the tree joining parts whose distance varies least
    relative to its length across the labelled frames (``(frames, parts, 2)``): a tree
    for label files that name no skeleton. The root is the most central part.

    >>> pts = np.array([[[0, 0], [10, 0], [20, 0]], [[0, 0], [10, 1], [20, 3]]], float)
    >>> spanning_tree(pts).tolist()
    [1, -1, 1]
    """
    parts = points.shape[1]
    gaps = np.linalg.norm(points[:, :, None] - points[:, None, :], axis=-1)
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(np.where(np.isfinite(gaps), gaps, np.nan), axis=0)
        spread = np.nanstd(np.where(np.isfinite(gaps), gaps, np.nan), axis=0)
    weight = np.nan_to_num(mean + 2.0 * spread, nan=1e9)
    in_tree = [int(np.nanargmin(np.nan_to_num(mean, nan=1e9).sum(axis=1)))]
    parents = np.full(parts, -1, np.int64)
    while len(in_tree) < parts:
        outside = [p for p in range(parts) if p not in in_tree]
        sub = weight[np.ix_(in_tree, outside)]
        a, b = np.unravel_index(int(np.argmin(sub)), sub.shape)
        parents[outside[b]] = in_tree[a]
        in_tree.append(outside[b])
    return parents


def mirror_partners(names: Sequence[str]) -> np.ndarray:
    """Each part's left/right partner by name (itself when it has none).

    >>> mirror_partners(["snout", "leftear", "rightear"]).tolist()
    [0, 2, 1]
    """
    index = {name: n for n, name in enumerate(names)}
    partners = np.arange(len(names))
    for n, name in enumerate(names):
        found = name_side(name, names)
        if found is not None:
            partners[n] = index[found[1]]
    return partners


@dataclass(frozen=True)
class SpatialModel:
    parents: np.ndarray  # (parts,) -1 at the root
    length: np.ndarray  # (parts,) mean distance to the parent (0 at the root)
    spread: np.ndarray  # (parts,)
    partners: np.ndarray  # (parts,)
    axis: tuple[int, int] | None  # two middle parts whose line says which side is which
    side_sign: np.ndarray  # (parts,) +1/-1 the side of the axis a left/right part lies on, 0 if unsure
    heading: tuple[int, int] = (0, 0)  # two parts whose line is the body's heading
    offset_mean: np.ndarray | None = None  # (parts, 2) each part from its parent, in the body's frame
    offset_precision: np.ndarray | None = None  # (parts, 2, 2) the inverse covariance of those offsets

    def order(self) -> list[int]:
        """Parts, parents before children."""
        done: list[int] = []
        while len(done) < len(self.parents):
            for part, parent in enumerate(self.parents):
                if part not in done and (parent < 0 or parent in done):
                    done.append(part)
        return done


def learn_spatial(points: np.ndarray, parents: np.ndarray, partners: np.ndarray) -> SpatialModel:
    """Bone lengths and sides from labelled ``(frames, parts, 2)`` points (NaN = absent)."""
    parts = points.shape[1]
    length = np.zeros(parts)
    spread = np.zeros(parts)
    for part, parent in enumerate(parents):
        if parent < 0:
            continue
        distance = np.linalg.norm(points[:, part] - points[:, parent], axis=-1)
        distance = distance[np.isfinite(distance)]
        length[part] = float(np.median(distance)) if distance.size else 0.0
        measured = float(np.std(distance)) if distance.size > 1 else 0.0
        spread[part] = max(measured, MIN_SPREAD_PX, MIN_SPREAD_RATIO * length[part])
    axis = _side_axis(points, partners)
    side_sign = np.zeros(parts)
    if axis is not None:
        for part in range(parts):
            if partners[part] != part:
                signs = np.sign(_cross_side(points, axis, part))
                signs = signs[np.isfinite(signs) & (signs != 0)]
                if signs.size and abs(signs.mean()) >= 0.6:
                    side_sign[part] = np.sign(signs.mean())
    heading = axis if axis is not None else _root_and_farthest(parents, length)
    mean, precision = _body_frame_offsets(points, parents, heading, length)
    return SpatialModel(parents, length, spread, partners, axis, side_sign, heading, mean, precision)


HEADING_STEPS = 36  # the body's heading is searched every 10 degrees


def _root_and_farthest(parents: np.ndarray, length: np.ndarray) -> tuple[int, int]:
    depth = np.zeros(len(parents))
    for part in SpatialModel(parents, length, length, np.arange(len(parents)), None, length).order():
        if parents[part] >= 0:
            depth[part] = depth[parents[part]] + length[part]
    return int(np.flatnonzero(parents < 0)[0]), int(np.argmax(depth))


def body_rotations(points: np.ndarray, heading: tuple[int, int]) -> np.ndarray:
    """(frames, 2, 2) rotations taking picture offsets into the body's frame (the heading
    along +x); identity where the heading's parts are missing.

    >>> (body_rotations(np.array([[[0.0, 0.0], [0.0, 5.0]]]), (0, 1))[0] @ [0.0, 5.0]).round(6) + 0.0
    array([5., 0.])
    """
    d = points[:, heading[1]] - points[:, heading[0]]
    angle = np.where(np.isfinite(d).all(axis=1), np.arctan2(d[:, 1], d[:, 0]), 0.0)
    return rotation(-angle)


def rotation(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def _body_frame_offsets(points: np.ndarray, parents: np.ndarray, heading: tuple[int, int], length: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Mean and precision of each part's offset from its parent in the body's frame; the
    spread has a floor (labelling noise, and the heading's search step at that distance)."""
    parts = len(parents)
    rotations = body_rotations(points, heading)
    mean = np.zeros((parts, 2))
    precision = np.tile(np.eye(2), (parts, 1, 1))
    step = np.pi / HEADING_STEPS  # half a step: the farthest a searched heading is from the true one
    for part, parent in enumerate(parents):
        if parent < 0:
            continue
        offsets = np.einsum("fij,fj->fi", rotations, points[:, part] - points[:, parent])
        offsets = offsets[np.isfinite(offsets).all(axis=1)]
        if not offsets.size:
            continue
        mean[part] = offsets.mean(axis=0)
        floor = max(MIN_SPREAD_PX, MIN_SPREAD_RATIO * length[part]) ** 2 + (length[part] * step) ** 2
        covariance = np.cov(offsets.T) if len(offsets) > 2 else np.zeros((2, 2))
        precision[part] = np.linalg.inv(covariance + floor * np.eye(2))
    return mean, precision


def _side_axis(points: np.ndarray, partners: np.ndarray) -> tuple[int, int] | None:
    middle = [p for p in range(len(partners)) if partners[p] == p]
    if len(middle) < 2:
        return None
    best, pair = -1.0, None
    for a in middle:
        for b in middle:
            if a < b:
                distances = np.linalg.norm(points[:, a] - points[:, b], axis=-1)
                distances = distances[np.isfinite(distances)]  # frames with both parts labelled
                gap = float(np.median(distances)) if distances.size else np.nan
                if np.isfinite(gap) and gap > best:
                    best, pair = float(gap), (a, b)
    return pair


def _cross_side(points: np.ndarray, axis: tuple[int, int], part: int) -> np.ndarray:
    """The signed side of ``part`` relative to the line from ``axis[0]`` to ``axis[1]``."""
    a, b = points[..., axis[0], :], points[..., axis[1], :]
    direction, offset = b - a, points[..., part, :] - a
    return direction[..., 0] * offset[..., 1] - direction[..., 1] * offset[..., 0]


@dataclass(frozen=True)
class TreeSolution:
    picked: np.ndarray  # (parts,) the chosen candidate of each part
    cost: float  # the configuration's total cost
    marginals: list[np.ndarray]  # per part (k,): the least total cost with the part at each candidate


def mirrored(model: SpatialModel) -> SpatialModel:
    """The tree of the body seen in a mirror (an animal filmed from its other side): each
    part's offset is its partner's with the body's across axis flipped, as the mirrored patches
    of a left part are its right partner's.

    >>> m = learn_spatial(np.array([[[0.0, 0.0], [10.0, 3.0]]]), np.array([-1, 0]), np.arange(2))
    >>> mirrored(m).offset_mean.round(6).tolist() == (m.offset_mean * [1, -1]).round(6).tolist()
    True
    """
    if model.offset_mean is None or model.offset_precision is None:
        return model
    flip = np.diag([1.0, -1.0])
    partners = model.partners
    return replace(model, offset_mean=model.offset_mean[partners] * np.array([1.0, -1.0]),
                   offset_precision=flip @ model.offset_precision[partners] @ flip)


def solve_tree_either_way(model: SpatialModel, candidates: list[np.ndarray], unary: list[np.ndarray],
                          headings: np.ndarray | None = None) -> TreeSolution:
    """:func:`solve_tree` for the body as labelled and as seen in a mirror; the cheaper wins,
    and each part's min-marginals are the least over both."""
    straight = solve_tree(model, candidates, unary, headings)
    if model.offset_mean is None:
        return straight
    flipped = solve_tree(mirrored(model), candidates, unary, headings)
    best = straight if straight.cost <= flipped.cost else flipped
    return TreeSolution(best.picked, best.cost, [np.minimum(a, b) for a, b in zip(straight.marginals, flipped.marginals)])


def solve_tree(model: SpatialModel, candidates: list[np.ndarray], unary: list[np.ndarray],
               headings: np.ndarray | None = None) -> TreeSolution:
    """The candidate of each part minimising the sum of the unary costs and the bone terms
    (each part's offset from its parent, in the body's frame), exactly: dynamic programming
    from the leaves to the root, for each heading of the body in turn (``headings`` in radians;
    every 10 degrees when None), then back down for each part's min-marginals (how much worse
    the best configuration with the part elsewhere is). ``candidates[p]`` is ``(k, 2)``,
    ``unary[p]`` ``(k,)``.

    >>> m = learn_spatial(np.array([[[0.0, 0.0], [10.0, 0.0]]]), np.array([-1, 0]), np.arange(2))
    >>> s = solve_tree(m, [np.array([[0.0, 0.0]]), np.array([[3.0, 0.0], [0.0, 10.0]])], [np.zeros(1), np.array([0.0, 1.0])])
    >>> s.picked.tolist(), bool(s.marginals[1][1] == s.cost < s.marginals[1][0])
    ([0, 1], True)
    """
    if headings is None:
        headings = np.arange(HEADING_STEPS) * 2 * np.pi / HEADING_STEPS
    turns = rotation(-np.asarray(headings, float))  # (headings, 2, 2)
    order = model.order()
    upward = [np.zeros((len(turns), len(c))) for c in candidates]  # each part's subtree below it
    sent: list[np.ndarray] = [np.zeros(0)] * len(candidates)  # what each part told its parent
    bones: list[np.ndarray] = [np.zeros(0)] * len(candidates)
    for part in reversed(order):
        parent = model.parents[part]
        if parent < 0:
            continue
        offset = candidates[part][None] - candidates[parent][:, None]  # (parent k, child k, 2)
        bones[part] = _bone_costs(turns, model.offset_mean[part], model.offset_precision[part], offset)
        sent[part] = (bones[part] + (unary[part][None] + upward[part])[:, None, :]).min(axis=2)  # (headings, parent k)
        upward[parent] = upward[parent] + sent[part]
    root = order[0]
    downward = [np.zeros_like(u) for u in upward]  # the rest of the tree, outside each part's subtree
    for part in order[1:]:
        parent = model.parents[part]
        outside = unary[parent][None] + upward[parent] - sent[part] + downward[parent]  # (headings, parent k)
        downward[part] = (bones[part] + outside[:, :, None]).min(axis=1)
    through = [unary[p][None] + upward[p] + downward[p] for p in range(len(candidates))]  # (headings, k)
    heading, best_root = np.unravel_index(int(np.argmin(through[root])), through[root].shape)
    picked = np.array([int(np.argmin(through[p][heading])) for p in range(len(candidates))])
    picked[root] = best_root
    return TreeSolution(picked, float(through[root][heading, best_root]), [t.min(axis=0) for t in through])


def _bone_costs(turns: np.ndarray, mean: np.ndarray, precision: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """(headings, parent k, child k) half the Mahalanobis distance of each offset, turned
    into the body's frame by each heading, from the mean: the quadratic form expanded so
    that all headings are one matrix product over the offsets' monomials."""
    quadratic = np.einsum("hji,jk,hkl->hil", turns, precision, turns)  # R^T P R
    linear = np.einsum("hji,jk,k->hi", turns, precision, mean)  # R^T P mu
    constant = float(mean @ precision @ mean)
    ox, oy = offset[..., 0], offset[..., 1]
    monomials = np.stack([ox * ox, ox * oy, oy * oy, ox, oy]).reshape(5, -1)
    weights = np.stack([0.5 * quadratic[:, 0, 0], quadratic[:, 0, 1], 0.5 * quadratic[:, 1, 1],
                        -linear[:, 0], -linear[:, 1]], axis=1)
    return (weights @ monomials).reshape((len(turns),) + offset.shape[:2]) + 0.5 * constant


def scaled_spatial(model: SpatialModel, scale: float) -> SpatialModel:
    """The tree's lengths and offsets in pixels of a frame resized by ``scale``."""
    return replace(model, length=model.length * scale, spread=model.spread * scale,
                   offset_mean=model.offset_mean * scale, offset_precision=model.offset_precision / scale ** 2)


def held_parts(fixed: np.ndarray | None, parts: int) -> np.ndarray:
    """(parts,) which parts ``fixed`` (``(parts, 2)``, NaN where free) holds.

    >>> held_parts(np.array([[1.0, 2.0], [np.nan, np.nan]]), 2).tolist(), held_parts(None, 2).tolist()
    ([True, False], [False, False])
    """
    return np.zeros(parts, bool) if fixed is None else np.isfinite(fixed).all(axis=1)


def clamped(candidates: list[np.ndarray], unary: list[np.ndarray], fixed: np.ndarray | None, fixed_unary: float
            ) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The tree's candidates with each part in ``fixed`` (``(parts, 2)`` in the candidates'
    coordinates, NaN where free) held to that one point at ``fixed_unary``: the rest of the
    body is then solved around the points the user placed.

    >>> c, u = clamped([np.zeros((3, 2)), np.ones((2, 2))], [np.zeros(3), np.zeros(2)], np.array([[np.nan, np.nan], [5.0, 6.0]]), -1.0)
    >>> [len(x) for x in c], c[1].tolist(), u[1].tolist()
    ([3, 1], [[5.0, 6.0]], [-1.0])
    """
    if fixed is None:
        return candidates, unary
    held = held_parts(fixed, len(candidates))
    return ([fixed[p][None].astype(np.float64) if held[p] else c for p, c in enumerate(candidates)],
            [np.full(1, fixed_unary) if held[p] else u for p, u in enumerate(unary)])


def sides_kept(model: SpatialModel, points: np.ndarray, fixed: np.ndarray | None) -> np.ndarray:
    """:func:`sides_corrected`, but for a pair with a fixed part (``fixed`` as in
    :func:`clamped`, in the points' coordinates), which stays as solved: the user's point
    says which side it is; the fixed points exactly as given.

    >>> m = SpatialModel(np.array([-1, 0, 0, 0]), np.zeros(4), np.ones(4), np.array([0, 2, 1, 3]), (0, 3), np.array([0, 1, -1, 0]))
    >>> pts = np.array([[0, 0], [5, -1], [5, 1], [10, 0]], float)
    >>> sides_corrected(m, pts)[1].tolist(), sides_kept(m, pts, np.array([[np.nan] * 2, [5.0, -1.0], [np.nan] * 2, [np.nan] * 2]))[1].tolist()
    ([5.0, 1.0], [5.0, -1.0])
    """
    corrected = sides_corrected(model, points)
    if fixed is None:
        return corrected
    corrected = corrected.copy()  # without a side axis it is ``points`` itself
    held = held_parts(fixed, len(points))
    swapped = (corrected != points).any(axis=1)
    kept = swapped & (held | held[model.partners])
    corrected[kept] = points[kept]
    corrected[held] = fixed[held]
    return corrected


def sides_corrected(model: SpatialModel, points: np.ndarray) -> np.ndarray:
    """``(parts, 2)`` points with each left/right pair swapped when both lie on the sides
    opposite to where the labels put them.

    >>> m = SpatialModel(np.array([-1, 0, 0, 0]), np.zeros(4), np.ones(4), np.array([0, 2, 1, 3]), (0, 3), np.array([0, 1, -1, 0]))
    >>> sides_corrected(m, np.array([[0, 0], [5, -1], [5, 1], [10, 0]], float))[1].tolist()
    [5.0, 1.0]
    """
    if model.axis is None:
        return points
    fixed = points.copy()
    for part in range(len(points)):
        partner = model.partners[part]
        if partner <= part or model.side_sign[part] == 0 or model.side_sign[partner] == 0:
            continue
        here = np.sign(_cross_side(points, model.axis, part))
        there = np.sign(_cross_side(points, model.axis, partner))
        if here == -model.side_sign[part] and there == -model.side_sign[partner]:
            fixed[[part, partner]] = points[[partner, part]]
    return fixed
