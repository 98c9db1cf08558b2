"""Forward kinematics over all frames, a block of frames and a chunk of hierarchy levels at a time."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .motion import Motion
from .skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, Skeleton, rotation_order


@dataclass(frozen=True)
class ChannelLayout:
    """Where each joint's channels sit in the motion array, precomputed once per skeleton."""

    # Rotation channels, padded to the longest list with an identity slot (column -1).
    rotation_columns: np.ndarray  # (joints, slots) column index or -1
    rotation_axes: np.ndarray  # (joints, slots) axis 0..2
    # Position channels: for each joint and axis, the column that replaces OFFSET, or -1.
    position_columns: np.ndarray  # (joints, 3)


def channel_layout(skeleton: Skeleton) -> ChannelLayout:
    starts = skeleton.channel_starts
    slots = max([sum(c in ROTATION_CHANNELS for c in j.channels) for j in skeleton.joints] + [0])
    rot_cols = np.full((len(skeleton.joints), max(slots, 1)), -1, dtype=np.int64)
    rot_axes = np.zeros_like(rot_cols)
    pos_cols = np.full((len(skeleton.joints), 3), -1, dtype=np.int64)
    for j, joint in enumerate(skeleton.joints):
        slot = 0
        for n, channel in enumerate(joint.channels):
            column = int(starts[j]) + n
            if channel in ROTATION_CHANNELS:
                rot_cols[j, slot] = column
                rot_axes[j, slot] = ROTATION_CHANNELS.index(channel)
                slot += 1
            elif channel in POSITION_CHANNELS:
                pos_cols[j, POSITION_CHANNELS.index(channel)] = column
    return ChannelLayout(rot_cols, rot_axes, pos_cols)


Term = tuple[tuple[int, str], ...]  # ((slot, "c" | "s"), ...) a product of cosines and sines


@lru_cache(maxsize=64)
def _euler_entries(order: str) -> tuple[tuple[tuple[float, Term], ...], ...]:
    """The 9 entries of ``R = R_order[0] @ R_order[1] @ ...`` as signed products of sin/cos.

    Worked out once per order, so evaluating all frames and joints is a few dozen
    elementwise numpy operations instead of batched 3x3 matrix products.
    """
    def axis_matrix(slot: int, axis: int) -> list[list[dict[Term, float]]]:
        i, j, k = axis, (axis + 1) % 3, (axis + 2) % 3
        m: list[list[dict[Term, float]]] = [[{} for _ in range(3)] for _ in range(3)]
        m[i][i][()] = 1.0
        m[j][j][((slot, "c"),)] = 1.0
        m[k][k][((slot, "c"),)] = 1.0
        m[k][j][((slot, "s"),)] = 1.0
        m[j][k][((slot, "s"),)] = -1.0
        return m

    result = [[{(): 1.0} if r == c else {} for c in range(3)] for r in range(3)]
    for slot, name in enumerate(order):
        step = axis_matrix(slot, "XYZ".index(name))
        product: list[list[dict[Term, float]]] = [[{} for _ in range(3)] for _ in range(3)]
        for r in range(3):
            for c in range(3):
                for n in range(3):
                    for term_a, coef_a in result[r][n].items():
                        for term_b, coef_b in step[n][c].items():
                            term = term_a + term_b
                            product[r][c][term] = product[r][c].get(term, 0.0) + coef_a * coef_b
        result = product
    return tuple(tuple((coef, term) for term, coef in result[r][c].items() if coef) for r in range(3) for c in range(3))


def euler_rotations(angles: np.ndarray, order: str) -> np.ndarray:
    """``(..., len(order))`` radians to ``(..., 3, 3)`` rotation matrices (closed form)."""
    by_slot = np.ascontiguousarray(np.moveaxis(angles, -1, 0))
    factors = {"c": np.cos(by_slot), "s": np.sin(by_slot)}
    out = np.empty(angles.shape[:-1] + (3, 3))
    for entry, terms in enumerate(_euler_entries(order)):
        value: np.ndarray | float = 0.0
        for coef, term in terms:
            product: np.ndarray | float = coef if coef != 1.0 else None
            for slot, kind in term:
                product = factors[kind][slot] if product is None else product * factors[kind][slot]
            value = value + (1.0 if product is None else product)
        out[..., entry // 3, entry % 3] = value
    return out


def _local_transforms_by_joint(skeleton: Skeleton, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local rotations ``(J, F, 3, 3)`` and translations ``(J, F, 3)``, joint-major.

    Joint-major arrays make gathering a hierarchy level a contiguous copy.
    """
    values = np.asarray(values, dtype=np.float64)
    every_joint = _chunk(skeleton, channel_layout(skeleton), np.arange(len(skeleton.joints)), [])
    return _local_block(every_joint, _padded_rows(values))


def local_transforms(skeleton: Skeleton, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local rotations ``(F, J, 3, 3)`` and translations ``(F, J, 3)`` of every joint."""
    rotations, translations = _local_transforms_by_joint(skeleton, values)
    return rotations.swapaxes(0, 1), translations.swapaxes(0, 1)


# Whole (frames x joints) arrays fall out of the cache past a few tens of thousands of
# joint-frames (16x the frames of a 22-joint take cost 30x), so FK walks the frames in
# blocks, and within a block the hierarchy in chunks of levels, each of about this many
# joint-frames. Deep hierarchies get longer blocks: each level costs a few numpy calls per
# block, which must stay a small share of the work.
BLOCK_JOINT_FRAMES = 1 << 13
MAX_LEVEL_BLOCK_FRAMES = 256


def block_length(joint_count: int, level_count: int) -> int:
    """Frames per FK block for a skeleton of ``joint_count`` joints in ``level_count`` levels.

    >>> block_length(22, 8), block_length(2000, 2), block_length(2000, 2000)
    (372, 8, 256)
    """
    return max(1, BLOCK_JOINT_FRAMES // max(joint_count, 1), min(MAX_LEVEL_BLOCK_FRAMES, 4 * level_count))


@dataclass(frozen=True)
class _Chunk:
    """Consecutive hierarchy levels whose local transforms are computed together."""

    joints: np.ndarray  # joint indices, level by level
    levels: list[np.ndarray]  # the chunk's levels (joint indices), roots' level left out
    groups: list[tuple[str, np.ndarray]]  # rotation order -> rows of ``joints``
    rotation_columns: np.ndarray  # (n, slots)
    position_rows: np.ndarray  # rows of ``joints`` that have a position channel ...
    position_axes: np.ndarray  # ... its axis ...
    position_columns: np.ndarray  # ... and its column
    offsets: np.ndarray  # (n, 1, 3)


def _chunks(skeleton: Skeleton, layout: ChannelLayout, block: int) -> list[_Chunk]:
    per_chunk = max(1, BLOCK_JOINT_FRAMES // block)
    batches: list[list[np.ndarray]] = [[]]
    size = 0
    for level in skeleton.levels():
        if size and size + level.size > per_chunk:
            batches.append([])
            size = 0
        batches[-1].append(level)
        size += level.size
    return [_chunk(skeleton, layout, np.concatenate(batch), batch[1:] if index == 0 else batch)
            for index, batch in enumerate(batches)]


def _chunk(skeleton: Skeleton, layout: ChannelLayout, joints: np.ndarray, levels: list[np.ndarray]) -> _Chunk:
    """The chunk of ``joints`` (whose hierarchy levels, less the roots', are ``levels``)."""
    groups: dict[str, list[int]] = {}
    for row, joint in enumerate(joints.tolist()):
        groups.setdefault(rotation_order(skeleton.joints[joint].channels), []).append(row)
    offsets = np.array([skeleton.joints[joint].offset for joint in joints.tolist()], dtype=np.float64).reshape(-1, 1, 3)
    rows, axes = np.nonzero(layout.position_columns[joints] >= 0)
    return _Chunk(joints, levels, [(order, np.array(members)) for order, members in groups.items()],
                  layout.rotation_columns[joints], rows, axes, layout.position_columns[joints][rows, axes], offsets)


def _padded_rows(values: np.ndarray) -> np.ndarray:
    """``values`` channel-major, with a row of zeros at the end for column -1 to read."""
    return np.concatenate([values, np.zeros((values.shape[0], 1))], axis=1).T


def _local_block(chunk: _Chunk, padded: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local rotations ``(n, f, 3, 3)`` and translations ``(n, f, 3)`` of the chunk's joints,
    from :func:`_padded_rows` of ``f`` frames."""
    frames = padded.shape[1]
    angles = np.radians(padded[chunk.rotation_columns]).transpose(0, 2, 1)  # (n, f, slots)
    rotations = np.empty((chunk.joints.size, frames, 3, 3))
    for order, rows in chunk.groups:
        rotations[rows] = euler_rotations(angles[rows, :, : len(order)], order)
    translations = np.repeat(chunk.offsets, frames, axis=1)
    if chunk.position_rows.size:
        translations.transpose(0, 2, 1)[chunk.position_rows, chunk.position_axes] = padded[chunk.position_columns]
    return rotations, translations


@dataclass(frozen=True)
class _Plan:
    """Everything FK needs from a skeleton, worked out once for all blocks."""

    block: int
    chunks: list[_Chunk]
    parents: np.ndarray
    site_parents: np.ndarray
    site_offsets: np.ndarray


def _plan(skeleton: Skeleton) -> _Plan:
    sites = skeleton.end_sites
    block = block_length(len(skeleton.joints), len(skeleton.levels()))
    return _Plan(
        block, _chunks(skeleton, channel_layout(skeleton), block), skeleton.parents,
        np.array([site.parent for site in sites], dtype=np.int64),
        np.array([site.offset for site in sites], dtype=np.float64).reshape(len(sites), 3),
    )


def _world_block(plan: _Plan, values: np.ndarray, joints: int) -> tuple[np.ndarray, np.ndarray]:
    """World positions ``(J + S, f, 3)`` and rotations ``(J, f, 3, 3)`` of one block, joint-major."""
    frames = values.shape[0]
    padded = _padded_rows(values)
    world_rot = np.empty((joints, frames, 3, 3))
    world_pos = np.empty((joints, frames, 3))
    for chunk in plan.chunks:
        world_rot[chunk.joints], world_pos[chunk.joints] = _local_block(chunk, padded)
        for level in chunk.levels:  # the roots' level is left out: world = local
            if level.size == 1:  # a chain: plain indices give views, no gathered copies
                joint, above = int(level[0]), int(plan.parents[level[0]])
                parent_rot = world_rot[above]
                world_pos[joint] = world_pos[above] + np.einsum("fab,fb->fa", parent_rot, world_pos[joint])
                world_rot[joint] = parent_rot @ world_rot[joint]
                continue
            above = plan.parents[level]
            world_pos[level] = world_pos[above] + np.einsum("jfab,jfb->jfa", world_rot[above], world_pos[level])
            world_rot[level] = world_rot[above] @ world_rot[level]
    if plan.site_parents.size:
        site_pos = world_pos[plan.site_parents] + np.einsum("jfab,jb->jfa", world_rot[plan.site_parents], plan.site_offsets)
        world_pos = np.concatenate([world_pos, site_pos], axis=0)
    return world_pos, world_rot


def _world(skeleton: Skeleton, values: np.ndarray, with_rotations: bool) -> tuple[np.ndarray, np.ndarray | None]:
    values = np.asarray(values, dtype=np.float64)
    frames = values.shape[0]
    joints = len(skeleton.joints)
    plan = _plan(skeleton)
    out_pos = np.empty((frames, joints + len(skeleton.end_sites), 3))
    out_rot = np.empty((frames, joints, 3, 3)) if with_rotations else None
    for start in range(0, frames, plan.block):
        stop = min(start + plan.block, frames)
        block_pos, block_rot = _world_block(plan, values[start:stop], joints)
        out_pos[start:stop] = block_pos.swapaxes(0, 1)
        if out_rot is not None:
            out_rot[start:stop] = block_rot.swapaxes(0, 1)
    return out_pos, out_rot


def forward_kinematics(motion: Motion | Skeleton, values: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """World positions ``(F, joints + end sites, 3)`` and world rotations ``(F, joints, 3, 3)``.

    Position channels replace a joint's OFFSET (their rest value), as Blender's importer does.
    Joints are processed a hierarchy level at a time, a block of frames in one numpy call, so
    deep hierarchies cost no recursion, wide ones few Python steps, and long takes stay in
    the cache.
    """
    if isinstance(motion, Motion):
        skeleton = motion.skeleton
        values = motion.values if values is None else values
    else:
        skeleton = motion
        if values is None:
            values = np.zeros((1, skeleton.channel_count))
    world_pos, world_rot = _world(skeleton, values, with_rotations=True)
    assert world_rot is not None
    return world_pos, world_rot


def positions(motion: Motion, frames: slice | None = None) -> np.ndarray:
    """World positions ``(F, joints + end sites, 3)`` for a range of frames."""
    values = motion.values if frames is None else motion.values[frames]
    return _world(motion.skeleton, values, with_rotations=False)[0]
