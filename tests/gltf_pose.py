"""An evaluation of a glTF file's node hierarchy and animation that shares nothing with the
writer: pygltflib reads the document, numpy samples the channels and multiplies the
nodes' TRS matrices down the tree. Tests and bench/bench_gltf.py compare its world
positions with tui-mocap's forward kinematics, on our files and on Blender's export."""

from __future__ import annotations

from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pygltflib

DTYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def load(path: str | Path) -> tuple[pygltflib.GLTF2, list[bytes]]:
    """The document and the bytes of each of its buffers (GLB chunk or file beside it)."""
    path = Path(path)
    gltf = pygltflib.GLTF2().load(str(path))
    buffers = []
    for buffer in gltf.buffers:
        if buffer.uri is None:
            buffers.append(gltf.binary_blob())
        elif buffer.uri.startswith("data:"):
            buffers.append(gltf.decode_data_uri(buffer.uri))
        else:
            buffers.append((path.parent / unquote(buffer.uri)).read_bytes())
    return gltf, buffers


def accessor(gltf: pygltflib.GLTF2, buffers: list[bytes], index: int) -> np.ndarray:
    """An accessor's elements, ``(count, width)`` (strides followed)."""
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    dtype = np.dtype(DTYPES[acc.componentType]).newbyteorder("<")
    width = WIDTHS[acc.type]
    row = dtype.itemsize * width
    stride = view.byteStride or row
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    data = np.frombuffer(buffers[view.buffer], dtype=np.uint8, count=stride * (acc.count - 1) + row, offset=start)
    rows = np.lib.stride_tricks.as_strided(data, shape=(acc.count, row), strides=(stride, 1))
    return np.ascontiguousarray(rows).view(dtype).reshape(acc.count, width).astype(np.float64)


def quaternion_matrices(q: np.ndarray) -> np.ndarray:
    """``(..., 4)`` (x, y, z, w) to ``(..., 3, 3)``."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def sample(keys: np.ndarray, values: np.ndarray, interpolation: str, times: np.ndarray) -> np.ndarray:
    """A channel's values at ``times`` (held before the first key and after the last)."""
    if interpolation == "CUBICSPLINE":
        values = values.reshape(len(keys), 3, -1)[:, 1]  # the key values between the tangents
    if interpolation == "STEP":
        return values[np.clip(np.searchsorted(keys, times, side="right") - 1, 0, len(keys) - 1)]
    return np.stack([np.interp(times, keys, values[:, c]) for c in range(values.shape[1])], axis=-1)


def world_matrices(path: str | Path, times: np.ndarray | None = None, animation: int = 0) -> dict[str, np.ndarray]:
    """Each named node's world matrix ``(len(times), 4, 4)`` with the animation applied at
    ``times`` (seconds); ``times=None``: the nodes' own TRS, shape ``(1, 4, 4)``."""
    gltf, buffers = load(path)
    count = 1 if times is None else len(times)
    translation = np.zeros((len(gltf.nodes), count, 3))
    rotation = np.zeros((len(gltf.nodes), count, 4))
    rotation[..., 3] = 1
    scale = np.ones((len(gltf.nodes), count, 3))
    fixed = {}
    for n, node in enumerate(gltf.nodes):
        if node.matrix:
            fixed[n] = np.array(node.matrix).reshape(4, 4).T
        translation[n] = node.translation or [0, 0, 0]
        rotation[n] = node.rotation or [0, 0, 0, 1]
        scale[n] = node.scale or [1, 1, 1]
    if times is not None and gltf.animations:
        anim = gltf.animations[animation]
        for channel in anim.channels:
            sampler = anim.samplers[channel.sampler]
            keys = accessor(gltf, buffers, sampler.input)[:, 0]
            values = sample(keys, accessor(gltf, buffers, sampler.output), sampler.interpolation or "LINEAR", times)
            target = {"translation": translation, "rotation": rotation, "scale": scale}.get(channel.target.path)
            if target is not None:
                target[channel.target.node] = values
    local = np.tile(np.eye(4), (len(gltf.nodes), count, 1, 1))
    local[:, :, :3, :3] = quaternion_matrices(rotation) * scale[:, :, None, :]
    local[:, :, :3, 3] = translation
    for n, matrix in fixed.items():
        local[n] = matrix
    world: dict[int, np.ndarray] = {}
    stack = [(root, np.tile(np.eye(4), (count, 1, 1))) for root in gltf.scenes[gltf.scene or 0].nodes]
    while stack:
        node, above = stack.pop()
        world[node] = above @ local[node]
        stack.extend((child, world[node]) for child in gltf.nodes[node].children or [])
    return {gltf.nodes[n].name: matrix for n, matrix in world.items()}


def world_positions(path: str | Path, times: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Each named node's world position ``(len(times), 3)``."""
    return {name: matrix[:, :3, 3] for name, matrix in world_matrices(path, times).items()}
