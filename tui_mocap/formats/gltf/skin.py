"""The skeleton as glTF joint nodes: unique names, rest translations in metres, the rest
pose's world positions and the inverse bind matrices of a skin.

A node is a joint or an End Site (End Sites become joints too, with no vertex weighted to
them, so an importer makes them bones and their tips can be compared). Nodes are in the
skeleton's point order: joints, then End Sites, as :attr:`Skeleton.point_names`.
The rest pose has no rotation: each node sits at its OFFSET from its parent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...skeleton import Skeleton, children_of


def unique_names(names: list[str], taken: set[str] | None = None) -> list[str]:
    """``names`` with repeats (and names in ``taken``) suffixed ``_2``, ``_3``, ... so no
    two are equal: engines and Blender look bones up by name.

    >>> unique_names(["hip", "knee", "knee", "knee_2", "knee"])
    ['hip', 'knee', 'knee_3', 'knee_2', 'knee_4']
    >>> unique_names(["Armature", ""], taken={"Armature"})
    ['Armature_2', 'joint']
    """
    seen = set(taken or ())
    wanted = set(names)
    result = []
    for name in names:
        base = name or "joint"
        candidate, count = base, 1
        # A later name that is already unique keeps its spelling: skip it as a suffix.
        while candidate in seen or (candidate != name and candidate in wanted):
            count += 1
            candidate = f"{base}_{count}"
        seen.add(candidate)
        result.append(candidate)
    return result


@dataclass(frozen=True)
class Rig:
    """The nodes of the skin: joints then End Sites, all as glTF joints."""

    names: list[str]
    parents: np.ndarray  # (nodes,) index of the parent node, -1 for a root joint
    rest_translations: np.ndarray  # (nodes, 3) metres, from the parent
    rest_world: np.ndarray  # (nodes, 3) metres, the rest pose's world positions
    joint_count: int  # the first ``joint_count`` nodes are the skeleton's joints

    @property
    def node_count(self) -> int:
        return len(self.names)

    def children(self) -> list[list[int]]:
        """Each node's child nodes, in node order."""
        return children_of(self.parents)


def rest_world_positions(parents: np.ndarray, translations: np.ndarray) -> np.ndarray:
    """World positions of a tree of translations, parents before children, a depth at a time.

    >>> rest_world_positions(np.array([-1, 0, 1, 0]), np.array([[1., 0, 0], [0, 2, 0], [0, 3, 0], [0, 0, 4]])).tolist()
    [[1.0, 0.0, 0.0], [1.0, 2.0, 0.0], [1.0, 5.0, 0.0], [1.0, 0.0, 4.0]]
    """
    depth = np.zeros(len(parents), dtype=np.int64)
    for node, parent in enumerate(parents.tolist()):  # once per skeleton, not per frame
        if parent >= 0:
            depth[node] = depth[parent] + 1
    world = np.array(translations, dtype=np.float64)
    for level in range(1, int(depth.max(initial=0)) + 1):
        members = np.flatnonzero(depth == level)
        world[members] += world[parents[members]]
    return world


def rig(skeleton: Skeleton, metres_per_unit: float, taken: set[str] | None = None) -> Rig:
    """The skin's nodes of ``skeleton``, lengths scaled to metres; ``taken``: names other
    nodes of the file use.

    >>> from tui_mocap.skeleton import EndSite, Joint
    >>> legs = Skeleton([Joint("hip", -1, [0, 90, 0]), Joint("knee", 0, [0, -45, 0])], [EndSite(1, [0, -45, 0])])
    >>> made = rig(legs, 0.01)
    >>> made.names, made.parents.tolist(), made.rest_world[:, 1].round(6).tolist()
    (['hip', 'knee', 'knee_End'], [-1, 0, 1], [0.9, 0.45, 0.0])
    """
    joints, sites = skeleton.joints, skeleton.end_sites
    parents = np.array([joint.parent for joint in joints] + [site.parent for site in sites], dtype=np.int64)
    offsets = np.array([joint.offset for joint in joints] + [site.offset for site in sites], dtype=np.float64)
    translations = offsets.reshape(-1, 3) * metres_per_unit
    return Rig(unique_names(skeleton.point_names, taken), parents, translations,
               rest_world_positions(parents, translations), len(joints))


def inverse_bind_matrices(rest_world: np.ndarray) -> np.ndarray:
    """``(nodes, 4, 4)`` inverses of the rest pose's world matrices (row-major): the rest
    pose has no rotation, so each is a translation back to the origin.

    >>> inverse_bind_matrices(np.array([[1.0, 2.0, 3.0]]))[0, :3, 3].tolist()
    [-1.0, -2.0, -3.0]
    """
    matrices = np.tile(np.eye(4), (len(rest_world), 1, 1))
    matrices[:, :3, 3] = -np.asarray(rest_world, dtype=np.float64)
    return matrices


def column_major(matrices: np.ndarray) -> np.ndarray:
    """Row-major ``(n, 4, 4)`` matrices as glTF stores MAT4 accessors: ``(n, 16)``, column by column.

    >>> column_major(inverse_bind_matrices(np.array([[1.0, 2.0, 3.0]])))[0, 12:].tolist()
    [-1.0, -2.0, -3.0, 1.0]
    """
    return np.ascontiguousarray(np.asarray(matrices).transpose(0, 2, 1)).reshape(-1, 16)
