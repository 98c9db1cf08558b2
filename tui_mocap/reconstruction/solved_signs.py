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

from .priors import BodyModel, estimate_elevation, facing_known, sagittal_lean
from .sign_terms import Axes, SignTerms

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
    """The clip's fixed inputs (:class:`.sign_terms.SignTerms`), the camera's elevation and
    which moves are known to change nothing at the signs as they are."""

    def __init__(self, bone_xy, magnitudes, model: BodyModel, weights: PriorWeights, fixed_depth,
                 reference: np.ndarray | None = None):
        self.bone_xy, self.magnitudes, self.model, self.weights = bone_xy, magnitudes, model, weights
        self.terms = SignTerms(bone_xy, magnitudes, model, weights, fixed_depth, reference)
        self.fixed = self.terms.fixed_frames
        self.fixed_depth = np.where(self.fixed, fixed_depth, 0.0)
        self.settled: np.ndarray | None = None  # (moves,) bool, see _sweep

    @property
    def elevation(self) -> float:
        return self.terms.elevation

    @elevation.setter
    def elevation(self, degrees: float) -> None:
        if degrees != self.terms.elevation:
            self.settled = None  # the facing and the elevation prior move with it
        self.terms.elevation = degrees

    def depths(self, signs: np.ndarray) -> np.ndarray:
        return self.terms.depths(signs)

    def cost(self, signs: np.ndarray) -> np.ndarray:
        """The priors per frame."""
        return self.terms.cost(self.terms.signed(signs))

    def unary(self, signed: np.ndarray, group: np.ndarray, axes: Axes | None, current: list[np.ndarray]) -> np.ndarray:
        """``(2, frames)``: the cost of the signs as they are (0) and with ``group`` flipped (1),
        counting only the terms the flip changes when it leaves the body's left alone;
        ``current`` caches the whole cost of the signs for the moves that do not."""
        terms = self.terms.group(group)
        if terms is not None:
            return self.terms.group_unary(signed, terms, axes)
        if not current:
            current.append(self.terms.cost(signed))
        flipped = signed.copy()
        flipped[group] *= self.terms.flip[group]
        return np.stack([current[0], self.terms.cost(flipped)])

    def support(self, moves: list[np.ndarray]) -> np.ndarray:
        """``(moves, joints)``: the bones whose signs each move's choice reads."""
        support = np.ones((len(moves), self.terms.joints), bool)
        for index, group in enumerate(moves):
            terms = self.terms.group(group)
            if terms is not None:
                support[index] = terms.support
        return support


def _prefix_min_plus(steps: np.ndarray) -> None:
    """Running min-plus products ``steps[..., t] ... steps[..., 0]`` of 2x2 matrices
    ``steps (..., 2, 2, frames)`` (in place) for every ``t``, in log2(frames) whole-array
    steps (the product is associative) instead of a loop over frames."""
    shift = 1
    frames = steps.shape[-1]
    through = np.empty(steps.shape[:-3] + (2, 2, 2, frames))
    while shift < frames:
        # (earlier (x) later)[i, j] = min over k of earlier[i, k] + later[k, j]
        now = through[..., : frames - shift]
        np.add(steps[..., :, :, None, :-shift], steps[..., None, :, :, shift:], out=now)
        np.minimum(now[..., :, 0, :, :], now[..., :, 1, :, :], out=steps[..., shift:])
        shift *= 2


def _forward(unary: np.ndarray, pair: np.ndarray) -> np.ndarray:
    """The cheapest cost of each state on each frame from the first frame on, ``(..., 2, frames)``
    for ``unary (..., 2, frames)`` and ``pair (..., 2, 2, frames - 1)``."""
    forward = np.empty(unary.shape)
    forward[..., 0] = unary[..., 0]
    if unary.shape[-1] > 1:
        steps = pair + unary[..., None, :, 1:]  # step[t][i, j] = pair[t-1][i, j] + unary[t][j]
        _prefix_min_plus(steps)
        first = unary[..., :, :1, None]
        forward[..., 1:] = np.minimum(first[..., 0, :, :] + steps[..., 0, :, :], first[..., 1, :, :] + steps[..., 1, :, :])
    return forward


def _backward(unary: np.ndarray, pair: np.ndarray) -> np.ndarray:
    """The cheapest cost after each frame given its state, ``(..., 2, frames)``: suffix
    products, i.e. the prefix products of the transposed steps in reverse order."""
    backward = np.zeros(unary.shape)
    if unary.shape[-1] > 1:
        steps = np.swapaxes(pair + unary[..., None, :, 1:], -3, -2)[..., ::-1].copy()
        _prefix_min_plus(steps)
        backward[..., :-1] = np.minimum(steps[..., 0, :, :], steps[..., 1, :, :])[..., ::-1]
    return backward


def _backtrack(forward: np.ndarray, pair: np.ndarray) -> np.ndarray:
    """The best states ``(..., frames)`` from the forward costs, without a loop over frames:
    on each frame the best predecessor of either state is the same state for both (the
    chain is known there whatever follows: an anchor), or keeps or swaps it, so each
    frame's state is the next anchor's, swapped once per swap in between. Ties go to
    state 0, as a loop would."""
    f0, f1 = forward[..., 0, :], forward[..., 1, :]
    frames = f0.shape[-1]
    from_zero = f1[..., :-1] + pair[..., 1, 0, :] < f0[..., :-1] + pair[..., 0, 0, :]  # the state before a 0
    from_one = f1[..., :-1] + pair[..., 1, 1, :] < f0[..., :-1] + pair[..., 0, 1, :]
    last = f0[..., -1:] > f1[..., -1:]
    value = np.concatenate([from_zero, last], axis=-1)
    ahead = np.concatenate([np.where(from_zero == from_one, np.arange(frames - 1), frames - 1),
                            np.full(last.shape, frames - 1)], axis=-1)
    next_anchor = np.minimum.accumulate(ahead[..., ::-1], axis=-1)[..., ::-1]
    swaps = from_zero & ~from_one
    swaps_after = np.zeros(value.shape, np.int64)  # swaps on this frame and later ones
    swaps_after[..., :-1] = np.cumsum(swaps[..., ::-1], axis=-1)[..., ::-1]
    parity = (swaps_after - np.take_along_axis(swaps_after, next_anchor, axis=-1)) & 1
    return (np.take_along_axis(value, next_anchor, axis=-1) ^ parity.astype(bool)).astype(np.int8)


def best_states(unary: np.ndarray, pair: np.ndarray) -> np.ndarray:
    """The cheapest state sequences ``(..., frames)`` for ``unary (..., 2, frames)`` and
    ``pair (..., 2, 2, frames - 1)`` (:func:`viterbi_two_states` without the marginals)."""
    return _backtrack(_forward(unary, pair), pair)


def viterbi_two_states(unary: np.ndarray, pair: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Best state sequence ``(frames,)`` for costs ``unary (frames, 2)`` and
    ``pair (frames - 1, 2, 2)`` [from, to], and each frame's min-marginal costs ``(frames, 2)``;
    leading axes are separate chains, solved at once.

    >>> states, marginals = viterbi_two_states(np.array([[0, 5.0], [1.0, 0], [0, 5.0]]), np.array([[[0, 2.0], [2.0, 0]]] * 2))
    >>> states.tolist(), marginals[1].tolist()
    ([0, 0, 0], [1.0, 4.0])
    """
    unary = np.moveaxis(np.asarray(unary, np.float64), -1, -2)
    pair = np.moveaxis(np.asarray(pair, np.float64), -3, -1)
    forward = _forward(unary, pair)
    return _backtrack(forward, pair), np.moveaxis(forward + _backward(unary, pair), -2, -1)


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
    """One pass over the moves, each choosing its best keep/flip sequence given the others.
    A move that changed nothing stays settled until a move that changes the signs it reads
    (its support) runs: choosing again would give the same answer, so it is skipped."""
    changed = False
    if clip.settled is None:
        clip.settled = np.zeros(len(moves), bool)
    support = clip.support(moves)
    pinning = [bool(np.any(user_signs[:, group])) for group in moves]
    signed = clip.terms.signed(signs)
    axes, current = clip.terms.axes(signed), []
    for index, group in enumerate(moves):
        if clip.settled[index]:
            continue
        unary = clip.unary(signed, group, axes, current)
        kept = signs[:, group]
        if pinning[index]:
            pinned = user_signs[:, group]
            unary[0] += HARD * np.any((pinned != 0) & (pinned != kept), axis=1)
            unary[1] += HARD * np.any((pinned != 0) & (pinned != -kept), axis=1)
        moved = best_states(unary, clip.terms.pair_cost(signed, group)) == 1
        if not moved.any():
            clip.settled[index] = True
            continue
        signs[np.ix_(moved, group)] = -kept[moved]
        signed[group] = clip.terms.signed(signs[:, group], group)
        current = []
        if clip.terms.on_paths[group].any():  # the body's left moved
            axes = clip.terms.axes(signed)
        clip.settled &= ~support[:, group].any(axis=1)
        changed = True
    return changed


def _margins(clip: _Clip, signs: np.ndarray, free: np.ndarray, user_signs: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Each free bone's extra cost of its other sign on each frame, every bone's chain solved at once."""
    margin = np.full(signs.shape, np.inf)
    joints = np.flatnonzero(free)
    if joints.size == 0:
        return margin
    signed = clip.terms.signed(signs)
    axes, current = clip.terms.axes(signed), []
    unary = np.stack([clip.unary(signed, np.array([joint]), axes, current) for joint in joints])
    pinned = user_signs[:, joints].T != 0  # (bones, frames)
    unary[:, 1] += HARD * pinned
    pair = np.stack([clip.terms.pair_cost(signed, np.array([joint])) for joint in joints])
    forward = _forward(unary, pair)
    marginals = forward + _backward(unary, pair)
    margin[:, joints] = np.where(pinned, np.inf, marginals[:, 1] - marginals[:, 0]).T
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
    reference = clip.terms.reference  # the sibling distances need no signs: worked out once
    is_bone = parents >= 0
    free = is_bone & ~clip.fixed.all(axis=0)
    moves = _moves(parents, free)
    lengths = model.lengths
    best = None
    for number, first in enumerate(STARTS if start is None else (np.asarray(start, np.int8),)):
        # The first start takes the clip built for the reference; each later one a fresh clip.
        trial = clip if number == 0 else _Clip(bone_xy, magnitudes, model, weights, fixed_depth, reference)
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
        clip = _Clip(bone_xy, magnitudes, model, weights, fixed_depth, reference)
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
