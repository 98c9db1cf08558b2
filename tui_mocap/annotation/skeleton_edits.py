"""Editing a skeleton definition: every operation returns a new definition."""

from __future__ import annotations

from dataclasses import replace

from .skeleton_definition import JointSpec, SkeletonDefinition


def append_joint(definition: SkeletonDefinition, name: str, parent: str | None = None,
                 length: float | None = None) -> SkeletonDefinition:
    """Add a joint at the end. Without ``parent`` the previous joint is the parent (the
    rule while building a skeleton on the first frame).

    >>> d = SkeletonDefinition((JointSpec("pelvis"),))
    >>> append_joint(d, "spine").joints[-1].parent
    'pelvis'
    """
    parent = definition.joints[-1].name if parent is None else parent
    return replace(definition, joints=definition.joints + (JointSpec(name, parent, length),))


def rename_joint(definition: SkeletonDefinition, old: str, new: str) -> SkeletonDefinition:
    joints = tuple(
        replace(j, name=new if j.name == old else j.name, parent=new if j.parent == old else j.parent)
        for j in definition.joints
    )
    return replace(definition, joints=joints)


def set_length(definition: SkeletonDefinition, name: str, length: float | None) -> SkeletonDefinition:
    return replace(definition, joints=tuple(replace(j, length=length) if j.name == name else j for j in definition.joints))


def remove_joint(definition: SkeletonDefinition, name: str) -> SkeletonDefinition:
    """Remove a joint; its children move up to its parent (the root cannot be removed
    while it has more than one child) and keep the side written on it.

    >>> d = SkeletonDefinition((JointSpec("hips"), JointSpec("hip_a", "hips", side="left"), JointSpec("knee_a", "hip_a")))
    >>> remove_joint(d, "hip_a").joints[1].side
    'left'
    """
    removed = definition.joints[definition.index(name)]
    if removed.side is not None:
        definition = replace(definition, joints=tuple(replace(j, side=j.side or removed.side) if j.parent == name else j
                                                      for j in definition.joints))
    if removed.parent is None:
        children = [j for j in definition.joints if j.parent == name]
        if len(children) != 1:
            raise ValueError("the root can only be removed when it has exactly one child")
        joints = tuple(replace(j, parent=None) if j is children[0] else j for j in definition.joints if j is not removed)
        return replace(definition, joints=_topological(joints))
    joints = tuple(replace(j, parent=removed.parent) if j.parent == name else j for j in definition.joints if j is not removed)
    return replace(definition, joints=joints)


def insert_joint(definition: SkeletonDefinition, name: str, child: str) -> SkeletonDefinition:
    """Insert a new joint between ``child`` and its parent."""
    at = definition.index(child)
    old = definition.joints[at]
    if old.parent is None:
        raise ValueError("a joint cannot be inserted above the root")
    joints = list(definition.joints)
    joints[at] = replace(old, parent=name, length=None)
    joints.insert(at, JointSpec(name, old.parent))
    return replace(definition, joints=tuple(joints))


def reparent_joint(definition: SkeletonDefinition, name: str, parent: str) -> SkeletonDefinition:
    """Give ``name`` a new parent; joints are re-ordered so parents still come first."""
    if _descends_from(definition, parent, name):
        raise ValueError(f"{parent!r} lies below {name!r}: that would make a loop")
    joints = tuple(replace(j, parent=parent, length=None) if j.name == name else j for j in definition.joints)
    return replace(definition, joints=_topological(joints))


def _descends_from(definition: SkeletonDefinition, joint: str, ancestor: str) -> bool:
    by_name = {j.name: j for j in definition.joints}
    current: str | None = joint
    while current is not None:
        if current == ancestor:
            return True
        current = by_name[current].parent
    return False


def _topological(joints: tuple[JointSpec, ...]) -> tuple[JointSpec, ...]:
    """A stable order in which every parent comes before its children."""
    placed: list[JointSpec] = []
    names: set[str] = set()
    pending = list(joints)
    while pending:
        ready = [j for j in pending if j.parent is None or j.parent in names]
        if not ready:
            raise ValueError("the parents form a loop")
        for joint in ready:
            placed.append(joint)
            names.add(joint.name)
        pending = [j for j in pending if j.name not in names]
    return tuple(placed)


def suggest_joint_name(definition: SkeletonDefinition | None, base: str = "joint") -> str:
    """A name for a new joint not yet used (the user may edit it).

    >>> suggest_joint_name(SkeletonDefinition((JointSpec("joint_1"),)))
    'joint_2'
    >>> suggest_joint_name(None, "pelvis")
    'pelvis'
    """
    used = set() if definition is None else set(definition.names)
    if base != "joint" and base not in used:
        return base
    number = 1
    while f"{base}_{number}" in used:
        number += 1
    return f"{base}_{number}"
