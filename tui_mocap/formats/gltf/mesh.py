"""A mesh bound to the skin so any viewer shows the motion: an octahedral bone from each
joint to each of its children (and End Sites), weighted wholly to the joint; a joint with
no bone of its own (a leaf without End Site) gets a small upright octahedron around it.

Vertices are in the rest pose, in metres; each octahedron has its own 6 vertices, so a
bone moves rigidly with its joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skin import Rig

# Where the widest part of a bone sits along it, and its radius, as shares of its length.
RING_AT = 0.2
RING_RADIUS = 0.1
# A lone joint's marker: its half height as a share of the skeleton's size.
MARKER_SHARE = 0.02
SHORTEST_BONE = 1e-6  # metres: shorter segments would make degenerate triangles

# Per octahedron: vertex 0 is the head, 1-4 the ring, 5 the tail; wound counter-clockwise
# seen from outside (the ring runs from u to v = e x u round the bone's direction e).
OCTAHEDRON_FACES = np.array([[0, 2, 1], [0, 3, 2], [0, 4, 3], [0, 1, 4],
                             [5, 1, 2], [5, 2, 3], [5, 3, 4], [5, 4, 1]], dtype=np.int64)


@dataclass(frozen=True)
class BoneMesh:
    positions: np.ndarray  # (vertices, 3) float32, metres
    joints: np.ndarray  # (vertices, 4) the joint each vertex follows, in slot 0
    weights: np.ndarray  # (vertices, 4) float32, 1 in slot 0
    indices: np.ndarray  # (triangles * 3,) uint16 or uint32


def segments(rig: Rig, size: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heads ``(s, 3)``, tails ``(s, 3)`` and owning joints ``(s,)`` of the bones: one per
    node with a parent (from the parent, owned by it), and a marker of half height
    ``MARKER_SHARE * size`` for every joint that owns none.

    >>> from tui_mocap.skeleton import Joint, Skeleton
    >>> from tui_mocap.formats.gltf.skin import rig
    >>> lone = rig(Skeleton([Joint("a", -1, [0, 0, 0]), Joint("b", 0, [0, 1, 0])]), 1.0)
    >>> heads, tails, owners = segments(lone, 1.0)
    >>> owners.tolist(), heads[1].tolist(), tails[1].tolist()
    ([0, 1], [0.0, 0.98, 0.0], [0.0, 1.02, 0.0])
    """
    children = np.flatnonzero(rig.parents >= 0)
    owners = rig.parents[children]
    heads, tails = rig.rest_world[owners], rig.rest_world[children]
    long_enough = np.linalg.norm(tails - heads, axis=1) > SHORTEST_BONE
    heads, tails, owners = heads[long_enough], tails[long_enough], owners[long_enough]
    lone = np.setdiff1d(np.arange(rig.joint_count), owners)
    half = np.array([0.0, MARKER_SHARE * size, 0.0])
    return (np.concatenate([heads, rig.rest_world[lone] - half]), np.concatenate([tails, rig.rest_world[lone] + half]),
            np.concatenate([owners, lone]))


def octahedra(heads: np.ndarray, tails: np.ndarray) -> np.ndarray:
    """``(s, 6, 3)`` vertices of one octahedron per segment (head, ring of 4, tail).

    >>> octahedra(np.zeros((1, 3)), np.array([[0.0, 10.0, 0.0]]))[0].round(6).tolist()
    [[0.0, 0.0, 0.0], [0.0, 2.0, -1.0], [-1.0, 2.0, 0.0], [0.0, 2.0, 1.0], [1.0, 2.0, 0.0], [0.0, 10.0, 0.0]]
    """
    along = tails - heads
    length = np.linalg.norm(along, axis=1, keepdims=True)
    direction = along / length
    helper = np.where(np.abs(direction[:, :1]) > 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(direction, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(direction, u)
    centre = heads + RING_AT * along
    radius = RING_RADIUS * length
    ring = centre[:, None] + radius[:, None] * np.stack([u, v, -u, -v], axis=1)
    return np.concatenate([heads[:, None], ring, tails[:, None]], axis=1)


def bone_mesh(rig: Rig, size: float) -> BoneMesh:
    """The octahedral bones of ``rig`` (``size``: the skeleton's size in metres).

    >>> from tui_mocap.skeleton import EndSite, Joint, Skeleton
    >>> from tui_mocap.formats.gltf.skin import rig
    >>> arm = rig(Skeleton([Joint("shoulder", -1, [0, 0, 0]), Joint("elbow", 0, [30, 0, 0])], [EndSite(1, [25, 0, 0])]), 0.01)
    >>> mesh = bone_mesh(arm, 0.55)
    >>> mesh.positions.shape, mesh.indices.shape, sorted(set(mesh.joints[:, 0].tolist()))
    ((12, 3), (48,), [0, 1])
    """
    heads, tails, owners = segments(rig, size)
    vertices = octahedra(heads, tails).reshape(-1, 3)
    count = len(vertices)
    joint_type = np.uint8 if rig.node_count <= 256 else np.uint16
    joints = np.zeros((count, 4), dtype=joint_type)
    joints[:, 0] = np.repeat(owners, 6)
    weights = np.zeros((count, 4), dtype=np.float32)
    weights[:, 0] = 1.0
    index_type = np.uint16 if count <= 65535 else np.uint32
    faces = OCTAHEDRON_FACES[None] + 6 * np.arange(len(owners))[:, None, None]
    return BoneMesh(vertices.astype(np.float32), joints, weights, faces.reshape(-1).astype(index_type))
