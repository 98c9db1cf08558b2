"""Cuts and jumps in the footage: where tracking from one frame to the next means nothing.

A cut (another shot) or a jump (old footage such as Muybridge's that holds each photograph
for a couple of frames, then shows the next one) moves every point at once by more than
the tracker can follow; points tracked across it land on garbage that still looks
confident. Each step between two frames is measured twice, on small grey copies:

- ``change``: the mean absolute grey-level difference after the camera's own motion is
  taken out (a similarity transform fitted to corners followed by Lucas-Kanade), so a pan
  of a hand-held camera is not a jump;
- ``failed``: the share of those corners that fail the forward-backward check;
- ``likeness``: the normalised correlation of the two pictures, blurred, once the better
  of that motion and the best overall shift (phase correlation) is taken out: near 1 for
  one shot, however dim or blurred, near 0 for another place.

A step is a jump when its change is many times the typical change of the steps around
it (the median of the other steps in a window), and above what compression noise gives;
it is a cut when most corners cannot be followed there and back *and* the picture is
unlike the previous one: failing corners alone (a dim, noisy or blurred stretch of one
shot) are no cut, and a cut in dim footage, whose grey levels change little, is found by
its likeness where its change is under ``MIN_CHANGE``.

Measured at 240 pixels wide (tests/test_cuts.py): Muybridge's gallop (540 frames) holds
each photograph for 2-3 frames with changes of 0.0-0.5 grey levels and jumps by 12-30; all
224 new photographs are found and nothing else. A rendered textured trot at 480x270
changes by 1.2-2.5 per step, a spliced-in shot by 11.8 with 80% of corners failing; a
steady 5 px/frame pan stays at 1.5-3.2, about twice its neighbours at most. The same
splice dimmed to 0.15 of its contrast with noise of 4 grey levels changes by 2.1 only, but
its likeness is 0.07 against 0.67-0.77 within either shot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from .lucas_kanade import to_gray

MEASURE_WIDTH = 240  # pixels: steps are measured on copies this wide (cheap, and noise averages out)
CORNERS = 100
ROUND_TRIP_PX = 1.0  # at the measuring size: a corner back further than this failed
JUMP_RATIO = 6.0  # a step's change this many times its neighbours' typical change is a jump
MIN_CHANGE = 3.0  # grey levels: below this nothing is a jump (noise, flicker, compression)
CUT_FAILED = 0.6  # share of corners failing the round trip that makes a cut
CUT_LIKENESS = 0.5  # correlation of the aligned pictures below which they show different places
LIKENESS_WIDTH = 160  # pixels: pictures are compared this wide (noise averages out, shifts stay visible)
WINDOW = 7  # steps around a step that say what is typical there


@dataclass(frozen=True)
class StepChange:
    change: float  # mean |difference| in grey levels after removing the camera's motion
    failed: float  # 0..1 share of corners that failed the forward-backward check (NaN: no corners)
    likeness: float = float("nan")  # correlation of the aligned pictures (NaN: not measured; the change decides)


@dataclass(frozen=True)
class Cut:
    """Tracking must not cross from ``frame - 1`` to ``frame`` (mark-up rows)."""

    frame: int  # the first frame after the cut or jump
    reason: str  # what was measured, in words
    change: float
    typical: float  # the typical change of the steps around it
    failed: float


def _small(image: np.ndarray) -> np.ndarray:
    gray = to_gray(image)
    height, width = gray.shape
    if width > MEASURE_WIDTH:
        gray = cv2.resize(gray, (MEASURE_WIDTH, max(1, round(height * MEASURE_WIDTH / width))), interpolation=cv2.INTER_AREA)
    return cv2.GaussianBlur(gray, (3, 3), 0)


def measure_step(previous: np.ndarray, following: np.ndarray) -> StepChange:
    """How much the picture changes from ``previous`` to ``following`` (images of one size).

    >>> flat = np.full((40, 60), 100, np.uint8)
    >>> measure_step(flat, flat).change, measure_step(flat, flat + 50).change
    (0.0, 50.0)
    """
    a, b = _small(previous), _small(following)
    failed = float("nan")
    warped, valid = a, np.ones(a.shape, bool)
    likeness = best_shift(a, b).correlation
    corners = cv2.goodFeaturesToTrack(a, CORNERS, 0.01, 5)
    if corners is not None and len(corners) >= 3:
        params = dict(winSize=(21, 21), maxLevel=2)
        ahead, ok_ahead, _ = cv2.calcOpticalFlowPyrLK(a, b, corners, None, **params)
        back, ok_back, _ = cv2.calcOpticalFlowPyrLK(b, a, ahead, None, **params)
        round_trip = np.linalg.norm((back - corners).reshape(-1, 2), axis=1)
        ok = (ok_ahead.ravel() == 1) & (ok_back.ravel() == 1) & (round_trip < ROUND_TRIP_PX)
        failed = float(1.0 - ok.mean())
        if ok.sum() >= 6:
            motion, _ = cv2.estimateAffinePartial2D(corners[ok], ahead[ok], method=cv2.RANSAC, ransacReprojThreshold=1.0)
            if motion is not None:
                size = (a.shape[1], a.shape[0])
                warped = cv2.warpAffine(a, motion, size, flags=cv2.INTER_LINEAR)
                valid = cv2.warpAffine(np.ones(a.shape, np.uint8), motion, size, flags=cv2.INTER_NEAREST) > 0
                likeness = max(likeness, correlation(warped, b, valid))
    difference = np.abs(warped.astype(np.float32) - b.astype(np.float32))[valid]
    return StepChange(float(difference.mean()) if difference.size else 0.0, failed, likeness)


def measure_steps(frames: Callable[[int], np.ndarray] | Sequence[np.ndarray], numbers: Sequence[int]) -> list[StepChange]:
    """The change of each step ``numbers[i - 1] -> numbers[i]`` (one fewer than ``numbers``);
    each frame is read once."""
    get = frames if callable(frames) else frames.__getitem__
    steps = []
    previous = None
    for number in numbers:
        current = get(int(number))
        if previous is not None:
            steps.append(measure_step(previous, current))
        previous = current
    return steps


def typical_changes(changes: np.ndarray, window: int = WINDOW) -> np.ndarray:
    """Each step's typical change around it: the median of the other steps in a ``window``
    centred on it (a step is not compared with itself).

    >>> typical_changes(np.array([0.1, 0.1, 20.0, 0.1, 0.2, 19.0, 0.1])).round(2).tolist()
    [0.1, 0.15, 0.1, 0.15, 0.1, 0.15, 0.2]
    """
    count, half = changes.size, window // 2
    typical = np.zeros(count)
    for i in range(count):
        others = np.concatenate([changes[max(0, i - half):i], changes[i + 1:i + half + 1]])
        typical[i] = float(np.median(others)) if others.size else np.nan
    return typical


def find_cuts(steps: Sequence[StepChange], numbers: Sequence[int]) -> list[Cut]:
    """Cuts and jumps among the steps between consecutive ``numbers`` (``len(steps) ==
    len(numbers) - 1``), in order of time.

    >>> held = [StepChange(0.1, 0.0), StepChange(0.1, 0.0), StepChange(21.0, 0.4), StepChange(0.2, 0.0)]
    >>> [(c.frame, round(c.typical, 2)) for c in find_cuts(held, [10, 11, 12, 13, 14])]
    [(13, 0.1)]
    >>> [c.frame for c in find_cuts([StepChange(8.0, 0.9)], [4, 5])]
    [5]
    >>> find_cuts([StepChange(8.0, 0.1)], [4, 5])  # one step alone: nothing to call it a jump against
    []
    >>> find_cuts([StepChange(8.0, 0.9, likeness=0.95)], [4, 5])  # corners lost, but the same picture
    []
    """
    if not steps:
        return []
    typical = typical_changes(np.array([s.change for s in steps]))
    cuts = []
    for i, step in enumerate(steps):
        frame = int(numbers[i + 1])
        failed = step.failed if np.isfinite(step.failed) else 0.0
        if np.isfinite(step.likeness):  # the picture's likeness says whether it changed, however dim
            changed = step.likeness < CUT_LIKENESS
        else:
            changed = step.change >= MIN_CHANGE
        if failed >= CUT_FAILED and changed:
            reason = f"a cut: {failed:.0%} of the picture's corners cannot be followed there and back"
        elif np.isfinite(typical[i]) and step.change >= MIN_CHANGE and step.change >= JUMP_RATIO * typical[i]:
            reason = (f"a jump: the picture changes by {step.change:.1f} grey levels, "
                      f"{step.change / max(typical[i], 1e-3):.0f} times the frames around it")
        else:
            continue
        cuts.append(Cut(frame, reason, step.change, float(typical[i]), step.failed))
    return cuts


def cuts_in(frames: Callable[[int], np.ndarray] | Sequence[np.ndarray], numbers: Sequence[int]) -> list[Cut]:
    """Measure and find the cuts between consecutive ``numbers`` (the slow part: it reads every frame)."""
    return find_cuts(measure_steps(frames, numbers), numbers)


@dataclass(frozen=True)
class Likeness:
    """How one picture matches the next once shifted: ``following`` looks like ``previous``
    moved by ``shift`` (x, y pixels of the pictures given)."""

    shift: tuple[float, float]
    correlation: float  # normalised correlation of the overlap after the shift, -1..1


def correlation(first: np.ndarray, second: np.ndarray, where: np.ndarray | None = None) -> float:
    """Normalised correlation of two pictures of one size over the pixels ``where`` (all by
    default): 1 for the same picture at any brightness and contrast, 0 for unrelated ones.

    >>> ramp = np.tile(np.arange(20, dtype=np.float32), (10, 1))
    >>> round(correlation(ramp, 0.2 * ramp + 7), 6), round(correlation(ramp, -ramp), 6)
    (1.0, -1.0)
    """
    a, b = first.astype(np.float64), second.astype(np.float64)
    if where is not None:
        a, b = a[where], b[where]
    a, b = a - a.mean(), b - b.mean()
    norm = float(np.sqrt((a * a).sum() * (b * b).sum()))
    return float((a * b).sum() / norm) if norm > 1e-9 else 0.0


def likeness_picture(picture: np.ndarray, allowed: np.ndarray | None = None, width: int = LIKENESS_WIDTH) -> np.ndarray:
    """A small blurred float copy of ``picture`` (grey or BGR) at ``width`` pixels wide at
    most, for :func:`shift_likeness`; pixels where ``allowed`` (uint8, the picture's size)
    is 0 are filled with the mean grey of the others.

    >>> likeness_picture(np.zeros((90, 320), np.uint8)).shape
    (45, 160)
    """
    grey = to_gray(picture)
    height, full_width = grey.shape
    factor = min(1.0, width / full_width)
    size = (max(int(round(full_width * factor)), 8), max(int(round(height * factor)), 8))
    small = cv2.GaussianBlur(cv2.resize(grey, size, interpolation=cv2.INTER_AREA).astype(np.float32), (0, 0), 1.0)
    if allowed is not None:
        keep = cv2.resize(allowed, size, interpolation=cv2.INTER_NEAREST) > 0
        small[~keep] = float(small[keep].mean()) if keep.any() else float(small.mean())
    return small


def shift_likeness(previous: np.ndarray, following: np.ndarray, factor: float = 1.0) -> Likeness:
    """The overall shift from ``previous`` to ``following`` (two :func:`likeness_picture`
    copies) by phase correlation, in pixels of a picture ``1 / factor`` times theirs, and
    how alike they are after it."""
    size = (previous.shape[1], previous.shape[0])
    (dx, dy), _ = cv2.phaseCorrelate(previous, following, cv2.createHanningWindow(size, cv2.CV_32F))
    move = np.float32([[1, 0, dx], [0, 1, dy]])
    moved = cv2.warpAffine(previous, move, size, flags=cv2.INTER_LINEAR)
    valid = cv2.warpAffine(np.ones(previous.shape, np.uint8), move, size, flags=cv2.INTER_NEAREST) > 0
    likeness = correlation(moved, following, valid) if valid.sum() >= 16 else 0.0
    return Likeness((float(dx) / factor, float(dy) / factor), likeness)


def best_shift(previous: np.ndarray, following: np.ndarray, allowed: np.ndarray | None = None,
               width: int = LIKENESS_WIDTH) -> Likeness:
    """The overall shift from ``previous`` to ``following`` (pictures of one size) by phase
    correlation at ``width`` pixels wide, and how alike they are after it; pixels where
    ``allowed`` (uint8) is 0 are left out.

    >>> rng = np.random.default_rng(0)
    >>> scene = cv2.GaussianBlur(rng.normal(0, 1, (200, 300)).astype(np.float32), (0, 0), 3)
    >>> scene = (100 + 2 * scene / scene.std()).astype(np.uint8)  # dim and flat
    >>> match = best_shift(scene[20:180, 20:260], scene[20:180, 26:266])
    >>> [round(v) for v in match.shift], match.correlation > 0.9
    ([-6, 0], True)
    >>> best_shift(scene[20:180, 20:260], np.ascontiguousarray(scene[180:20:-1, 260:20:-1])).correlation < 0.5
    True
    """
    a, b = likeness_picture(previous, allowed, width), likeness_picture(following, allowed, width)
    return shift_likeness(a, b, a.shape[1] / previous.shape[1])
