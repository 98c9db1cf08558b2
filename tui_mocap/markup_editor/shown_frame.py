"""What the editor shows of the selected frame: its points as drawn (the document's, the
pending suggestions where it has none, a dragged joint where the mouse is), the overlay,
the prompt, the skeleton tree's states and the inspector's details. Only reads."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..annotation.markup import PointSource, Visibility
from ..annotation.skeleton_definition import placement_prompt
from ..learning.project_prelabel import predicted_in_row
from .overlay import SkeletonOverlay
from .skeleton_building import next_absent, parent_for_new, placed_here
from .viewport import ImageViewport

if TYPE_CHECKING:
    from .session import MarkupSession


def shown_points(session: MarkupSession) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """This frame's points as drawn: ``(points (joints, 2) NaN where none, suggested
    (joints,), confidence (joints,))``, with the pending suggestions where the document
    has no point, and a dragged joint where the mouse is."""
    f, markup = session.frame, session.markup
    present = markup.present[f]
    points = np.where(present[:, None], markup.points[f], np.nan)
    suggested = markup.suggested[f].copy()
    confidence = markup.confidence[f].astype(np.float64)
    pending = session.pending
    if pending is not None:
        extra = pending.shown & ~present
        points[extra] = pending.points[extra]
        suggested |= extra
        confidence = np.where(extra, pending.confidence, confidence)
    drag = session.drag
    if drag is not None and drag.frame == f:
        points[drag.joint] = drag.now
        suggested[drag.joint] = False
    return points, suggested, confidence


def predicted_shown(session: MarkupSession, suggested: np.ndarray) -> np.ndarray:
    """(joints,) of this frame's suggestions as drawn, those the learner predicted (the rest
    are the tracker's)."""
    return suggested & predicted_in_row(session.markup, session.frame)


def sure_percent(confidence: float) -> str:
    """A suggestion's confidence as the user reads it.

    >>> sure_percent(0.834)
    'sure 83%'
    """
    return f"sure {confidence:.0%}"


def overlay(session: MarkupSession, with_cursor: bool = True) -> SkeletonOverlay:
    """The skeleton drawn over the frame, with the last marked frame's points as a guide
    where this one has none."""
    f, markup = session.frame, session.markup
    points, suggested, _ = shown_points(session)
    shown = np.isfinite(points).all(axis=-1)
    carried = None
    if not shown.all():
        earlier = np.flatnonzero(markup.present[:f].any(axis=1))
        if earlier.size:
            carried = np.where(markup.present[earlier[-1]][:, None], markup.points[earlier[-1]], np.nan)
    occluded = (markup.visibility[f] == Visibility.OCCLUDED) & markup.present[f]
    return SkeletonOverlay(points, session.skeleton.parents, occluded, markup.review[f], session.joint,
                           session.cursor if with_cursor else None, carried, suggested)


def prompt(session: MarkupSession) -> str:
    """What the user is asked to do next."""
    if session.choosing_parent:
        return "pick the parent of the next joint"
    joint, name = session.joint, session.joint_name
    _, suggested, confidence = shown_points(session)
    if predicted_shown(session, suggested)[joint]:
        return (f"predicted: {name.replace('_', ' ')} ({sure_percent(confidence[joint])}): "
                "A accepts this frame's suggestions; enter or a drag moves it")
    if suggested[joint]:
        return (f"suggested: {name.replace('_', ' ')} (tracked, {confidence[joint]:.2f} sure): "
                "A accepts this frame's suggestions; enter or a drag moves it")
    if not session.markup.present[session.frame, joint]:
        return placement_prompt(name)
    if session.building:
        return f"place: a new joint (parent {parent_for_new(session).replace('_', ' ')}); e: End Site here"
    if not placed_here(session)[joint]:
        return f"check: {name.replace('_', ' ')} (tracked; enter places it at the cursor)"
    missing = next_absent(session, joint)
    if missing is not None:
        return "next: " + placement_prompt(session.skeleton.names[missing])
    return f"move: {name.replace('_', ' ')}"


def joint_states(session: MarkupSession) -> list[str]:
    """Each joint's state on this frame for the skeleton tree: visible, occluded,
    absent, predicted (by the learner) or suggested (by tracking), not accepted yet."""
    f, markup = session.frame, session.markup
    _, suggested, _ = shown_points(session)
    predicted = predicted_shown(session, suggested)
    return ["predicted" if predicted[j] else "suggested" if suggested[j] else
            Visibility(int(v)).name.lower() if markup.present[f, j] or v == Visibility.ABSENT else "absent"
            for j, v in enumerate(markup.visibility[f].tolist())]


def sign_set_by_user(session: MarkupSession, joint: int) -> int:
    """The sign the user last set for the bone into ``joint`` at or before this frame
    (0: none); a sign holds until the user sets it again."""
    chosen = session.markup.depth_signs[: session.frame + 1, joint]
    chosen = chosen[chosen != 0]
    return int(chosen[-1]) if chosen.size else 0


_SET_BY = {PointSource.NONE: "-", PointSource.USER: "you", PointSource.TRACKED: "tracker",
           PointSource.SUGGESTED: "tracker"}


def joint_details(session: MarkupSession) -> dict[str, str]:
    """What the inspector shows for the selected joint on this frame."""
    f, j, markup = session.frame, session.joint, session.markup
    spec = session.skeleton.joints[j]
    points, suggested, confidence = shown_points(session)
    point = points[j]
    present = bool(np.isfinite(point).all())
    sign = sign_set_by_user(session, j)
    state = Visibility(int(markup.visibility[f, j])).name.lower()
    by = _SET_BY[PointSource(int(markup.source[f, j]))]
    if predicted_shown(session, suggested)[j]:
        state, by = f"predicted, {sure_percent(confidence[j])}", "-"
    elif suggested[j]:
        state, by = f"suggested (tracked, {confidence[j]:.2f} sure)", "-"
    return {
        "joint": spec.name,
        "parent": spec.parent or "(root)",
        "x": f"{point[0]:.2f}" if present else "-",
        "y": f"{point[1]:.2f}" if present else "-",
        "state": state,
        "by": by,
        "confidence": f"{confidence[j]:.2f}" if present else "-",
        "review": "yes" if markup.review[f, j] else "no",
        "depth": {0: "auto", 1: "towards camera", -1: "away"}[sign] if spec.parent else "-",
        "typed_depth": f"{markup.typed_depth[f, j]:g}" if spec.parent and np.isfinite(markup.typed_depth[f, j]) else "-",
        "length": "-" if spec.length is None else f"{spec.length:g}",
    }


def joint_on_cell(session: MarkupSession, view: ImageViewport, x: float, y: float) -> int | None:
    """The joint whose marker is drawn in the cell of source point (x, y) (the selected
    joint first when several share it), if any. Only the marker's own cell counts: a
    click one cell beside a marker places the prompted joint there."""
    points = shown_points(session)[0]
    return marker_in_cell(points, view, view.source_to_cell(x, y), session.joint)


def marker_in_cell(points: np.ndarray, view: ImageViewport, cell: tuple[int, int], preferred: int) -> int | None:
    """The index of the drawn point (NaN: not drawn) whose cell is ``cell``; ``preferred``
    wins a shared cell, otherwise the lowest index.

    >>> view = ImageViewport(100, 100, 50, 25)
    >>> points = np.array([[1.0, 2.0], [3.0, 2.0], [np.nan, np.nan], [3.5, 3.0]])
    >>> marker_in_cell(points, view, (1, 0), 0), marker_in_cell(points, view, (1, 0), 3)
    (1, 3)
    >>> marker_in_cell(points, view, (2, 0), 0) is None
    True
    """
    drawn = np.isfinite(points).all(axis=-1)
    cols, rows = np.full(len(points), -1), np.full(len(points), -1)
    if drawn.any():
        px, py = view.to_display(points[drawn, 0], points[drawn, 1])
        cols[drawn], rows[drawn] = np.floor(px), np.floor(py / 2)
    hits = np.flatnonzero(drawn & (cols == cell[0]) & (rows == cell[1]))
    if hits.size == 0:
        return None
    return preferred if preferred in hits else int(hits[0])
