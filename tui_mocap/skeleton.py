"""Skeleton: joints in file order, their channels, and End Sites."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
CHANNEL_NAMES = POSITION_CHANNELS + ROTATION_CHANNELS


def channel_axis(channel: str) -> int:
    """Axis index (0=x, 1=y, 2=z) of a channel name.

    >>> channel_axis("Zrotation")
    2
    """
    return "XYZ".index(channel[0])


def rotation_order(channels: tuple[str, ...]) -> str:
    """The rotation axes of a channel list, in the order listed.

    >>> rotation_order(("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"))
    'ZXY'
    """
    return "".join(c[0] for c in channels if c in ROTATION_CHANNELS)


def children_of(parents: np.ndarray | list[int]) -> list[list[int]]:
    """Each joint's children, in joint order, from a parent array (-1: a root), in one pass.

    >>> children_of(np.array([-1, 0, 1, 0]))
    [[1, 3], [2], [], []]
    """
    children: list[list[int]] = [[] for _ in range(len(parents))]
    for joint, parent in enumerate(np.asarray(parents).tolist()):
        if parent >= 0:
            children[parent].append(joint)
    return children


@dataclass
class Joint:
    name: str
    parent: int  # index into Skeleton.joints, -1 for a root
    offset: np.ndarray  # (3,)
    channels: tuple[str, ...] = ()


@dataclass
class EndSite:
    parent: int
    offset: np.ndarray  # (3,)


@dataclass
class Skeleton:
    """Joints in file order (a parent always comes before its children)."""

    joints: list[Joint]
    end_sites: list[EndSite] = field(default_factory=list)

    def __post_init__(self) -> None:
        for index, joint in enumerate(self.joints):
            if joint.parent >= index:
                raise ValueError(f"joint {joint.name!r} comes before its parent")
            joint.offset = np.asarray(joint.offset, dtype=np.float64).reshape(3)
        for site in self.end_sites:
            site.offset = np.asarray(site.offset, dtype=np.float64).reshape(3)

    @property
    def names(self) -> list[str]:
        return [joint.name for joint in self.joints]

    @property
    def end_site_names(self) -> list[str]:
        """Names for End Sites as bvh-toolbox writes them: ``<parent>_End``."""
        counts: dict[int, int] = {}
        names = []
        for site in self.end_sites:
            seen = counts.get(site.parent, 0)
            counts[site.parent] = seen + 1
            base = f"{self.joints[site.parent].name}_End"
            names.append(base if seen == 0 else f"{base}{seen + 1}")
        return names

    @property
    def point_names(self) -> list[str]:
        """Names of all points FK returns: joints then End Sites."""
        return self.names + self.end_site_names

    @property
    def parents(self) -> np.ndarray:
        return np.array([joint.parent for joint in self.joints], dtype=np.int64)

    @property
    def channel_count(self) -> int:
        return sum(len(joint.channels) for joint in self.joints)

    @property
    def channel_starts(self) -> np.ndarray:
        """Column in the motion array of each joint's first channel."""
        counts = [len(joint.channels) for joint in self.joints]
        return np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64) if counts else np.zeros(0, np.int64)

    @property
    def channel_labels(self) -> list[str]:
        return [f"{joint.name}.{channel}" for joint in self.joints for channel in joint.channels]

    def index(self, name: str) -> int:
        for i, joint in enumerate(self.joints):
            if joint.name == name:
                return i
        raise KeyError(name)

    def children(self, index: int) -> list[int]:
        """One joint's children (a scan of every joint: for all of them at once use
        :func:`children_of` on :attr:`parents`)."""
        return [i for i, joint in enumerate(self.joints) if joint.parent == index]

    def depth(self) -> np.ndarray:
        """Depth of every joint below its root (roots have depth 0)."""
        depth = np.zeros(len(self.joints), dtype=np.int64)
        for i, joint in enumerate(self.joints):
            if joint.parent >= 0:
                depth[i] = depth[joint.parent] + 1
        return depth

    def size(self) -> float:
        """A length scale: the longest root-to-leaf chain of rest offsets (at least 1e-9)."""
        lengths = np.zeros(len(self.joints))
        best = 0.0
        for i, joint in enumerate(self.joints):
            if joint.parent >= 0:
                lengths[i] = lengths[joint.parent] + float(np.linalg.norm(joint.offset))
            best = max(best, lengths[i])
        for site in self.end_sites:
            best = max(best, lengths[site.parent] + float(np.linalg.norm(site.offset)))
        return max(best, 1e-9)

    @cached_property
    def _levels(self) -> list[np.ndarray]:
        depth = self.depth()
        if not len(depth):
            return []
        # One stable sort instead of a scan per level: deep chains stay linear.
        by_depth = np.argsort(depth, kind="stable")
        return np.split(by_depth, np.cumsum(np.bincount(depth))[:-1])

    def levels(self) -> list[np.ndarray]:
        """Joint indices grouped by depth, so FK can process a whole level at once."""
        return self._levels
