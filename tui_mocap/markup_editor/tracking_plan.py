"""Which frames the tracker fills, from which of the user's points.

For each joint, the frames where the user placed it are its anchors. Between two anchors
the joint is tracked from both and blended; after the last anchor it is tracked forward
to the end of the clip, before the first one backward to the start. Joints sharing the
same pair of anchors are tracked together, in one call.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..annotation.markup import Markup, PointSource
from ..tracking.cuts import Cut, cuts_in
from ..tracking.tracker import track_between, track_forward


@dataclass(frozen=True)
class Span:
    """Track ``joints`` from ``start``'s points towards ``stop``; with ``between`` from
    both ends (``start < stop``, both anchors), otherwise in one direction, ``stop``
    exclusive (``stop < start``: backwards in time)."""

    start: int
    stop: int
    joints: tuple[int, ...]
    between: bool


@dataclass(frozen=True)
class TrackingPlan:
    spans: tuple[Span, ...]
    points: np.ndarray  # (frames, joints, 2) the user's points the spans start from (a copy)
    frame_count: int

    @property
    def points_from(self) -> np.ndarray:
        """(frames, joints) the joint is tracked into this frame by some span."""
        covered = np.zeros(self.points.shape[:2], bool)
        for span in self.spans:
            low, high = sorted((span.start, span.stop))
            covered[max(low, 0):high + 1, list(span.joints)] = True
        return covered


@dataclass(frozen=True)
class TrackingResult:
    points: np.ndarray  # (frames, joints, 2), NaN where nothing was tracked
    confidence: np.ndarray  # (frames, joints)
    review: np.ndarray  # (frames, joints) low confidence
    cuts: tuple[Cut, ...] = ()  # cuts or jumps in the footage that stopped a span
    tracked_into: np.ndarray | None = None  # (frames, joints) a span reached this point (None: as planned)


def anchors(markup: Markup) -> np.ndarray:
    """(frames, joints) the user placed this point (it is never overwritten by tracking)."""
    return markup.present & (markup.source == PointSource.USER)


def plan_tracking(markup: Markup) -> TrackingPlan:
    """The spans to track for every joint the user placed at least once.

    >>> from tui_mocap.annotation.markup import empty_markup
    >>> from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
    >>> m = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 6)
    >>> m.points[1] = m.points[4] = 1.0; m.visibility[1] = m.visibility[4] = 1; m.source[1] = m.source[4] = 1
    >>> [(s.start, s.stop, s.joints, s.between) for s in plan_tracking(m).spans]
    [(1, -1, (0, 1), False), (1, 4, (0, 1), True), (4, 6, (0, 1), False)]
    """
    placed = anchors(markup)
    frames = markup.frame_count
    grouped: dict[tuple[int, int, bool], list[int]] = {}
    for joint in range(placed.shape[1]):
        marked = np.flatnonzero(placed[:, joint]).tolist()
        if not marked:
            continue
        if marked[0] > 0:
            grouped.setdefault((marked[0], -1, False), []).append(joint)
        for first, last in zip(marked, marked[1:]):
            if last - first > 1:
                grouped.setdefault((first, last, True), []).append(joint)
        if marked[-1] < frames - 1:
            grouped.setdefault((marked[-1], frames, False), []).append(joint)
    spans = tuple(Span(start, stop, tuple(joints), between) for (start, stop, between), joints in sorted(grouped.items()))
    return TrackingPlan(spans, np.where(placed[..., None], markup.points, np.nan), frames)


def split_at_cuts(spans: tuple[Span, ...], cuts: list[Cut]) -> tuple[tuple[Span, ...], tuple[Cut, ...]]:
    """The spans stopped at every cut (no track crosses from ``cut.frame - 1`` to
    ``cut.frame``): a span between two anchors becomes one span from each anchor up to its
    nearest cut. Returns the spans and the cuts that stopped one.

    >>> cut = Cut(3, "a jump", 20.0, 0.1, 0.3)
    >>> spans, used = split_at_cuts((Span(1, 5, (0,), True), Span(5, 8, (0,), False)), [cut])
    >>> [(s.start, s.stop, s.between) for s in spans], [c.frame for c in used]
    ([(1, 3, False), (5, 2, False), (5, 8, False)], [3])
    """
    result: list[Span] = []
    used: dict[int, Cut] = {}
    for span in spans:
        low, high = sorted((span.start, span.stop))
        inside = [cut for cut in cuts if low < cut.frame <= high]
        if span.stop < span.start:  # backwards: the last frame reached may be cut.frame itself
            inside = [cut for cut in cuts if span.stop + 1 < cut.frame <= span.start]
        if not inside:
            result.append(span)
            continue
        if span.between or span.stop > span.start:
            result.append(Span(span.start, inside[0].frame, span.joints, False))
            used[inside[0].frame] = inside[0]
        if span.between:
            result.append(Span(span.stop, inside[-1].frame - 1, span.joints, False))
            used[inside[-1].frame] = inside[-1]
        elif span.stop < span.start:
            result.append(Span(span.start, inside[-1].frame - 1, span.joints, False))
            used[inside[-1].frame] = inside[-1]
    kept = tuple(span for span in result if span.between or abs(span.stop - span.start) > 1)
    return kept, tuple(used[frame] for frame in sorted(used))


def _span_frames(span: Span) -> range:
    """The frames a span reads, its start included."""
    if span.between:
        return range(span.start, span.stop + 1)
    return range(span.start, span.stop) if span.stop > span.start else range(span.stop + 1, span.start + 1)


def _frames_spanned(spans: tuple[Span, ...]) -> range:
    ranges = [_span_frames(span) for span in spans]
    return range(min(r.start for r in ranges), max(r.stop for r in ranges)) if ranges else range(0)


def run_tracking(plan: TrackingPlan, frame_image: Callable[[int], np.ndarray]) -> TrackingResult:
    """Run the tracker over every span (slow part: call it off the UI thread). Tracking
    stops at cuts and jumps in the footage (see :mod:`tui_mocap.tracking.cuts`)."""
    frames, joints = plan.points.shape[:2]
    points = np.full((frames, joints, 2), np.nan)
    confidence = np.zeros((frames, joints))
    review = np.zeros((frames, joints), bool)
    spans, cuts = split_at_cuts(plan.spans, cuts_in(frame_image, _frames_spanned(plan.spans)))
    tracked_into = np.zeros((frames, joints), bool)
    for span in spans:
        reached = _span_frames(span)
        tracked_into[max(reached.start, 0):reached.stop, list(span.joints)] = True
    for span in spans:
        columns = list(span.joints)
        if span.between:
            track = track_between(frame_image, span.start, span.stop, plan.points[span.start, columns],
                                  plan.points[span.stop, columns])
        else:
            track = track_forward(frame_image, span.start, span.stop, plan.points[span.start, columns])
        rows = track.frames[1:-1] if span.between else track.frames[1:]  # the anchors keep the user's points
        inner = slice(1, -1) if span.between else slice(1, None)
        for column_index, joint in enumerate(columns):
            points[rows, joint] = track.points[inner, column_index]
            confidence[rows, joint] = track.confidence[inner, column_index]
            review[rows, joint] = track.review[inner, column_index]
    return TrackingResult(points, confidence, review, cuts, tracked_into)
