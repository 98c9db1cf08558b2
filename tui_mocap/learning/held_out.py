"""What the labelled frames teach about matching when each is held out: every labelled frame is
matched with the patches of the other frames alone, in its own body's frame. For each part the
patch size whose best match lands nearest the label wins (a part with little to show, a tail
base on a dark body, needs more of its setting than one with a clear shape of its own, an ear),
and the best match a miss away from the label is a confuser: a patch that looks like the part
where it is not."""

from __future__ import annotations

import numpy as np

from .body_frame import body_affine, warp
from .exemplars import BodyFrames, cut_patches, odd, window_scores
from .peaks import peak_candidates
from .spatial import learn_spatial, solve_tree

CONFUSERS_PER_FRAME = 1  # of each labelled frame, each way round
CANDIDATE_WEIGHTS = (10.0, 20.0, 40.0, 80.0)  # the parts' correlations against the bones' costs
CANDIDATE_RATIOS = (0.14, 0.2, 0.28, 0.4)  # patch sides over the pose's size
MISS_RATIO = 0.1  # of the pose's size: an error past this counts as this much (a miss is a miss)
MISS_SHARE = 0.1  # what a placement's mean error (capped at a miss) weighs beside its misses


def body_crops(frames: BodyFrames, crop: tuple[int, int], origin: np.ndarray, back_to_front: bool = False
               ) -> list[np.ndarray]:
    """Each labelled frame turned into its own body's frame (or, ``back_to_front``, into the
    frame of the body facing the other way)."""
    turned = np.pi if back_to_front else 0.0
    return [warp(fine, body_affine(at, float(angle) + turned, 1.0, origin), crop)
            for fine, at, angle in zip(frames.fines, frames.centres, frames.angles)]


def held_out_scores(frames: BodyFrames, crops: list[np.ndarray], windows: np.ndarray, origin: np.ndarray,
                    half: int, part: int, back_to_front: bool = False) -> list[tuple[np.ndarray, np.ndarray] | None]:
    """Per labelled frame, ``part``'s score map over its window with that frame's own patches
    left out, and where its label lies in the window (``crops`` from :func:`body_crops`, turned
    back to front or not); None where it is not labelled or no other frame has it."""
    patches, sources = cut_patches(frames, part, half, turns=(0.0,))
    found: list[tuple[np.ndarray, np.ndarray] | None] = []
    for frame, body in enumerate(crops):
        offset = -frames.offsets[frame, part] if back_to_front else frames.offsets[frame, part]
        truth = origin + offset - windows[part, :2]
        others = patches[sources != frame]
        found.append((window_scores(body, windows[part], half, others), truth)
                     if np.isfinite(truth).all() and len(others) else None)
    return found


def held_out_errors(frames: BodyFrames, windows: np.ndarray, crop: tuple[int, int], origin: np.ndarray,
                    half: int) -> np.ndarray:
    """(frames, parts) how far (fine px) each label's best match lies from it when its own
    frame's patches are left out; NaN where the part is not labelled or no other frame has it."""
    parts = frames.offsets.shape[1]
    errors = np.full((len(frames.fines), parts), np.nan)
    crops = body_crops(frames, crop, origin)
    for part in range(parts):
        for frame, found in enumerate(held_out_scores(frames, crops, windows, origin, half, part)):
            if found is not None:
                scores, truth = found
                y, x = np.unravel_index(int(np.argmax(scores)), scores.shape)
                errors[frame, part] = float(np.hypot(x - truth[0], y - truth[1]))
    return errors


def confusers(frames: BodyFrames, windows: np.ndarray, crop: tuple[int, int], origin: np.ndarray,
              halves: np.ndarray, size: float) -> list[np.ndarray]:
    """Per part, ``(k, side, side)`` patches of the labelled frames' bodies where the part's
    best held-out match lies a miss or more from its label, in the body's frame and in that of
    the body read back to front (what a frame facing the other way offers in the part's window)."""
    miss = MISS_RATIO * size * frames.scale
    found: list[np.ndarray] = []
    turned = [(body_crops(frames, crop, origin, back), back) for back in (False, True)]
    for part, half in enumerate(int(h) for h in halves):
        patches = []
        for crops, back in turned:
            for frame, held in enumerate(held_out_scores(frames, crops, windows, origin, half, part, back)):
                if held is None:
                    continue
                scores, truth = held
                ys, xs = np.mgrid[:scores.shape[0], :scores.shape[1]]
                away = np.hypot(xs - truth[0], ys - truth[1]) >= miss
                for _ in range(CONFUSERS_PER_FRAME):
                    if not away.any():
                        break
                    y, x = np.unravel_index(int(np.argmax(np.where(away, scores, -np.inf))), scores.shape)
                    cx, cy = x + int(windows[part, 0]), y + int(windows[part, 1])
                    patches.append(crops[frame][cy - half:cy + half + 1, cx - half:cx + half + 1])
                    away &= np.hypot(xs - x, ys - y) >= miss
        side = 2 * half + 1
        found.append(np.stack(patches).astype(np.float32) if patches else np.zeros((0, side, side), np.float32))
    return found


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


def chosen_unary_weight(frames: BodyFrames, windows: np.ndarray, crop: tuple[int, int], origin: np.ndarray,
                        halves: np.ndarray, size: float, parents: np.ndarray, partners: np.ndarray,
                        candidates: int, headings: np.ndarray, default: float) -> float:
    """How much the parts' correlations weigh against the bones' costs, of
    :data:`CANDIDATE_WEIGHTS`: each labelled frame's parts placed by the tree learnt from the
    other frames, on their held-out score maps, and the weight with the fewest misses (then the
    least mean error, capped at a miss) kept; ``default`` when fewer than three frames can be
    held out against the others."""
    usable = np.isfinite(frames.offsets).all(axis=(1, 2))
    if usable.sum() < 3:
        return default
    crops = body_crops(frames, crop, origin)
    parts = frames.offsets.shape[1]
    held = [held_out_scores(frames, crops, windows, origin, int(halves[part]), part) for part in range(parts)]
    miss = MISS_RATIO * size * frames.scale
    costs = np.zeros(len(CANDIDATE_WEIGHTS))
    for frame in np.flatnonzero(usable):
        others = usable.copy()
        others[frame] = False
        # Body-frame offsets are the labels turned, so the tree learnt from them is the one in the crop.
        spatial = learn_spatial(frames.offsets[others], parents, partners)
        found = [peak_candidates(held[part][frame][0], candidates) for part in range(parts)]
        truth = origin + frames.offsets[frame]
        points = [(xy + windows[part, :2]).astype(np.float64) for part, (xy, _) in enumerate(found)]
        for w, weight in enumerate(CANDIDATE_WEIGHTS):
            picked = solve_tree(spatial, points, [-weight * values for _, values in found], headings).picked
            error = np.linalg.norm(np.array([points[p][k] for p, k in enumerate(picked)]) - truth, axis=1)
            costs[w] += (error > miss).sum() + MISS_SHARE * np.minimum(error, miss).sum() / miss
    return float(CANDIDATE_WEIGHTS[int(np.argmin(costs))])

