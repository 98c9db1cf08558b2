"""Pre-labelling a project's mark-up: the points the user placed teach the learner, and
every joint the user has not placed gets a suggestion (with its confidence): on frames
with none of the user's points every joint, on frames with some the others, solved around
the user's; in one undoable edit; nothing the user placed is changed."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..annotation.history import Edit, array_edit
from ..annotation.markup import Markup, PointSource, Visibility
from .learners import LearntModel, chosen_method, predict_any, train_any
from .model import LearningError, Progress, no_progress, least_sure
from .model_cache import read_model, training_signature, write_model

ReadFrame = Callable[[int], np.ndarray | None]
REVIEW_BELOW = 0.5  # predicted points less sure than this are flagged on the timeline
# The mark-up's record of the points the learner predicted, by row, so that they can be told
# from the tracker's suggestions (both are suggestions to the reconstruction). A point counts
# as predicted while it is a suggestion still where the learner put it: an undo, a move or a
# later track leaves the record stale but never wrong.
PREDICTED_KEY = "prelabel_predicted"
SAME_POINT_PX = 1e-3  # the record keeps 3 decimals
# The record's JSON is kept in markup.npz at 4 bytes a character and written with every save:
# rows beyond this many characters (about 20,000 points) read as tracked. Each recorded point
# costs up to 22 characters, each other joint of its row 6 ("null, ").
RECORDED_CHARS = 400_000
POINT_CHARS, EMPTY_CHARS, ROW_CHARS = 22, 6, 12
TRAINING_SHARE = {"patches": 0.2, "network": 0.8}  # of the progress bar, by learner


@dataclass(frozen=True)
class PrelabelPlan:
    names: list[str]
    parents: np.ndarray
    learn_frames: np.ndarray  # rows the user placed points on
    predict_frames: np.ndarray  # rows with a joint to fill (see open_joints)
    points: np.ndarray  # (learn frames, joints, 2) the user's visible points, NaN elsewhere
    fixed: np.ndarray  # (predict frames, joints, 2) the points there that count and are seen (held_points), NaN elsewhere
    fillable: np.ndarray  # (predict frames, joints) the joints a run fills there (see open_joints)


@dataclass(frozen=True)
class PrelabelResult:
    frames: np.ndarray  # the rows predicted
    points: np.ndarray  # (rows, joints, 2)
    confidence: np.ndarray  # (rows, joints)
    skipped: list[int]  # rows whose image could not be read or is not the size of those learnt from
    model: LearntModel
    reused: bool = False  # the model came from the cache: it learnt from these labels before


class PrelabelCancelled(Exception):
    """The user stopped the learner; nothing was changed."""


def users_points(markup: Markup) -> np.ndarray:
    """(frames, joints) the point was placed by the user and is seen where it is."""
    return markup.present & (markup.source == PointSource.USER) & (markup.visibility == Visibility.VISIBLE)


def open_joints(markup: Markup) -> np.ndarray:
    """(frames, joints) what a run may fill: no point (never placed, or marked absent: the
    mark-up does not tell them apart, and tracking fills both too), or a suggestion; never a
    point of the user's, seen or hidden."""
    return (~markup.present | markup.suggested) & (markup.source != PointSource.USER)


def held_points(markup: Markup) -> np.ndarray:
    """(frames, joints) the points a run holds where they are: they count (placed or
    accepted) and are seen."""
    return markup.used & (markup.visibility == Visibility.VISIBLE)


def plan_prelabel(markup: Markup, frames: Sequence[int] | None = None) -> PrelabelPlan:
    """What to learn from and what to predict (``frames`` limits the prediction): every
    frame with a joint to fill, the points there that count (the user's and the accepted
    ones, seen) held where they are."""
    placed = users_points(markup)
    learn = np.flatnonzero(placed.any(axis=1))
    chosen = np.zeros(markup.frame_count, bool)
    chosen[list(frames) if frames is not None else slice(None)] = True
    fillable = open_joints(markup)
    predict_frames = np.flatnonzero(fillable.any(axis=1) & chosen)
    points = np.where(placed[learn][..., None], markup.points[learn], np.nan)
    fixed = np.where(held_points(markup)[predict_frames][..., None], markup.points[predict_frames], np.nan)
    names = markup.skeleton.names
    if len(names) < 2:
        raise LearningError("the skeleton has one joint: build the skeleton (b) before learning")
    if predict_frames.size == 0:
        raise LearningError("every joint of every frame is placed or accepted: nothing to pre-label")
    return PrelabelPlan(names, markup.skeleton.parents, learn, predict_frames, points, fixed, fillable[predict_frames])


def run_prelabel(plan: PrelabelPlan, read_frame: ReadFrame, progress: Progress = no_progress,
                 cache_folder: Path | None = None, method: str = "auto") -> PrelabelResult:
    """Learn and predict (it only reads, but for the model's cache; it may run off the UI
    thread). ``progress`` may raise :class:`PrelabelCancelled` to stop. With ``cache_folder``
    the model learnt from the same labels and frames is reused, and a new one kept there; a
    network learns on from the one kept there when the labels changed. ``method`` is the
    learner (see :func:`~.learners.chosen_method`)."""
    method = chosen_method(method)
    share = TRAINING_SHARE[method]
    learnt = {}  # row -> image: a frame labelled in part is learnt from and predicted, read once
    for row in plan.learn_frames.tolist():
        learnt[row] = read_frame(row)
        if learnt[row] is None:
            raise LearningError(f"cannot read the image of frame {row + 1}, which has your points")
    model, reused = _cached_or_trained(plan, list(learnt.values()), progress, cache_folder, method)
    done, points, confidence, skipped = [], [], [], []
    for n, row in enumerate(plan.predict_frames):
        image = learnt[int(row)] if int(row) in learnt else read_frame(int(row))
        if image is None or image.shape[:2] != tuple(model.frame_shape):
            skipped.append(int(row))  # unreadable, or not the size of the frames learnt from
            continue
        found = predict_any(model, image, plan.fixed[n])
        done.append(int(row))
        points.append(found.points)
        # Only the joints a run fills may send the user to a frame (N): not a hidden point of theirs.
        confidence.append(np.where(plan.fillable[n], found.confidence, 1.0))
        progress(share + (1.0 - share) * (n + 1) / len(plan.predict_frames), "pre-labelling")
    joints = len(plan.names)
    return PrelabelResult(np.array(done, np.int64), np.array(points).reshape(-1, joints, 2),
                          np.array(confidence, np.float32).reshape(-1, joints), skipped, model, reused)


def _cached_or_trained(plan: PrelabelPlan, images: list[np.ndarray], progress: Progress,
                       cache_folder: Path | None, method: str) -> tuple[LearntModel, bool]:
    """The model kept in the cache for these labels (and True), else one learnt now."""
    signature = training_signature(plan.names, plan.parents, images, plan.points, method)
    model = read_model(cache_folder, signature, method) if cache_folder is not None else None
    share = TRAINING_SHARE[method]
    if model is not None:
        progress(share, "the model learnt from these labels before")
        return model, True
    previous = read_model(cache_folder, None, "network") if cache_folder is not None and method == "network" else None
    model = train_any(plan.names, plan.parents, images, plan.points, lambda f, what: progress(share * f, what), method,
                      previous)
    if cache_folder is not None:
        try:
            write_model(cache_folder, signature, model)
        except OSError:
            pass  # the cache only saves time: a project on a full or read-only disk learns again next time
    return model, False


def fill_predicted(markup: Markup, result: PrelabelResult) -> Edit:
    """Store predictions as suggestions (one undo step): only where a joint has no point or
    a suggestion already; the user's points and accepted ones stay as they are. The least
    sure are flagged for review, so the timeline shows which frames to look at."""
    predicted = np.zeros(markup.frame_count, bool)
    predicted[result.frames] = True
    points = np.full_like(markup.points, np.nan)
    points[result.frames] = result.points
    confidence = np.zeros_like(markup.confidence)
    confidence[result.frames] = result.confidence
    open_ = predicted[:, None] & open_joints(markup)
    # The whole mark-up as the edit's region: the history stores slices, not lists of rows.
    region = (slice(None), slice(None))
    markup.extra[PREDICTED_KEY] = predicted_record(markup, result, open_)
    return array_edit(markup, f"pre-label {len(result.frames)} frames", {
        "points": (region, np.where(open_[..., None], points, markup.points)),
        "source": (region, np.where(open_, int(PointSource.SUGGESTED), markup.source)),
        "confidence": (region, np.where(open_, confidence, markup.confidence)),
        "visibility": (region, np.where(open_, int(Visibility.VISIBLE), markup.visibility)),
        "review": (region, np.where(open_, confidence < REVIEW_BELOW, markup.review)),
    })


def frames_to_label(result: PrelabelResult, count: int) -> list[int]:
    """The predicted rows the model is least sure of, least sure first."""
    if result.frames.size == 0:
        return []
    return [int(result.frames[i]) for i in least_sure(result.confidence, count)]


def predicted_record(markup: Markup, result: PrelabelResult, filled: np.ndarray) -> dict:
    """The record of predicted points after a run filled ``filled`` (frames, joints): this
    run's points there, and the earlier runs' where they still stand; under ``replaced``, the
    earlier run's points this run put others over, so that undoing this run finds them again.

    >>> from ..annotation.markup import empty_markup
    >>> from ..annotation.skeleton_definition import JointSpec, SkeletonDefinition
    >>> m = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 2)
    >>> r = PrelabelResult(np.array([1]), np.ones((1, 2, 2)), np.ones((1, 2)), [], None)
    >>> predicted_record(m, r, np.array([[False, False], [True, False]]))
    {'rows': [1], 'points': [[[1.0, 1.0], None]]}
    """
    standing = np.where(predicted_points(markup)[..., None], markup.points, np.nan)
    points = standing.copy()
    points[result.frames] = np.where(filled[result.frames][..., None], result.points, points[result.frames])
    overwritten = np.zeros(filled.shape, bool)
    overwritten[result.frames] = filled[result.frames]
    replaced = np.where((overwritten & np.isfinite(standing).all(axis=-1))[..., None], standing, np.nan)
    held = np.isfinite(points).all(axis=-1)
    held_before = np.isfinite(replaced).all(axis=-1)
    this_run = np.zeros(len(points), bool)
    this_run[result.frames] = True
    # This run's rows first, then the earlier ones still standing, as many as the record holds.
    any_held = held.any(axis=1)
    rows = np.concatenate([np.flatnonzero(any_held & this_run), np.flatnonzero(any_held & ~this_run)])
    joints = held.shape[1]
    cost = _record_chars(held[rows].sum(axis=1), joints)
    if held_before.any():
        cost = cost + _record_chars(held_before[rows].sum(axis=1), joints)
    rows = np.sort(rows[np.cumsum(cost) <= RECORDED_CHARS])
    record: dict = {"rows": rows.tolist(), "points": _as_json(points[rows])}
    if held_before[rows].any():
        record["replaced"] = _as_json(replaced[rows])
    return record


def _record_chars(points_per_row: np.ndarray, joints: int) -> np.ndarray:
    return POINT_CHARS * points_per_row + EMPTY_CHARS * (joints - points_per_row) + ROW_CHARS


def _as_json(points: np.ndarray) -> list:
    return [[[round(x, 3), round(y, 3)] if np.isfinite(x) and np.isfinite(y) else None for x, y in row]
            for row in points.tolist()]


def _matches(markup: Markup, rows: np.ndarray, points: np.ndarray) -> np.ndarray:
    return (np.linalg.norm(markup.points[rows] - points, axis=-1) <= SAME_POINT_PX) & markup.suggested[rows]


def predicted_points(markup: Markup) -> np.ndarray:
    """(frames, joints) the point is a suggestion the learner made, still where it put it."""
    found = np.zeros(markup.points.shape[:2], bool)
    for layer in ("points", "replaced"):
        rows, points = _recorded(markup, layer=layer)
        if rows.size:
            found[rows] |= _matches(markup, rows, points)
    return found


def predicted_in_row(markup: Markup, row: int) -> np.ndarray:
    """(joints,) :func:`predicted_points` of one row, reading only that row's record."""
    found = np.zeros(markup.points.shape[1], bool)
    record = markup.extra.get(PREDICTED_KEY)
    if not isinstance(record, dict) or not isinstance(record.get("rows"), list) or row not in record["rows"]:
        return found
    for layer in ("points", "replaced"):
        rows, points = _recorded(markup, [record["rows"].index(row)], layer)
        if rows.size:
            found |= _matches(markup, rows, points)[0]
    return found


def _recorded(markup: Markup, entries: list[int] | None = None, layer: str = "points") -> tuple[np.ndarray, np.ndarray]:
    """The record's rows and ``(rows, joints, 2)`` points of ``layer`` (NaN: not predicted)
    that fit this mark-up (``entries``: only those of the record); none when it was written for
    other joints or has no such layer."""
    none = np.zeros(0, np.int64), np.zeros((0, markup.points.shape[1], 2))
    record = markup.extra.get(PREDICTED_KEY)
    if not isinstance(record, dict):
        return none
    try:
        if layer not in record:
            return none
        rows_listed, points_listed = list(record.get("rows", [])), list(record.get(layer, []))
        if entries is not None:
            rows_listed, points_listed = [rows_listed[e] for e in entries], [points_listed[e] for e in entries]
        rows = np.asarray(rows_listed, np.int64).reshape(-1)
        points = np.array([[(np.nan, np.nan) if p is None else p for p in row] for row in points_listed], np.float64)
    except (TypeError, ValueError, IndexError):
        return none  # a record another version wrote differently: nothing reads as predicted
    if rows.size == 0 or points.shape != (rows.size, markup.points.shape[1], 2):
        return none  # the skeleton changed since: the record speaks of other joints
    keep = (rows >= 0) & (rows < markup.frame_count)
    return rows[keep], points[keep]
