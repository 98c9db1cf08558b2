"""The Acclaim skeleton as an ASF file states it, before it becomes a common Skeleton.

Angles are kept in degrees whatever the file's ``:units angle`` says, lengths in the
file's own units (``:units length`` is recorded, not applied, as the CMU viewers do).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

ROTATION_DOFS = ("rx", "ry", "rz")
TRANSLATION_DOFS = ("tx", "ty", "tz")
LENGTH_DOF = "l"
BONE_DOFS = ROTATION_DOFS + TRANSLATION_DOFS + (LENGTH_DOF,)
ROOT_TOKENS = ("TX", "TY", "TZ", "RX", "RY", "RZ")
ROOT_NAME = "root"


@dataclass
class AsfBone:
    name: str
    direction: np.ndarray  # (3,) unit vector in world axes at the base pose
    length: float
    axis: np.ndarray  # (3,) degrees: the bone's local frame C
    axis_order: str  # e.g. "XYZ": the order the axis rotations are applied
    dof: tuple[str, ...] = ()  # lower case, in the order values appear in the AMC
    limits: list[tuple[float, float]] = field(default_factory=list)
    bone_id: int | None = None
    line: int = 0  # where the bone's ``begin`` is, for errors


@dataclass
class AsfSkeleton:
    """``children`` maps a bone name (or ``root``) to its children in :hierarchy order."""

    bones: list[AsfBone]
    children: dict[str, list[str]]
    root_order: tuple[str, ...] = ROOT_TOKENS  # upper case, e.g. ("TX", ..., "RZ")
    root_axis: str = "XYZ"
    root_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    root_orientation: np.ndarray = field(default_factory=lambda: np.zeros(3))  # degrees
    name: str = "skeleton"
    version: str = "1.10"
    mass_unit: float = 1.0
    length_unit: float = 1.0
    angle_unit: str = "deg"
    documentation: str = ""

    def bone(self, name: str) -> AsfBone:
        # The index is rebuilt only when the bone list changed, so looking up every bone
        # of a large skeleton stays linear.
        index = self.__dict__.get("_by_name")
        if index is None or index[0] is not self.bones or index[1] != len(self.bones) or index[2].get(name, _MISSING).name != name:
            index = (self.bones, len(self.bones), {bone.name: bone for bone in self.bones})
            self.__dict__["_by_name"] = index
        return index[2][name]

    def depth_first(self) -> list[str]:
        """Bone names below the root, depth first in :hierarchy order (the root itself excluded).

        >>> b = lambda n: AsfBone(n, np.zeros(3), 0.0, np.zeros(3), "XYZ")
        >>> AsfSkeleton([b("a"), b("b"), b("c")], {"root": ["a", "c"], "a": ["b"]}).depth_first()
        ['a', 'b', 'c']
        """
        order: list[str] = []
        stack = list(reversed(self.children.get(ROOT_NAME, [])))
        while stack:
            name = stack.pop()
            order.append(name)
            stack.extend(reversed(self.children.get(name, [])))
        return order

    def parent_of(self) -> dict[str, str]:
        return {child: parent for parent, kids in self.children.items() for child in kids}


@dataclass
class AmcMotion:
    """Per-frame AMC values in the ASF's channel order; rotations in degrees."""

    root: np.ndarray  # (frames, len(root_order))
    bones: dict[str, np.ndarray]  # bone name -> (frames, len(dof)); bones without values are absent
    frame_numbers: np.ndarray  # (frames,) as numbered in the file

    @property
    def frame_count(self) -> int:
        return int(self.root.shape[0])


_MISSING = AsfBone("", np.zeros(3), 0.0, np.zeros(3), "XYZ")  # a name no lookup asks for (names are non-empty)
