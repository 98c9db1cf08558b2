"""The glTF document (through pygltflib): one buffer of little-endian arrays, one accessor
per array, and the nodes, skin, mesh and animation that name them.

Nodes: an armature node at the top (the common root of the skin's joints; a skeleton may
have several roots), the joints and End Sites below it, and the mesh node beside it at the
scene's root (a skinned mesh's own transform is ignored, so it has none).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .animation import Track
from .mesh import BoneMesh
from .skin import Rig, column_major, inverse_bind_matrices

if TYPE_CHECKING:
    import pygltflib

# glTF's component types and the numpy types written for them.
COMPONENT_TYPES = {np.dtype(np.uint8): 5121, np.dtype(np.uint16): 5123, np.dtype(np.uint32): 5125,
                   np.dtype(np.float32): 5126}
ELEMENT_TYPES = {1: "SCALAR", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def aligned(length: int, alignment: int = 4) -> int:
    """``length`` rounded up to a multiple of ``alignment`` (accessors start on their
    component size; 4 covers every type written here).

    >>> aligned(0), aligned(5), aligned(8)
    (0, 8, 8)
    """
    return -(-length // alignment) * alignment


@dataclass
class Packer:
    """Arrays packed into one buffer, each an accessor; a vertex attribute or index array
    has a buffer view of its own, the animation's arrays share one (:meth:`shared_view`):
    thousands of views would cost pygltflib seconds to copy and write."""

    document: pygltflib.GLTF2
    chunks: list[bytes] = field(default_factory=list)
    length: int = 0
    open_view: int | None = None  # the shared view being filled, if any

    def add(self, array: np.ndarray, target: int | None = None, bounds: bool = False) -> int:
        """Append ``array`` (``(count,)`` or ``(count, width)``); its accessor's index.
        ``bounds``: write its min and max (positions and key times must have them)."""
        import pygltflib

        array = np.ascontiguousarray(array)
        width = 1 if array.ndim == 1 else array.shape[1]
        data = array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes()
        padding = aligned(self.length) - self.length
        self.chunks.append(b"\0" * padding + data)
        self.length += padding
        if self.open_view is None:
            self.document.bufferViews.append(pygltflib.BufferView(buffer=0, byteOffset=self.length, byteLength=len(data),
                                                                  target=target))
            view, offset = len(self.document.bufferViews) - 1, None
        else:
            view = self.open_view
            offset = self.length - self.document.bufferViews[view].byteOffset
        self.length += len(data)
        rows = array.reshape(len(array), width)
        low = rows.min(axis=0).tolist() if bounds else None
        high = rows.max(axis=0).tolist() if bounds else None
        self.document.accessors.append(pygltflib.Accessor(
            bufferView=view, byteOffset=offset, componentType=COMPONENT_TYPES[array.dtype],
            count=len(array), type=ELEMENT_TYPES[width], min=low, max=high))
        return len(self.document.accessors) - 1

    @contextmanager
    def shared_view(self) -> Iterator[None]:
        """Arrays added inside share one buffer view (of 4-byte components, no target)."""
        import pygltflib

        padding = aligned(self.length) - self.length
        self.chunks.append(b"\0" * padding)
        self.length += padding
        self.document.bufferViews.append(pygltflib.BufferView(buffer=0, byteOffset=self.length, byteLength=0))
        self.open_view = len(self.document.bufferViews) - 1
        try:
            yield
        finally:
            view = self.document.bufferViews[self.open_view]
            view.byteLength = self.length - view.byteOffset
            self.open_view = None

    def blob(self) -> bytes:
        return b"".join(self.chunks) + b"\0" * (aligned(self.length) - self.length)


@dataclass(frozen=True)
class Names:
    """Names of the nodes and objects that are not joints (kept apart from the joints')."""

    armature: str
    mesh: str
    animation: str


def document(rig: Rig, mesh: BoneMesh, tracks: list[Track], times: np.ndarray, names: Names,
             generator: str) -> tuple[pygltflib.GLTF2, bytes]:
    """The glTF document and its buffer's bytes (the caller says where the buffer lives)."""
    import pygltflib

    gltf = pygltflib.GLTF2(asset=pygltflib.Asset(version="2.0", generator=generator), scene=0)
    packer = Packer(gltf)
    first_joint = 1  # node 0 is the armature
    children = rig.children()
    roots = [first_joint + node for node in np.flatnonzero(rig.parents < 0).tolist()]
    gltf.nodes.append(pygltflib.Node(name=names.armature, children=roots))
    for node, name in enumerate(rig.names):
        translation = [float(v) for v in rig.rest_translations[node]]
        gltf.nodes.append(pygltflib.Node(name=name, translation=translation if any(translation) else None,
                                         children=[first_joint + child for child in children[node]] or None))
    mesh_node = len(gltf.nodes)
    gltf.nodes.append(pygltflib.Node(name=names.mesh, mesh=0, skin=0))
    gltf.scenes.append(pygltflib.Scene(nodes=[0, mesh_node]))

    bind = packer.add(column_major(inverse_bind_matrices(rig.rest_world)).astype(np.float32))
    gltf.skins.append(pygltflib.Skin(name=names.armature, inverseBindMatrices=bind, skeleton=0,
                                     joints=list(range(first_joint, first_joint + rig.node_count))))
    attributes = pygltflib.Attributes(POSITION=packer.add(mesh.positions, ARRAY_BUFFER, bounds=True),
                                      JOINTS_0=packer.add(mesh.joints, ARRAY_BUFFER),
                                      WEIGHTS_0=packer.add(mesh.weights, ARRAY_BUFFER))
    indices = packer.add(mesh.indices, ELEMENT_ARRAY_BUFFER)
    gltf.meshes.append(pygltflib.Mesh(name=names.mesh, primitives=[pygltflib.Primitive(attributes=attributes, indices=indices)]))

    if tracks:
        with packer.shared_view():
            gltf.animations.append(animation(packer, tracks, times, names.animation, first_joint))
    gltf.buffers.append(pygltflib.Buffer(byteLength=aligned(packer.length)))
    return gltf, packer.blob()


def animation(packer: Packer, tracks: list[Track], times: np.ndarray, name: str, first_joint: int) -> pygltflib.Animation:
    """One animation: a LINEAR sampler per track, over all key times or the first alone."""
    import pygltflib

    inputs: dict[int, int] = {}
    samplers, channels = [], []
    for track in tracks:
        keys = len(track.values)
        if keys not in inputs:
            inputs[keys] = packer.add(times[:keys], bounds=True)
        samplers.append(pygltflib.AnimationSampler(input=inputs[keys], output=packer.add(track.values), interpolation="LINEAR"))
        channels.append(pygltflib.AnimationChannel(sampler=len(samplers) - 1,
                                                   target=pygltflib.AnimationChannelTarget(node=first_joint + track.node,
                                                                                           path=track.path)))
    return pygltflib.Animation(name=name, samplers=samplers, channels=channels)
