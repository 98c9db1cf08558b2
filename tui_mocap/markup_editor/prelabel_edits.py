"""Pre-labelling as edits of the mark-up: the plan, the slow part (which only reads, so it
may run off the UI thread), and storing the predictions as suggestions in one undo step.

Each function is a method of :class:`~.session.MarkupSession` (bound there).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..learning.learners import model_said
from ..learning.model import Progress, no_progress
from ..learning.project_prelabel import (PrelabelPlan, PrelabelResult, fill_predicted, frames_to_label as ranked_frames,
                                         held_points, plan_prelabel as plan_markup_prelabel,
                                         run_prelabel)
from ..playback import frame_label
from .action_error import MarkupActionError

if TYPE_CHECKING:
    from .session import MarkupSession


def plan_prelabel(session: MarkupSession, frames: Sequence[int] | None = None) -> PrelabelPlan:
    return plan_markup_prelabel(session.markup, frames)


def compute_prelabel(session: MarkupSession, plan: PrelabelPlan, progress: Progress = no_progress,
                     method: str = "auto") -> PrelabelResult:
    """Learn and predict; it only reads the session (frames read afresh), so it may run in a
    thread. The model is kept in the project's cache, to be reused while the labels stay.
    ``method``: the learner (auto, network or patches)."""
    project = session.project
    cache = None if project.read_only else project.cache_folder
    return run_prelabel(plan, session.images.read_fresh, progress, cache, method)


def apply_prelabel(session: MarkupSession, result: PrelabelResult) -> str:
    """Store the predictions as suggestions (one undo step); the user's points stay."""
    markup = session.markup
    # A rename, re-parent or reorder while the learner ran keeps the count: compare the names.
    if list(result.model.names) != list(markup.skeleton.names) or result.points.shape[1] != len(markup.skeleton.names) \
            or (result.frames.size and result.frames.max() >= markup.frame_count):
        raise MarkupActionError("the skeleton or the frames changed while learning ran: press L again")
    session._pending = None
    around = int(held_points(markup)[result.frames].any(axis=1).sum()) if result.frames.size else 0
    session._do(fill_predicted(markup, result))
    skipped = ""
    if result.skipped:
        named = ", ".join(frame_label(row, markup.frame_count) for row in result.skipped[:3])
        more = f" and {len(result.skipped) - 3} more" if len(result.skipped) > 3 else ""
        skipped = (f"; skipped {named}{more}: unreadable, or not the size of the frames learnt from")
    completed = f", {around} of them around the points already there" if around else ""
    return (f"learnt from {result.model.frames_learnt} frames, pre-labelled {result.frames.size}{completed}{skipped} "
            f"({model_said(result.model, result.reused)}; A accepts a frame)")


def frames_to_label(session: MarkupSession, result: PrelabelResult, count: int) -> list[int]:
    return ranked_frames(result, count)

