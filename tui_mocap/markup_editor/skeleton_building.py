"""Building the skeleton on the frames: placing joints (or, building, adding new ones),
End Sites and the parent picked after one, renaming, reparenting, deleting and inserting
joints, the side written on a joint, and templates. Every change is an edit of the session (one undo step)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..annotation.history import Edit, move_point, skeleton_edit
from ..annotation.markup import PointSource, with_skeleton
from ..annotation.sides import cycled_side, side_message
from ..annotation.skeleton_definition import JointSpec, SkeletonDefinition
from ..annotation.skeleton_edits import append_joint, insert_joint as insert_joint_into, remove_joint, rename_joint, \
    reparent_joint
from ..annotation.templates import load_template as load_named_template, save_user_template, template_names, \
    template_name_problem as named_template_problem, user_template_path
from ..errors import MotionFileError
from .action_error import MarkupActionError

if TYPE_CHECKING:
    from .session import MarkupSession


def suggest_name(definition: SkeletonDefinition, parent: str | None) -> str:
    """A name for a new joint, unique in the skeleton; the user can rename it.

    >>> d = SkeletonDefinition((JointSpec("root"), JointSpec("joint_2", "root")))
    >>> suggest_name(d, "joint_2")
    'joint_3'
    """
    taken = set(definition.names)
    number = len(definition.joints) + 1
    while f"joint_{number}" in taken:
        number += 1
    return f"joint_{number}"


def valid_name(name: str) -> str:
    """Joint names become BVH names: no spaces (they are turned into underscores).

    >>> valid_name("left  knee")
    'left_knee'
    """
    cleaned = "_".join(name.split())
    if not cleaned:
        raise MarkupActionError("a joint needs a name")
    return cleaned


def descendants(definition: SkeletonDefinition, index: int) -> set[int]:
    """The joint and every joint below it.

    >>> d = SkeletonDefinition((JointSpec("root"), JointSpec("a", "root"), JointSpec("b", "a"), JointSpec("c", "root")))
    >>> sorted(descendants(d, 1))
    [1, 2]
    """
    parents = definition.parents
    below = {index}
    for joint in range(len(parents)):  # parents come before children
        if parents[joint] in below:
            below.add(joint)
    return below


# ---- where placing stands on this frame -------------------------------------------------------

def placed_here(session: MarkupSession) -> np.ndarray:
    """(joints,) the user placed (or moved) the joint on this frame."""
    f, markup = session.frame, session.markup
    return markup.present[f] & (markup.source[f] == PointSource.USER)


def next_absent(session: MarkupSession, after: int) -> int | None:
    """The first joint after ``after`` (in placing order, wrapping) that the user has not
    placed on this frame: tracked or suggested points still want the user's eye."""
    present = placed_here(session)
    count = len(present)
    for step in range(1, count):
        joint = (after + step) % count
        if not present[joint]:
            return joint
    return None


def parent_for_new(session: MarkupSession) -> str:
    """The parent a joint added now gets: the one picked after an End Site, or the selected joint."""
    return session.next_parent if session.next_parent is not None else session.joint_name


# ---- placing and building -------------------------------------------------------------------

def place(session: MarkupSession, x: float | None = None, y: float | None = None) -> str:
    """Place at (x, y) (default: the cursor): the selected joint when it has no point on
    this frame or when not building, otherwise a new joint. Returns what was done."""
    x, y = session.cursor if x is None or y is None else (x, y)
    session.cursor = (float(x), float(y))
    if session.building and session.markup.present[session.frame, session.joint]:
        return add_joint(session, x, y)
    was_absent = not placed_here(session)[session.joint]
    name = session.joint_name
    frame, joint = session.frame, session.joint
    # Undo names what the user did: placing a joint the first time is not moving it.
    label = f"{'place' if was_absent else 'move'} {name.replace('_', ' ')}"
    session._edit(lambda markup: move_point(markup, frame, joint, (float(x), float(y)), label=label))
    if was_absent and not session.building:
        following = next_absent(session, session.joint)
        if following is not None:
            session.select_joint(following)
    return f"{'placed' if was_absent else 'moved'} {name.replace('_', ' ')}"


def add_joint(session: MarkupSession, x: float, y: float, name: str | None = None) -> str:
    """The seed's rule: the new joint's parent is the previous joint (the one just
    placed), or after an End Site the parent the user picked."""
    if session.choosing_parent:
        raise MarkupActionError("after an End Site, pick the parent of the next joint first")
    parent = parent_for_new(session)
    definition = session.skeleton
    name = valid_name(name) if name else suggest_name(definition, parent)
    if name in definition.names:
        raise MarkupActionError(f"there is already a joint called {name!r}")
    grown = append_joint(definition, name, parent)
    after = with_skeleton(session.markup, grown)
    joint = grown.index(name)
    placed = move_point(after, session.frame, joint, (float(x), float(y)))
    for patch in placed.patches:
        getattr(after, patch.field)[patch.index] = patch.after
    after.selected_joint = joint
    session.next_parent = None
    session._pending = None  # tracked for the old skeleton
    session._do(Edit(f"add {name.replace('_', ' ')}", markup_before=session.markup, markup_after=after))
    session.markup.selected_joint = joint
    return f"added {name} (parent {parent})"


def end_site(session: MarkupSession) -> list[str]:
    """The previous joint ends its chain (an End Site has no children): the next
    joint's parent will be picked from the returned list, the root first."""
    if not session.building:
        raise MarkupActionError("End Sites belong to building the skeleton: press b to build")
    ended = session.joint_name
    if len(session.skeleton.joints) < 2:
        raise MarkupActionError("the root cannot be an End Site: add a joint first")
    session.choosing_parent = True
    session._save()
    return [name for name in session.skeleton.names if name != ended]


def choose_parent(session: MarkupSession, name: str) -> None:
    if name not in session.skeleton.names:
        raise MarkupActionError(f"no joint called {name!r}")
    session.next_parent = name
    session.choosing_parent = False
    session._save()


def cancel_parent_choice(session: MarkupSession) -> None:
    session.choosing_parent = False
    session._save()


def toggle_building(session: MarkupSession) -> bool:
    session.building = not session.building
    session.choosing_parent = False
    session.next_parent = None
    session._save()
    return session.building


# ---- changing the skeleton ----------------------------------------------------------------------

def _skeleton_change(session: MarkupSession, label: str,
                     definition_change: Callable[[SkeletonDefinition], SkeletonDefinition],
                     came_from: dict[str, str] | None = None) -> None:
    try:
        definition = definition_change(session.skeleton)
    except (ValueError, KeyError) as error:
        raise MarkupActionError(str(error).strip("'\"")) from None
    session._pending = None  # tracked for the old skeleton
    session._do(skeleton_edit(session.markup, label, definition, came_from))
    session._dropped.clear()  # keyed by joint number, which a skeleton edit may change


def rename(session: MarkupSession, new_name: str) -> str:
    old = session.joint_name
    new = valid_name(new_name)
    if new == old:
        return f"{old} keeps its name"
    if new in session.skeleton.names:
        raise MarkupActionError(f"there is already a joint called {new!r}")
    _skeleton_change(session, f"rename {old} to {new}", lambda d: rename_joint(d, old, new), {new: old})
    session.select_joint_named(new)
    if session.next_parent == old:
        session.next_parent = new
    return f"renamed {old} to {new}"


def parent_choices(session: MarkupSession) -> list[str]:
    """Joints that can become the selected joint's parent (not itself nor below it)."""
    below = descendants(session.skeleton, session.joint)
    return [name for index, name in enumerate(session.skeleton.names) if index not in below]


def reparent(session: MarkupSession, parent: str) -> str:
    name = session.joint_name
    if session.skeleton.joints[session.joint].parent is None:
        raise MarkupActionError("the root has no parent; reparent its children instead")
    _skeleton_change(session, f"reparent {name} to {parent}", lambda d: reparent_joint(d, name, parent))
    session.select_joint_named(name)
    return f"{name} now hangs from {parent}"


def delete_joint(session: MarkupSession) -> str:
    name = session.joint_name
    if len(session.skeleton.joints) == 1:
        raise MarkupActionError("the skeleton needs at least one joint")
    parent = session.skeleton.joints[session.joint].parent
    _skeleton_change(session, f"delete {name}", lambda d: remove_joint(d, name))
    session.select_joint_named(parent if parent in session.skeleton.names else session.skeleton.names[0])
    if session.next_parent == name:
        session.next_parent = None
    return f"deleted {name}; its children now hang from its parent"


def insert_joint(session: MarkupSession, name: str | None = None) -> str:
    """A new joint between the selected joint and its parent; it is selected, to be placed."""
    child = session.joint_name
    if session.skeleton.joints[session.joint].parent is None:
        raise MarkupActionError("nothing can be inserted above the root: select a joint with a parent")
    name = valid_name(name) if name else suggest_name(session.skeleton, child)
    if name in session.skeleton.names:
        raise MarkupActionError(f"there is already a joint called {name!r}")
    _skeleton_change(session, f"insert {name} above {child}", lambda d: insert_joint_into(d, name, child))
    session.select_joint_named(name)
    return f"inserted {name} above {child}: place it"


def cycle_side(session: MarkupSession) -> str:
    """The side key: the selected joint's written side goes none, left, right (an undoable
    skeleton edit; :func:`~..annotation.sides.cycled_side`)."""
    name = session.joint_name
    _skeleton_change(session, f"side of {name}", lambda d: cycled_side(d, name))
    return side_message(session.skeleton, name)


# ---- templates ------------------------------------------------------------------------------------

def template_choices(session: MarkupSession) -> list[str]:
    """Built-in templates, then the user's saved skeletons."""
    return template_names()


def load_template(session: MarkupSession, name: str) -> SkeletonDefinition:
    try:
        return load_named_template(name)
    except KeyError as error:
        raise MarkupActionError(str(error).strip("'\"")) from None
    except MotionFileError as error:
        raise MarkupActionError(str(error)) from None


def apply_template(session: MarkupSession, name: str) -> str:
    """Replace the skeleton with a template; joints of the same name keep their points.
    Placement then follows the template's order ("place: left fore knee")."""
    template = load_template(session, name)
    _skeleton_change(session, f"use template {name}", lambda d: template)
    session.building = False
    session.choosing_parent = False
    session.next_parent = None
    first = next_absent(session, len(template.joints) - 1)
    session.select_joint(first if first is not None else 0)
    session._save()
    return f"template {name}: {len(template.joints)} joints; " + session.prompt()


def template_name_problem(session: MarkupSession, name: str) -> str | None:
    """Why the skeleton cannot be saved as template ``name`` (None: it can)."""
    try:
        return named_template_problem(valid_name(name))
    except MarkupActionError as error:
        return error.message


def template_exists(session: MarkupSession, name: str) -> str | None:
    """What saving as ``name`` would replace: the user's template of that name, if any."""
    if template_name_problem(session, name) is not None:
        return None
    path = user_template_path(valid_name(name))
    return f"a template {valid_name(name)!r} exists ({path}): enter again replaces it" if path.exists() else None


def save_template(session: MarkupSession, name: str) -> Path:
    try:
        return save_user_template(session.skeleton, valid_name(name))
    except ValueError as error:
        raise MarkupActionError(str(error)) from None
    except OSError as error:
        raise MarkupActionError(f"cannot save the template: {error.strerror or error}") from None
