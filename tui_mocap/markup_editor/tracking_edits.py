"""Tracking as edits of the mark-up: the plan, the slow part (which only reads, so it may
run off the UI thread), storing the result as one undo step; and the one-step suggestion
tracked onto an empty frame the user steps to, held in memory until accepted or edited.

Each function is a method of :class:`~.session.MarkupSession` (bound there).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ..annotation.assist import track_previous
from ..annotation.history import Edit, fill_tracked
from ..playback import frame_label
from ..tracking.cuts import cuts_in
from .action_error import MarkupActionError
from .editor_state import PendingSuggestion
from .tracking_plan import TrackingPlan, TrackingResult, plan_tracking as plan_markup_tracking, run_tracking

if TYPE_CHECKING:
    from .session import MarkupSession

CUT_CONTEXT = 3  # frames each side that say whether stepping onto a frame crosses a cut


def plan_tracking(session: MarkupSession) -> TrackingPlan:
    plan = plan_markup_tracking(session.markup)
    if not plan.spans:
        raise MarkupActionError("nothing to track from: place joints on a frame first (other frames are then filled)")
    return plan


def read_frame_for_tracking(session: MarkupSession, frame: int) -> np.ndarray:
    """A frame for the tracker; read afresh (no shared cache) so it is safe in a thread."""
    image = session.images.read_fresh(frame)
    if image is None:
        raise MarkupActionError(f"cannot read {session.project.frames[frame].file}: the tracker needs every frame's image")
    return image


def compute_tracking(session: MarkupSession, plan: TrackingPlan) -> TrackingResult:
    """The slow part of tracking; it only reads, so it may run off the UI thread."""
    return run_tracking(plan, session.read_frame_for_tracking)


def apply_tracking(session: MarkupSession, result: TrackingResult) -> str:
    """Store tracked points (one undo step); the user's own points are never replaced."""
    markup = session.markup
    if result.points.shape[:2] != markup.points.shape[:2]:
        raise MarkupActionError("the skeleton or the frames changed while tracking ran: track again")
    session._pending = None  # tracking fills this frame too
    edit = fill_tracked(markup, slice(None), result.points, result.confidence.astype(np.float32), result.review)
    reached = plan_markup_tracking(markup).points_from if result.tracked_into is None else result.tracked_into
    session._do(flags_only_for(edit, reached))
    tracked = int(np.isfinite(result.points).all(axis=-1).sum())
    flagged = np.flatnonzero(result.review.any(axis=1))
    note = f"; {flagged.size} frames to review (low confidence), first {frame_label(int(flagged[0]), session.frame_count)}" \
        if flagged.size else ""
    return f"tracked {tracked} points{note}"


def suggest_from_previous(session: MarkupSession) -> str | None:
    """Entering an empty frame right after a marked one: the skeleton is tracked one
    step from the previous frame and shown as suggestions. Nothing is written (stepping
    never writes) until the user accepts them or edits the frame."""
    f, markup = session.frame, session.markup
    if f == 0 or markup.present[f].any() or not markup.present[f - 1].any() or session.pending is not None:
        return None
    around = range(max(0, f - CUT_CONTEXT), min(session.frame_count, f + CUT_CONTEXT + 1))
    cut = next((cut for cut in cuts_in(session.read_frame_for_tracking, around) if cut.frame == f), None)
    if cut is not None:  # tracked across a cut, the skeleton would land on garbage
        return f"not carried over from the previous frame: {cut.reason}; place the joints here"
    track = track_previous(markup, session.read_frame_for_tracking, f)
    session._pending = PendingSuggestion(f, len(session.skeleton.joints), track.points[1].copy(),
                                         track.confidence[1].copy(), track.review[1].copy(), markup.present[f - 1].copy())
    session._cursor_to_joint()
    return None


def pending_edit(session: MarkupSession) -> Edit | None:
    """The pending suggestions as an edit of the document: the sure ones tracked, the
    unsure ones suggestions, lost ones flagged for review."""
    pending = session.pending
    if pending is None:
        return None
    f = pending.frame
    edit = fill_tracked(session.markup, slice(f, f + 1), pending.points[None], pending.confidence[None].astype(np.float32),
                        pending.review[None])
    carried = np.zeros(session.markup.present.shape, bool)
    carried[f] = pending.carried
    return replace(flags_only_for(edit, carried), label=f"track {frame_label(f, session.frame_count)}")


def flags_only_for(edit: Edit, tracked_from: np.ndarray) -> Edit:
    """The tracking edit flagging lost points for review only where there was something to
    track (``tracked_from (frames, joints)``): a joint never placed is not "lost"."""
    patches = []
    for patch in edit.patches:
        if patch.field == "review":
            after = np.array(patch.after, copy=True)
            keep = ~np.broadcast_to(tracked_from[patch.index], after.shape)
            after[keep] = np.asarray(patch.before)[keep]
            patch = replace(patch, after=after)
        patches.append(patch)
    return replace(edit, patches=tuple(patches))
