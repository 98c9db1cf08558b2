"""The sign solver's precomputed terms and its skipping of settled moves against the priors'
definitions: a slow reference (the costs straight from :mod:`tui_mocap.reconstruction.priors`,
every move re-scored on every sweep, a Viterbi looping over frames) gives the same costs and
the same signs on generated clips."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tui_mocap.annotation.templates import load_template
from tui_mocap.reconstruction import solved_signs
from tui_mocap.reconstruction.priors import (body_model, elevation_cost, facing, hinge_cost, lateral_cost, left_axis,
                                             rigidity_cost, sagittal_cost, smoothness_pair_cost, world_up)
from tui_mocap.reconstruction.solved_signs import HARD, PriorWeights, _Clip, _moves, solve_signs
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse


def generated_clip(seed: int, frames: int, neutral_names: bool = False):
    """Bone vectors of the trotting horse seen from a random side, noisy, with a body model
    (its sides from the names, or with neutral names none known) and a random usual lean."""
    rng = np.random.default_rng(seed)
    view = orthographic_view(trotting_horse(frames=frames, turn_degrees=float(rng.uniform(30, 180))), float(rng.uniform(1.5, 3)),
                             end_names=HORSE_END_NAMES, length_unit=100.0)
    bends = {j.name: j.bend for j in load_template("horse").joints}
    definition = replace(view.definition, joints=tuple(replace(j, bend=bends.get(j.name)) for j in view.definition.joints))
    parents = definition.parents
    bones = view.positions - view.positions[:, np.maximum(parents, 0)]
    bones[:, parents < 0] = 0.0
    bone_xy = bones[..., :2] + rng.normal(0, 0.5, bones[..., :2].shape) * (parents >= 0)[:, None]
    magnitudes = np.abs(bones[..., 2]) * rng.uniform(0.7, 1.3, bones[..., 2].shape)
    lengths = np.where(parents >= 0, np.median(np.linalg.norm(bones, axis=-1), axis=0), 0.0)
    names = [f"j{index}" for index in range(len(parents))] if neutral_names else definition.names
    model = body_model(names, parents, definition.bends, lengths)
    if model.sagittal.size:
        model = replace(model, sagittal_offset=rng.uniform(-0.3, 0.3, model.sagittal.size))
    return bone_xy, magnitudes, model, rng


def reference_depths(clip: _Clip, signs: np.ndarray) -> np.ndarray:
    return np.where(clip.fixed, clip.fixed_depth, signs * clip.magnitudes)


def reference_cost(clip: _Clip, signs: np.ndarray, group: np.ndarray | None = None, axes_signs: np.ndarray | None = None):
    """The priors per frame as the solver defines them: every term, or (``group``) the terms
    that flipping it changes, with the body's axes of ``axes_signs``."""
    model, w = clip.model, clip.weights
    bones = np.concatenate([clip.bone_xy, reference_depths(clip, signs)[..., None]], axis=-1)
    inside = np.zeros(model.parents.shape[0], bool)
    if group is not None:
        inside[group] = True
    moves_left = group is None or (model.lateral.shape[0] and np.any(model.lateral[:, inside] != 0))
    around = bones if moves_left or axes_signs is None else np.concatenate(
        [clip.bone_xy, reference_depths(clip, axes_signs)[..., None]], axis=-1)
    left = left_axis(around, model) if model.lateral.shape[0] else None
    forward = facing(around, model, world_up(clip.elevation), left) if left is not None else np.zeros(bones.shape[:1] + (3,))
    if moves_left:
        rigid = hinges = sagittal = None
    else:
        rigid = np.flatnonzero(inside[model.rigid_pairs].any(axis=1))
        hinges = np.flatnonzero(inside[model.hinge_joints] | inside[model.hinge_children])
        sagittal = np.flatnonzero(inside[model.sagittal])
    total = w.rigidity * rigidity_cost(bones, model, clip.terms.reference, only=rigid)
    if w.lateral and moves_left:
        total = total + w.lateral * lateral_cost(bones, model)
    if w.hinge:
        total = total + w.hinge * hinge_cost(bones, model, forward, only=hinges)
    if w.sagittal:
        total = total + w.sagittal * sagittal_cost(bones, model, left=left, only=sagittal)
    if w.elevation and clip.elevation:
        total = total + w.elevation * elevation_cost(bones, model, clip.elevation)
    return total


def looping_viterbi(unary: np.ndarray, pair: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``unary (frames, 2)``, ``pair (frames - 1, 2, 2)``: best states and min-marginals, frame by frame."""
    frames = unary.shape[0]
    forward, backward = unary.copy(), np.zeros_like(unary)
    came_from = np.zeros((frames, 2), int)
    for t in range(1, frames):
        through = forward[t - 1][:, None] + pair[t - 1]
        came_from[t] = (through[1] < through[0]).astype(int)
        forward[t] = unary[t] + through.min(axis=0)
    for t in range(frames - 2, -1, -1):
        backward[t] = (pair[t] + (unary[t + 1] + backward[t + 1])[None, :]).min(axis=1)
    states = np.zeros(frames, np.int8)
    states[-1] = 0 if forward[-1, 0] <= forward[-1, 1] else 1
    for t in range(frames - 1, 0, -1):
        states[t - 1] = came_from[t][states[t]]
    return states, forward + backward


def reference_sweep(clip, signs, moves, user_signs, lengths) -> bool:
    """Every move scored again on every sweep, from the priors' own functions."""
    changed = False
    for group in moves:
        flipped = signs.copy()
        flipped[:, group] *= -1
        unary = np.stack([reference_cost(clip, signs, group, signs), reference_cost(clip, flipped, group, signs)], axis=-1)
        pinned = user_signs[:, group]
        unary[:, 0] += HARD * np.any((pinned != 0) & (pinned != signs[:, group]), axis=1)
        unary[:, 1] += HARD * np.any((pinned != 0) & (pinned != flipped[:, group]), axis=1)
        pair = clip.weights.smoothness * smoothness_pair_cost(reference_depths(clip, signs)[:, group], lengths[group])
        states, _ = looping_viterbi(unary, pair)
        if states.any():
            signs[states == 1] = np.where(np.isin(np.arange(signs.shape[1]), group), -signs[states == 1], signs[states == 1])
            changed = True
    return changed


def reference_margins(clip, signs, free, user_signs, lengths) -> np.ndarray:
    margin = np.full(signs.shape, np.inf)
    for joint in np.flatnonzero(free):
        flipped = signs.copy()
        flipped[:, joint] *= -1
        group = np.array([joint])
        unary = np.stack([reference_cost(clip, signs, group, signs), reference_cost(clip, flipped, group, signs)], axis=-1)
        pinned = user_signs[:, joint] != 0
        unary[pinned, 1] += HARD
        pair = clip.weights.smoothness * smoothness_pair_cost(reference_depths(clip, signs)[:, [joint]], lengths[[joint]])
        _, marginals = looping_viterbi(unary, pair)
        margin[:, joint] = np.where(pinned, np.inf, marginals[:, 1] - marginals[:, 0])
    return margin


def user_input(rng, magnitudes: np.ndarray, parents: np.ndarray, sign_share: float, typed_share: float):
    bones = parents >= 0
    user = np.where((rng.random(magnitudes.shape) < sign_share) & bones, rng.choice([-1, 1], magnitudes.shape), 0).astype(np.int8)
    typed = np.where((rng.random(magnitudes.shape) < typed_share) & bones & (user == 0),
                     rng.normal(0, 1, magnitudes.shape) * magnitudes, np.nan)
    return user, typed


@pytest.mark.parametrize("neutral_names", [False, True])
@pytest.mark.parametrize("weights", [PriorWeights(), PriorWeights(elevation=1.0, lateral=0.5)])
def test_the_precomputed_costs_are_the_priors_on_random_signs(neutral_names, weights):
    bone_xy, magnitudes, model, rng = generated_clip(3, 25, neutral_names)
    _, typed = user_input(rng, magnitudes, model.parents, 0.0, 0.1)
    clip = _Clip(bone_xy, magnitudes, model, weights, typed)
    clip.elevation = 20.0
    signs = np.where(model.parents >= 0, rng.choice([-1, 1], magnitudes.shape), 0).astype(np.int8)
    assert np.allclose(clip.cost(signs), reference_cost(clip, signs), rtol=1e-10, atol=1e-10)
    signed = clip.terms.signed(signs)
    axes, current = clip.terms.axes(signed), []
    for group in _moves(model.parents, model.parents >= 0):
        flipped = signs.copy()
        flipped[:, group] *= -1
        unary = clip.unary(signed, group, axes, current)
        expected = np.stack([reference_cost(clip, signs, group, signs), reference_cost(clip, flipped, group, signs)])
        # Terms the flip leaves alone may be counted or not: only the difference decides.
        assert np.allclose(unary[1] - unary[0], expected[1] - expected[0], rtol=1e-9, atol=1e-9), group
        pair = smoothness_pair_cost(reference_depths(clip, signs)[:, group], model.lengths[group])
        assert np.allclose(clip.terms.pair_cost(signed, group), np.moveaxis(pair, 0, -1), rtol=1e-12, atol=1e-12)


def test_the_vectorised_viterbi_is_the_loop_on_chains_with_ties():
    rng = np.random.default_rng(5)
    for frames in (1, 2, 3, 9, 40):
        unary = rng.integers(0, 3, (frames, 2)).astype(float)  # small integers: many exact ties
        pair = rng.integers(0, 3, (frames - 1, 2, 2)).astype(float)
        states, marginals = solved_signs.viterbi_two_states(unary, pair)
        expected_states, expected_marginals = looping_viterbi(unary, pair)
        assert states.tolist() == expected_states.tolist()
        assert np.allclose(marginals, expected_marginals)


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 10_000), neutral_names=st.booleans(), sign_share=st.sampled_from([0.0, 0.02]),
       typed_share=st.sampled_from([0.0, 0.03]), elevation=st.sampled_from([None, 10.0]))
def test_the_fast_solver_gives_the_reference_signs_on_generated_clips(seed, neutral_names, sign_share, typed_share, elevation):
    bone_xy, magnitudes, model, rng = generated_clip(seed, 30, neutral_names)
    user, typed = user_input(rng, magnitudes, model.parents, sign_share, typed_share)
    fast = solve_signs(bone_xy, magnitudes, model, user, typed, elevation)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(solved_signs, "_sweep", reference_sweep)
        patch.setattr(solved_signs, "_margins", reference_margins)
        slow = solve_signs(bone_xy, magnitudes, model, user, typed, elevation)
    assert np.array_equal(fast.signs, slow.signs)
    assert (fast.sweeps, fast.elevation_degrees, fast.elevation_method) == (slow.sweeps, slow.elevation_degrees, slow.elevation_method)
    finite = np.isfinite(slow.margin)
    assert np.array_equal(finite, np.isfinite(fast.margin))
    assert np.allclose(fast.margin[finite], slow.margin[finite], rtol=1e-8, atol=1e-8)
