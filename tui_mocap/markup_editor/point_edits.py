"""Edits of one point or one frame: dragging a joint, its visibility, the keyframe mark,
the bone's depth sign and typed depth, accepting the frame's tracking suggestions.

Each function is a method of :class:`~.session.MarkupSession` (bound there), and edits
through the session's own machinery: made on the frame as the user sees it, one undo step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..annotation.history import (
    Edit, accept_suggestions as accept_frame_suggestions, move_point, set_typed_depth as set_frame_typed_depth,
    set_visibility, toggle_depth_sign as toggle_frame_depth_sign, toggle_keyframe as toggle_frame_keyframe,
)
from ..annotation.markup import Markup, Visibility, suggestion_share as markup_suggestion_share
from ..reconstruction.from_points import ReconstructionError
from ..workflows import reconstruct_markup
from .action_error import MarkupActionError
from .editor_state import Drag
from .shown_frame import joint_on_cell, shown_points, sign_set_by_user
from .skeleton_building import next_absent, place, placed_here
from .viewport import ImageViewport

if TYPE_CHECKING:
    from .session import MarkupSession


# ---- the mouse: a click places, moving a placed joint is deliberate --------------------------------

def press(session: MarkupSession, view: ImageViewport, x: float, y: float) -> str | None:
    """A mouse press on the picture at source point (x, y). On a marker's own cell it
    grabs that joint: selected, and moved only if the mouse is dragged before it is let
    go. Elsewhere it places the prompted joint there (building: adds a joint): the selected
    one, or when the user placed that one on this frame already, the next one not placed
    (the prompt's "next:"). A click never moves the user's point: with every joint placed,
    the cursor goes to the click and ``enter`` moves the selected joint there. Returns what
    to tell the user when the click did not place (None: it did, or grabbed a marker, and
    the prompt says what comes next)."""
    marker = joint_on_cell(session, view, x, y)
    if marker is not None:
        drag_start(session, marker)
        return None
    adds_a_joint = session.building and bool(session.markup.present[session.frame, session.joint])
    if placed_here(session)[session.joint] and not adds_a_joint:
        following = next_absent(session, session.joint)
        if following is None:
            session.cursor = (float(x), float(y))
            return (f"{session.joint_name.replace('_', ' ')} is already placed here: enter moves it to the cursor, "
                    "or drag its marker")
        session.select_joint(following)  # the joint the prompt names ("next: place: spine")
    place(session, x, y)
    return None


# ---- dragging: one undo step for the whole drag -------------------------------------------------

def drag_start(session: MarkupSession, joint: int) -> None:
    """Grab a drawn joint (placed, tracked or suggested); the document changes only
    when it is let go somewhere else."""
    session.select_joint(joint)
    start = shown_points(session)[0][joint].copy()
    session._drag = Drag(session.frame, joint, start, start.copy())


def drag_to(session: MarkupSession, x: float, y: float) -> None:
    if session._drag is None:
        return
    session._drag = session._drag.moved_to(x, y)
    session.cursor = (float(x), float(y))


def drag_end(session: MarkupSession) -> str | None:
    """A moved point becomes the user's (a suggestion so moved is accepted)."""
    drag = session._drag
    if drag is None:
        return None
    session._drag = None
    if not drag.moved:
        return None
    frame, joint, end = drag.frame, drag.joint, drag.now
    session._edit(lambda markup: move_point(markup, frame, joint, (float(end[0]), float(end[1]))))
    return f"moved {session.skeleton.names[joint].replace('_', ' ')}"


# ---- per-point and per-frame edits ------------------------------------------------------------

def cycle_visibility(session: MarkupSession) -> str:
    """visible -> occluded -> absent -> visible. Absent drops the point; the next press
    puts it back where it was (or, with nothing to go back to, at the cursor). A
    suggestion keeps being one: only accepting or moving it makes it count."""
    f, j = session.frame, session.joint
    said: list[str] = []

    def cycle(markup: Markup) -> Edit:
        current = Visibility(int(markup.visibility[f, j])) if markup.present[f, j] else Visibility.ABSENT
        following = {Visibility.VISIBLE: Visibility.OCCLUDED, Visibility.OCCLUDED: Visibility.ABSENT,
                     Visibility.ABSENT: Visibility.VISIBLE}[current]
        if following == Visibility.ABSENT:
            session._dropped[(f, j)] = markup.points[f, j].copy()
        if following == Visibility.VISIBLE:
            dropped = session._dropped.pop((f, j), None)
            x, y = session.cursor if dropped is None else (float(dropped[0]), float(dropped[1]))
            session.cursor = (x, y)
            said.append(f"{session.joint_name}: visible" + (" at the cursor" if dropped is None else ""))
            # Undo says what the key did: made visible again, not moved.
            return move_point(markup, f, j, (x, y), Visibility.VISIBLE,
                              label=f"mark {session.joint_name.replace('_', ' ')} visible")
        said.append(f"{session.joint_name}: {following.name.lower()}")
        return set_visibility(markup, f, j, following)

    session._edit(cycle)
    return said[-1]


def toggle_keyframe(session: MarkupSession) -> bool:
    frame = session.frame
    session._edit(lambda markup: toggle_frame_keyframe(markup, frame))
    return bool(session.markup.keyframes[session.frame])


def accept_suggestions(session: MarkupSession) -> int:
    """Accept this frame's tracking suggestions (pending or in the document): they
    count for the reconstruction from now on. Returns how many were accepted."""
    _, suggested, _ = shown_points(session)
    count = int(suggested.sum())
    if count == 0:
        raise MarkupActionError("no tracking suggestions on this frame to accept")
    frame = session.frame
    session._edit(lambda markup: accept_frame_suggestions(markup, frame))
    return count


def suggestion_share(session: MarkupSession) -> float:
    """The share of the mark-up's points that are suggestions not yet accepted."""
    return markup_suggestion_share(session.markup)


# ---- the bone's depth ---------------------------------------------------------------------------

def current_depth_sign(session: MarkupSession, joint: int, shown: int = 0) -> int:
    """The sign the reconstruction uses for the bone into ``joint`` on this frame:
    ``shown`` when the caller shows one (the live 3D check's: no whole-clip solve on
    every key), otherwise solved from the clip."""
    if shown:
        return shown
    try:
        result = reconstruct_markup(session.markup, session.reconstruction_settings(), session.frame_time,
                                    frame_indices=session.project.indices)
        return int(result.signs[session.frame, joint]) or 1
    except (ReconstructionError, ValueError):
        return sign_set_by_user(session, joint) or 1


def toggle_depth_sign(session: MarkupSession, shown: int = 0) -> str:
    """Flip the selected bone's depth from this frame on; ``shown`` is the sign the screen
    shows for it now (0: none), which is the one flipped."""
    spec = session.skeleton.joints[session.joint]
    if spec.parent is None:
        raise MarkupActionError("the root has no bone: select a joint with a parent to flip its depth")
    current = current_depth_sign(session, session.joint, shown)
    frame, joint = session.frame, session.joint
    session._edit(lambda markup: toggle_frame_depth_sign(markup, frame, joint, current))
    towards = session.markup.depth_signs[session.frame, session.joint] > 0
    return f"bone {spec.parent} -> {spec.name}: {'towards' if towards else 'away from'} the camera from {session.frame_label()}"


def typed_depth(session: MarkupSession) -> float | None:
    """The depth the user typed for the selected bone on this frame, if any."""
    value = float(session.markup.typed_depth[session.frame, session.joint])
    return value if np.isfinite(value) else None


def parse_depth(text: str) -> float | None:
    """A typed depth: a finite number, or None (empty or "auto") to clear it.

    >>> parse_depth(" -0.5 "), parse_depth("auto")
    (-0.5, None)
    """
    text = text.strip()
    if text in ("", "auto"):
        return None
    try:
        depth = float(text)
    except ValueError:
        raise MarkupActionError(f"a depth is a number (or empty to clear), not {text!r}") from None
    if not np.isfinite(depth):
        raise MarkupActionError(f"a depth must be finite, not {text!r}")
    return depth


def set_typed_depth(session: MarkupSession, text: str) -> str:
    """Type the selected bone's depth on this frame: the child's depth minus its parent's,
    in the skeleton's length units, positive towards the camera; empty text clears it."""
    spec = session.skeleton.joints[session.joint]
    if spec.parent is None:
        raise MarkupActionError("the root has no bone: select a joint with a parent to type its depth")
    depth = parse_depth(text)
    frame, joint = session.frame, session.joint
    session._edit(lambda markup: set_frame_typed_depth(markup, frame, joint, depth))
    bone = f"bone {spec.parent} -> {spec.name}"
    if depth is None:
        return f"{bone}: depth from the reconstruction again on {session.frame_label()}"
    return f"{bone}: depth {depth:g} on {session.frame_label()}"
