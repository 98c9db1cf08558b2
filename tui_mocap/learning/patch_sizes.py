"""Each part's patch size chosen by the labels themselves: every labelled frame is matched with
the patches of the other frames alone, in its own body's frame, and for each part the size
whose best match lands nearest the label wins. A part with little to show (a tail base on a
dark body) needs more of its setting than one with a clear shape of its own (an ear)."""

from __future__ import annotations

import numpy as np

from .body_frame import body_affine, warp
from .exemplars import BodyFrames, cut_patches, odd, window_scores

CANDIDATE_RATIOS = (0.14, 0.2, 0.28, 0.4)  # patch sides over the pose's size
MISS_RATIO = 0.1  # of the pose's size: an error past this counts as this much (a miss is a miss)


def held_out_errors(frames: BodyFrames, windows: np.ndarray, crop: tuple[int, int], origin: np.ndarray,
                    half: int) -> np.ndarray:
    """(frames, parts) how far (fine px) each label's best match lies from it when its own
    frame's patches are left out; NaN where the part is not labelled or no other frame has it."""
    parts = frames.offsets.shape[1]
    errors = np.full((len(frames.fines), parts), np.nan)
    crops = [warp(fine, body_affine(at, float(angle), 1.0, origin), crop)
             for fine, at, angle in zip(frames.fines, frames.centres, frames.angles)]
    for part in range(parts):
        patches, sources = cut_patches(frames, part, half, turns=(0.0,))
        for frame, body in enumerate(crops):
            truth = origin + frames.offsets[frame, part]
            others = patches[sources != frame]
            if not np.isfinite(truth).all() or not len(others):
                continue
            scores = window_scores(body, windows[part], half, others)
            y, x = np.unravel_index(int(np.argmax(scores)), scores.shape)
            errors[frame, part] = float(np.hypot(x + windows[part, 0] - truth[0], y + windows[part, 1] - truth[1]))
    return errors


def chosen_halves(frames: BodyFrames, windows: np.ndarray, crop: tuple[int, int], origin: np.ndarray,
                  size: float) -> np.ndarray | None:
    """(parts,) half a patch's side for each part, the size of :data:`CANDIDATE_RATIOS` with the
    least mean held-out error (each error capped at a miss; the smaller size on a tie); None
    when fewer than two frames can be held out against each other. ``windows`` must leave room
    for the largest size."""
    if len(frames.fines) < 2:
        return None
    halves = np.array([odd(ratio * size * frames.scale) // 2 for ratio in CANDIDATE_RATIOS])
    miss = MISS_RATIO * size * frames.scale
    costs = []
    for half in halves:
        errors = held_out_errors(frames, windows, crop, origin, int(half))
        with np.errstate(invalid="ignore"):
            costs.append(np.nanmean(np.minimum(errors, miss), axis=0))
    costs = np.nan_to_num(np.array(costs), nan=np.inf)  # (sizes, parts)
    return halves[np.argmin(costs, axis=0)]


def largest_half(size: float, scale: float) -> int:
    """Half the side of the largest candidate patch, which the search windows must leave room for."""
    return odd(max(CANDIDATE_RATIOS) * size * scale) // 2
