"""Depth signs for a whole clip with no user input, or as much as the user gave.

Each bone's sign on each frame is a binary state. The cost of a choice is the sum of the
priors in :mod:`.priors` over every frame plus, between frames, the change of depth it
implies (a flip is paid for unless the bone is near the image plane). The solver moves
groups of bones at once (one bone, a bone with everything below it, the whole body: the
mirror image) and picks, for each group, the best keep/flip sequence over the clip by
dynamic programming (Viterbi over two states), sweeping until nothing changes. It starts
twice, every bone towards the camera and every bone away, and keeps the cheaper end: from
one start alone a whole-body mirror image can be a local minimum on part of the clip. Then
each bone's usual lean off the body's midplane is learnt from the solution and the sweeps
run again with it. The user's signs are hard constraints and their typed depths are never
flipped.

How sure a sign is: the extra cost of the best sequence that gives that bone the other
sign on that frame (min-marginals of the single-bone step), in the priors' units.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .priors import (BodyModel, elevation_cost, estimate_elevation, facing, facing_known, hinge_cost, lateral_cost, left_axis,
                     reference_distances, rigidity_cost, sagittal_cost, sagittal_lean, smoothness_pair_cost, world_up)

HARD = 1e6  # the cost of contradicting a sign the user set
MAX_SWEEPS = 6
ELEVATION_LIMITS = (0.0, 60.0)  # a hand-held camera films from eye height: level or above the subject
UNSURE_MARGIN = 0.05  # a sign whose alternative costs less extra than this is "unsure"
STARTS = (1, -1)  # every bone towards the camera, every bone away
LEAN_ROUNDS = 2  # mean wrong signs, development clips at 1 px, 3 noise draws: 0 rounds 14.2%, 1: 12.2%, 2: 11.8%, 3: 11.6%
LEAN_LIMIT = 0.5  # cosine: a bone that usually leans further off the midplane is not held to it
# A body with no known left is taken for its mirror image only when its legs lean towards the
# camera by more than this: seen level, the legs' lean ran -6 to +4 degrees on the ten depth
# benchmark clips (bench/README.md), 15 degrees above -21 to +7 (chosen looking at them).
LEVEL_DEGREES = 5.0


@dataclass(frozen=True)
class PriorWeights:
    hinge: float = 1.0
    lateral: float = 1.0
    rigidity: float = 1.0
    # "Down-pointing bones lean away" measured against the other priors on the development
    # captures (two dogs, CMU 01_01): weight 1 raised wrong signs from 12% to 32% (dog,
    # level) and from 22% to 40% (dog, 15 degrees above), 30% to 37% on CMU from above.
    # The camera's elevation still sets the world's up for the body's facing.
    elevation: float = 0.0
    smoothness: float = 1.0
    sagittal: float = 1.0


@dataclass(frozen=True)
class SignSolution:
    signs: np.ndarray  # (frames, joints) int8, 0 for the root
    margin: np.ndarray  # (frames, joints) extra cost of the other sign; inf where the user set it
    elevation_degrees: float
    elevation_method: str  # "user", "estimated from the legs" or "level (no legs to estimate it)"
    sweeps: int

    @property
    def unsure(self) -> np.ndarray:
        return self.margin < UNSURE_MARGIN


def bone_vectors(bone_xy: np.ndarray, depths: np.ndarray) -> np.ndarray:
    return np.concatenate([bone_xy, depths[..., None]], axis=-1)


class _Clip:
    """The clip's fixed inputs and the cost of a set of signs per frame."""

    def __init__(self, bone_xy, magnitudes, model: BodyModel, weights: PriorWeights, fixed_depth):
        self.bone_xy, self.magnitudes, self.model, self.weights = bone_xy, magnitudes, model, weights
        self.fixed = np.isfinite(fixed_depth)
        self.fixed_depth = np.where(self.fixed, fixed_depth, 0.0)
        self.reference = reference_distances(bone_xy, magnitudes, model)
        self.elevation = 0.0
        self._term_cache: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray, np.ndarray] | None] = {}

    def depths(self, signs: np.ndarray) -> np.ndarray:
        return np.where(self.fixed, self.fixed_depth, signs * self.magnitudes)

    def body_axes(self, signs: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The body's left and facing ``(frames, 3)`` for these signs (None: no left and right)."""
        if self.model.lateral.shape[0] == 0:
            return None
        bones = bone_vectors(self.bone_xy, self.depths(signs))
        left = left_axis(bones, self.model)
        return left, facing(bones, self.model, world_up(self.elevation), left)

    def cost(self, signs: np.ndarray, group: np.ndarray | None = None,
             axes: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """The priors per frame. With ``group``, only the terms that flipping those bones
        changes (the rest is the same for either choice, so choosing between the two needs
        only these); ``axes`` (:meth:`body_axes`) then saves working out the body's left
        again when the group does not move it."""
        bones = bone_vectors(self.bone_xy, self.depths(signs))
        w, model = self.weights, self.model
        terms = None if group is None else self._terms(group)
        if terms is None:
            rigid = hinges = sagittal = None
            axes = self.body_axes(signs)
        else:
            rigid, hinges, sagittal = terms
            axes = self.body_axes(signs) if axes is None else axes
        total = w.rigidity * rigidity_cost(bones, model, self.reference, only=rigid)
        if w.lateral and terms is None:
            total = total + w.lateral * lateral_cost(bones, model)
        left, forward = (None, np.zeros(bones.shape[:1] + (3,))) if axes is None else axes
        if w.hinge:
            total = total + w.hinge * hinge_cost(bones, model, forward, only=hinges)
        if w.sagittal:
            total = total + w.sagittal * sagittal_cost(bones, model, left=left, only=sagittal)
        if w.elevation and self.elevation:
            total = total + w.elevation * elevation_cost(bones, model, self.elevation)
        return total

    def _terms(self, group: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The rigid pairs, hinges and sagittal bones that involve ``group``; None when the
        group moves the body's left (then every term changes)."""
        key = tuple(group.tolist())
        if key not in self._term_cache:
            model = self.model
            inside = np.zeros(model.parents.shape[0], bool)
            inside[group] = True
            if model.lateral.shape[0] and np.any(model.lateral[:, inside] != 0):
                self._term_cache[key] = None
            else:
                self._term_cache[key] = (np.flatnonzero(inside[model.rigid_pairs].any(axis=1)),
                                         np.flatnonzero(inside[model.hinge_joints] | inside[model.hinge_children]),
                                         np.flatnonzero(inside[model.sagittal]))
        return self._term_cache[key]


def _prefix_min_plus(steps: np.ndarray) -> np.ndarray:
    """Running min-plus products ``steps[0] ... steps[t]`` of 2x2 matrices ``(frames, 2, 2)``
    for every ``t``, in log2(frames) whole-array steps (the product is associative) instead
    of a loop over frames; the four entries are kept apart because numpy's reductions over
    an axis of two are slow."""
    a, b, c, d = (steps[:, i, j].copy() for i in (0, 1) for j in (0, 1))
    shift = 1
    while shift < a.shape[0]:
        # [p q; r s] (x) [a b; c d] with the earlier product on the left
        p, q, r, t = a[:-shift], b[:-shift], c[:-shift], d[:-shift]
        x, y, z, w = a[shift:], b[shift:], c[shift:], d[shift:]
        a[shift:], b[shift:], c[shift:], d[shift:] = (np.minimum(p + x, q + z), np.minimum(p + y, q + w),
                                                      np.minimum(r + x, t + z), np.minimum(r + y, t + w))
        shift *= 2
    return np.stack([np.stack([a, b], -1), np.stack([c, d], -1)], -2)


def viterbi_two_states(unary: np.ndarray, pair: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Best state sequence ``(frames,)`` for costs ``unary (frames, 2)`` and
    ``pair (frames - 1, 2, 2)`` [from, to], and each frame's min-marginal costs ``(frames, 2)``.

    >>> states, marginals = viterbi_two_states(np.array([[0, 5.0], [1.0, 0], [0, 5.0]]), np.array([[[0, 2.0], [2.0, 0]]] * 2))
    >>> states.tolist(), marginals[1].tolist()
    ([0, 0, 0], [1.0, 4.0])
    """
    unary = np.asarray(unary, np.float64)
    pair = np.asarray(pair, np.float64)
    frames = unary.shape[0]
    forward = np.empty((frames, 2))
    backward = np.zeros((frames, 2))
    forward[0] = unary[0]
    if frames > 1:
        # forward[t] = forward[0] (x) step[1] (x) ... (x) step[t], step[t][i, j] = pair[t-1][i, j] + unary[t][j]
        steps = pair + unary[1:, None, :]
        running = _prefix_min_plus(steps)
        forward[1:] = np.minimum(unary[0][0] + running[:, 0], unary[0][1] + running[:, 1])
        # backward[t] = step[t+1] (x) ... (x) step[frames-1] (x) 0: suffix products, i.e. the
        # prefix products of the transposed steps in reverse order.
        suffix = _prefix_min_plus(np.swapaxes(steps[::-1], 1, 2))
        backward[:-1] = np.minimum(suffix[:, 0], suffix[:, 1])[::-1]
        # Where each state on frame t came from; ties go to state 0, as a loop would.
        came_from = (forward[:-1, 1, None] + pair[:, 1] < forward[:-1, 0, None] + pair[:, 0]).astype(int).tolist()
    states = [0] * frames
    states[-1] = 0 if forward[-1, 0] <= forward[-1, 1] else 1
    for t in range(frames - 1, 0, -1):
        states[t - 1] = came_from[t - 1][states[t]]
    return np.array(states, np.int8), forward + backward


def _moves(parents: np.ndarray, free: np.ndarray) -> list[np.ndarray]:
    """Groups of bones to flip together: each bone, each bone with its descendants, the
    child bones of each branching joint (a pelvis seen mirrored), all."""
    joints = parents.shape[0]
    below = [np.zeros(joints, bool) for _ in range(joints)]
    for joint in range(joints - 1, -1, -1):  # children come after parents
        below[joint][joint] = True
        if parents[joint] >= 0:
            below[parents[joint]] |= below[joint]
    moves, seen = [], set()
    for joint in np.flatnonzero(free):
        for group in (np.array([joint]), np.flatnonzero(below[joint] & free)):
            key = tuple(group.tolist())
            if key not in seen:
                seen.add(key)
                moves.append(group)
    for joint in range(joints):
        siblings = np.flatnonzero((parents == joint) & free)
        key = tuple(siblings.tolist())
        if siblings.size >= 2 and key not in seen:
            seen.add(key)
            moves.append(siblings)
    everything = np.flatnonzero(free)
    if tuple(everything.tolist()) not in seen and everything.size:
        moves.append(everything)
    return moves


def _sweep(clip: _Clip, signs: np.ndarray, moves: list[np.ndarray], user_signs: np.ndarray, lengths: np.ndarray) -> bool:
    changed = False
    axes = clip.body_axes(signs)
    for group in moves:
        flipped = signs.copy()
        flipped[:, group] *= -1
        unary = np.stack([clip.cost(signs, group, axes), clip.cost(flipped, group, axes)], axis=-1)
        pinned = user_signs[:, group]
        unary[:, 0] += HARD * np.any((pinned != 0) & (pinned != signs[:, group]), axis=1)
        unary[:, 1] += HARD * np.any((pinned != 0) & (pinned != flipped[:, group]), axis=1)
        pair = clip.weights.smoothness * smoothness_pair_cost(clip.depths(signs)[:, group], lengths[group])
        states, _ = viterbi_two_states(unary, pair)
        if states.any():
            signs[states == 1] = np.where(np.isin(np.arange(signs.shape[1]), group), -signs[states == 1], signs[states == 1])
            axes = clip.body_axes(signs)
            changed = True
    return changed


def _margins(clip: _Clip, signs: np.ndarray, free: np.ndarray, user_signs: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    margin = np.full(signs.shape, np.inf)
    axes = clip.body_axes(signs)
    for joint in np.flatnonzero(free):
        flipped = signs.copy()
        flipped[:, joint] *= -1
        group = np.array([joint])
        unary = np.stack([clip.cost(signs, group, axes), clip.cost(flipped, group, axes)], axis=-1)
        pinned = user_signs[:, joint] != 0
        unary[pinned, 1] += HARD
        pair = clip.weights.smoothness * smoothness_pair_cost(clip.depths(signs)[:, [joint]], lengths[[joint]])
        _, marginals = viterbi_two_states(unary, pair)
        margin[:, joint] = np.where(pinned, np.inf, marginals[:, 1] - marginals[:, 0])
    return margin


def total_energy(clip: _Clip, signs: np.ndarray, free: np.ndarray, lengths: np.ndarray) -> float:
    """The priors over every frame plus the smoothness between frames: what the solver minimises."""
    depths = clip.depths(signs)[:, free] / np.maximum(lengths[free], 1e-9)
    return float(clip.cost(signs).sum() + clip.weights.smoothness * ((depths[1:] - depths[:-1]) ** 2).sum())


def elevation_doubt(estimate: float) -> str:
    """How the elevation was found, saying so when the legs' estimate fell outside
    ``ELEVATION_LIMITS`` and was held at the limit: legs that lean towards the camera on
    average (their lengths too long for the marks, or a subject that leans) read as a
    camera below the subject, which a hand-held one rarely is, so the level it is held at
    is a doubt, not a finding.

    >>> elevation_doubt(12.0), elevation_doubt(-8.0)
    ('estimated from the legs', 'level: the legs lean 8 deg towards the camera (unsure; set the elevation if the camera looks down)')
    """
    low, high = ELEVATION_LIMITS
    if estimate < low - 1.0:
        return f"level: the legs lean {low - estimate:.0f} deg towards the camera (unsure; set the elevation if the camera looks down)"
    if estimate > high + 1.0:
        return f"held at {high:.0f} deg: the legs lean {estimate:.0f} deg away from the camera (unsure)"
    return "estimated from the legs"


def _descend(clip: _Clip, signs: np.ndarray, moves: list[np.ndarray], user_signs: np.ndarray, lengths: np.ndarray,
             elevation_degrees: float | None) -> tuple[str, int]:
    """Sweep ``signs`` (in place) to a local minimum, re-estimating the elevation between rounds."""
    if elevation_degrees is not None:
        clip.elevation, method, rounds = float(elevation_degrees), "user", 1
    else:
        method, rounds = "estimated from the legs", 3
    sweeps = 0
    for round_ in range(rounds):
        for _ in range(MAX_SWEEPS):
            sweeps += 1
            if not _sweep(clip, signs, moves, user_signs, lengths):
                break
        if method == "user" or round_ == rounds - 1:
            break
        estimate = estimate_elevation(bone_vectors(clip.bone_xy, clip.depths(signs)), clip.model)
        if estimate is None:
            method = "level (no legs to estimate it)"
            break
        method = elevation_doubt(estimate)
        estimate = float(np.clip(estimate, *ELEVATION_LIMITS))
        if abs(estimate - clip.elevation) < 1.0:
            clip.elevation = estimate
            break
        clip.elevation = estimate
    return method, sweeps


def solve_signs(bone_xy: np.ndarray, magnitudes: np.ndarray, model: BodyModel, user_signs: np.ndarray | None = None,
                fixed_depth: np.ndarray | None = None, elevation_degrees: float | None = None,
                weights: PriorWeights = PriorWeights(), start: np.ndarray | None = None) -> SignSolution:
    """Signs for bones ``bone_xy (frames, joints, 2)`` (X right, Y up) with depth magnitudes
    ``(frames, joints)``, in the same units as ``model.lengths``.

    ``user_signs`` (+1 towards the camera, -1 away, 0 free) always win; ``fixed_depth``
    (NaN where free) are depths the user typed. ``elevation_degrees`` None: estimated.
    ``start`` (frames, joints): an earlier solution to start from instead of :data:`STARTS`.
    """
    frames, joints = magnitudes.shape
    parents = model.parents
    user_signs = np.zeros((frames, joints), np.int8) if user_signs is None else np.asarray(user_signs, np.int8)
    fixed_depth = np.full((frames, joints), np.nan) if fixed_depth is None else np.asarray(fixed_depth, np.float64)
    clip = _Clip(bone_xy, magnitudes, model, weights, fixed_depth)
    is_bone = parents >= 0
    free = is_bone & ~clip.fixed.all(axis=0)
    moves = _moves(parents, free)
    lengths = model.lengths
    best = None
    for first in STARTS if start is None else (np.asarray(start, np.int8),):
        trial = _Clip(bone_xy, magnitudes, model, weights, fixed_depth)
        signs = np.where(user_signs != 0, user_signs, first).astype(np.int8)
        signs[:, ~is_bone] = 0
        method, sweeps = _descend(trial, signs, moves, user_signs, lengths, elevation_degrees)
        energy = total_energy(trial, signs, free, lengths)
        if best is None or energy < best[0]:
            best = (energy, trial, signs, method, sweeps)
    _, clip, signs, method, sweeps = best
    for _ in range(LEAN_ROUNDS if model.sagittal.size and model.lateral.shape[0] else 0):
        # Each bone's usual lean off the midplane (an arm held out, a rig's sideways toe),
        # learnt from the clip's own solution, is what the next solve expects of it.
        lean = np.clip(sagittal_lean(bone_vectors(bone_xy, clip.depths(signs)), model), -LEAN_LIMIT, LEAN_LIMIT)
        model = dataclasses.replace(model, sagittal_offset=lean)
        elevation = clip.elevation
        clip = _Clip(bone_xy, magnitudes, model, weights, fixed_depth)
        _, more = _descend(clip, signs, moves, user_signs, lengths, elevation)
        sweeps += more
    if not facing_known(model) and not user_signs.any() and not clip.fixed.any():
        signs = _camera_above(clip, signs, method)
    margin = _margins(clip, signs, free, user_signs, lengths)
    margin[:, ~free] = np.inf
    return SignSolution(signs, margin, clip.elevation, method, sweeps)


def _camera_above(clip: _Clip, signs: np.ndarray, method: str) -> np.ndarray:
    """With no known left the priors cannot tell the body from its mirror image through the
    picture (every sign the other way, the same cost): of the two, the one seen from level
    or above (:data:`ELEVATION_LIMITS`), its legs leaning away from the camera, not towards
    (more than :data:`LEVEL_DEGREES`: seen level, the lean is noise)."""
    elevation = estimate_elevation(bone_vectors(clip.bone_xy, clip.depths(signs)), clip.model)
    if elevation is None or elevation >= -LEVEL_DEGREES:
        return signs
    if method != "user":
        clip.elevation = float(np.clip(-elevation, *ELEVATION_LIMITS))
    return -signs
