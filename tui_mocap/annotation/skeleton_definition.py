"""The skeleton a user marks up: joints in order, parents by name, relative bone lengths.

Stored as SKELETON.json (:mod:`.skeleton_json`); edited by :mod:`.skeleton_edits`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DEFAULT_ROTATION_ORDER = "ZXY"


@dataclass(frozen=True)
class JointSpec:
    name: str
    parent: str | None = None
    length: float | None = None  # relative length of the bone from the parent
    rotation_order: str | None = None  # None: the skeleton's order
    bend: str | None = None  # hinge: which way the joint's vertex points relative to the body's facing
    length_measured: bool = False  # the length was measured on the subject: the reconstruction keeps it
    side: str | None = None  # "left" or "right": the body's side this joint and everything below it is on


BENDS = ("forward", "backward")
SIDES = ("left", "right")


@dataclass(frozen=True)
class SkeletonDefinition:
    """Joints in order; a parent always comes before its children; exactly one root."""

    joints: tuple[JointSpec, ...]
    rotation_order: str = DEFAULT_ROTATION_ORDER
    name: str | None = None
    _index: dict[str, int] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "joints", tuple(self.joints))
        problem = definition_problem(self)
        if problem is not None:
            raise ValueError(problem[1])
        object.__setattr__(self, "_index", {j.name: i for i, j in enumerate(self.joints)})

    @property
    def names(self) -> list[str]:
        return [joint.name for joint in self.joints]

    def index(self, name: str) -> int:
        return self._index[name]

    @property
    def parents(self) -> np.ndarray:
        """Parent index of every joint, -1 for the root."""
        return np.array([-1 if j.parent is None else self._index[j.parent] for j in self.joints], dtype=np.int64)

    def children(self, index: int) -> list[int]:
        name = self.joints[index].name
        return [i for i, joint in enumerate(self.joints) if joint.parent == name]

    @property
    def lengths(self) -> np.ndarray:
        """Relative bone lengths, NaN where not given (and for the root)."""
        return np.array([np.nan if j.length is None else j.length for j in self.joints], dtype=np.float64)

    @property
    def measured(self) -> np.ndarray:
        """Per joint: its bone's length was measured on the subject (kept as given)."""
        return np.array([j.length_measured and j.length is not None for j in self.joints], dtype=bool)

    @property
    def bends(self) -> np.ndarray:
        """Per joint +1 (vertex points forward), -1 (backward), 0 (not a known hinge)."""
        return np.array([{"forward": 1, "backward": -1}.get(j.bend or "", 0) for j in self.joints], dtype=np.int8)

    @property
    def given_sides(self) -> tuple[str | None, ...]:
        """Per joint the side written on it ("left", "right"), None where not written; a
        joint's side also holds for its descendants (:mod:`.sides` works out the rest)."""
        return tuple(joint.side for joint in self.joints)

    def joint_rotation_order(self, index: int) -> str:
        return self.joints[index].rotation_order or self.rotation_order


def definition_problem(definition: SkeletonDefinition) -> tuple[int, str] | None:
    """The first problem as (joint index, message), or None when the definition is sound.

    >>> definition_problem(SkeletonDefinition((JointSpec("pelvis"), JointSpec("hip", "pelvis")))) is None
    True
    """
    if not _is_rotation_order(definition.rotation_order):
        return -1, f"rotation_order must name X, Y and Z once each, got {definition.rotation_order!r}"
    if not definition.joints:
        return -1, "a skeleton needs at least one joint"
    seen: set[str] = set()
    for index, joint in enumerate(definition.joints):
        if not joint.name or not joint.name.strip() or any(c.isspace() for c in joint.name):
            return index, f"joint {index + 1}: a name must be non-empty without spaces, got {joint.name!r}"
        if joint.name in seen:
            return index, f"joint name {joint.name!r} is used twice"
        if index == 0 and joint.parent is not None:
            return index, f"the first joint {joint.name!r} is the root and must have parent null"
        if index > 0 and joint.parent is None:
            return index, f"joint {joint.name!r} has no parent; only the first joint is the root"
        if joint.parent is not None and joint.parent not in seen:
            return index, f"joint {joint.name!r}: parent {joint.parent!r} must be a joint listed before it"
        if joint.length is not None and not (np.isfinite(joint.length) and joint.length > 0):
            return index, f"joint {joint.name!r}: length must be a positive number, got {joint.length!r}"
        if joint.rotation_order is not None and not _is_rotation_order(joint.rotation_order):
            return index, f"joint {joint.name!r}: rotation_order must name X, Y and Z once each"
        if joint.bend is not None and joint.bend not in BENDS:
            return index, f"joint {joint.name!r}: bend must be \"forward\" or \"backward\", got {joint.bend!r}"
        if joint.side is not None and joint.side not in SIDES:
            return index, f"joint {joint.name!r}: side must be \"left\" or \"right\", got {joint.side!r}"
        seen.add(joint.name)
    return _side_contradiction(definition.joints)


def _side_contradiction(joints: tuple[JointSpec, ...]) -> tuple[int, str] | None:
    """The first joint whose side contradicts the side of an ancestor (a side holds for
    everything below the joint it is written on).

    >>> print(*_side_contradiction((JointSpec("hips"), JointSpec("hip_a", "hips", side="left"), JointSpec("knee_a", "hip_a", side="right"))))
    2 joint 'knee_a': side "right" contradicts "left" of hip_a above it (a side holds for every joint below)
    """
    set_above: dict[str, tuple[str, str]] = {}  # joint -> (side, the joint it was written on)
    for index, joint in enumerate(joints):
        inherited = set_above.get(joint.parent) if joint.parent is not None else None
        if joint.side is not None and inherited is not None and inherited[0] != joint.side:
            return index, (f"joint {joint.name!r}: side \"{joint.side}\" contradicts \"{inherited[0]}\" of {inherited[1]} "
                           "above it (a side holds for every joint below)")
        if joint.side is not None and inherited is None:
            set_above[joint.name] = (joint.side, joint.name)
        elif inherited is not None:
            set_above[joint.name] = inherited
    return None


def _is_rotation_order(text: object) -> bool:
    return isinstance(text, str) and sorted(text) == ["X", "Y", "Z"]


def placement_prompt(name: str) -> str:
    """What to ask the user when a template places joints in order.

    >>> placement_prompt("left_fore_knee")
    'place: left fore knee'
    """
    return "place: " + name.replace("_", " ")
