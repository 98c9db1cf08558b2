"""Acclaim ASF/AMC kinematics expressed exactly in the common joint model, both ways.

An ASF bone with axis frame C and AMC rotation M (both built from angles applied in the
order listed, about fixed axes) turns relative to its parent by L = C·M·C⁻¹ in world-aligned
axes, and its tip is its start plus that accumulated rotation applied to direction·length.
In the common model each bone becomes a joint at the bone's start (its parent's tip): its
OFFSET is the parent's direction·length, its rotation channels hold L. A leaf bone's tip
becomes an End Site. Where C is the identity, L = M and the AMC values are copied as they are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import euler_rotations
from ..motion import Motion
from ..rotations import euler_to_matrix, matrix_to_euler_continuous
from ..skeleton import EndSite, Joint, Skeleton
from .acclaim_model import (
    LENGTH_DOF,
    ROOT_NAME,
    ROTATION_DOFS,
    TRANSLATION_DOFS,
    AmcMotion,
    AsfBone,
    AsfSkeleton,
)
from .bvh import depth_first_order

CMU_FRAME_TIME = 1 / 120  # AMC files carry no frame rate; the CMU database was captured at 120 fps
_DEFAULT_ORDER = "ZYX"


def acclaim_rotation(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """Rotation matrices for angles applied about fixed axes in ``order`` (first listed acts first).

    ``order="XYZ"`` gives Rz·Ry·Rx, the BVH channels ``Zrotation Yrotation Xrotation``.

    >>> r = acclaim_rotation(np.array([90.0, 90.0]), "XY")
    >>> np.round(r @ [0.0, 1.0, 0.0], 6) + 0.0  # y -> z about x first, then z -> x about y
    array([1., 0., 0.])
    """
    angles = np.asarray(angles_deg, dtype=np.float64)
    if not order:
        return np.broadcast_to(np.eye(3), angles.shape[:-1] + (3, 3)).copy()
    return euler_to_matrix(angles[..., ::-1], order[::-1])


def _axis_frames(bones: list[AsfBone]) -> np.ndarray:
    """Each bone's axis frame, ``(len(bones), 3, 3)``: one batched rotation per axis order
    rather than one small numpy call per bone (a thousand-bone skeleton reads in milliseconds).

    >>> bone = AsfBone("b", np.array([0.0, 1.0, 0.0]), 1.0, np.array([0.0, 0.0, 90.0]), "XYZ")
    >>> np.allclose(_axis_frames([bone])[0], acclaim_rotation(bone.axis, "XYZ"))
    True
    """
    frames = np.empty((len(bones), 3, 3))
    groups: dict[tuple[str, int], list[int]] = {}
    for slot, bone in enumerate(bones):
        groups.setdefault((bone.axis_order, len(bone.axis)), []).append(slot)
    for (order, _), slots in groups.items():
        frames[slots] = acclaim_rotation(np.array([bones[slot].axis for slot in slots], dtype=np.float64), order)
    return frames


def _is_identity(matrix: np.ndarray) -> bool:
    return bool(np.abs(matrix - np.eye(3)).max() < 1e-12)


def _rotation_columns(dof: tuple[str, ...], values: np.ndarray) -> tuple[str, np.ndarray]:
    """The rotational dofs' axes in listed order and their ``(frames, k)`` values."""
    picks = [n for n, d in enumerate(dof) if d in ROTATION_DOFS]
    return "".join(dof[n][1].upper() for n in picks), values[:, picks]


@dataclass
class _PlannedJoint:
    """A joint of the common model being built, before its converted angles are known."""

    joint: Joint
    position_channels: tuple[str, ...] = ()
    positions: np.ndarray | None = None  # (frames, len(position_channels))
    rotation_channels: tuple[str, ...] = ()
    angles: np.ndarray | None = None  # (frames, len(rotation_channels)); None until converted


@dataclass
class _PendingRotation:
    """A rotation L = C·M·C⁻¹ that has to be re-expressed as Euler angles in ``target`` order."""

    plan: _PlannedJoint
    axis_frame: np.ndarray  # C
    axes: str  # the dof axes, in the order applied
    angles: np.ndarray  # (frames, len(axes)) degrees


def _plan_rotation(plan: _PlannedJoint, axis_frame: np.ndarray, axes: str, angles: np.ndarray,
                   pending: dict[str, list[_PendingRotation]]) -> None:
    """Give the joint its rotation channels: AMC values copied when C is the identity, else converted."""
    if not axes:
        return
    if _is_identity(axis_frame):
        # L = M = R_last ... R_first: BVH lists the same axes in reverse.
        plan.rotation_channels = tuple(f"{axis}rotation" for axis in reversed(axes))
        plan.angles = angles[:, ::-1]
        return
    target = axes[::-1] if len(axes) == 3 and len(set(axes)) == 3 else _DEFAULT_ORDER
    plan.rotation_channels = tuple(f"{axis}rotation" for axis in target)
    pending.setdefault(target, []).append(_PendingRotation(plan, axis_frame, axes, angles))


def acclaim_to_motion(skeleton: AsfSkeleton, amc: AmcMotion | None = None, frame_time: float = CMU_FRAME_TIME,
                      warnings: list[str] | None = None) -> Motion:
    """The common-model Motion whose world positions are the ASF/AMC's, frame for frame.

    Without ``amc`` the result is one frame of the base pose (every AMC value zero).
    """
    warnings = [] if warnings is None else warnings
    if amc is None:
        amc = AmcMotion(np.zeros((1, len(skeleton.root_order))), {}, np.array([1]))
    frames = amc.frame_count
    order = skeleton.depth_first()
    bones = {bone.name: bone for bone in skeleton.bones}
    parent_of = skeleton.parent_of()
    index_of = {ROOT_NAME: 0} | {name: n + 1 for n, name in enumerate(order)}
    pending: dict[str, list[_PendingRotation]] = {}

    def bone_values(bone: AsfBone) -> np.ndarray:
        values = amc.bones.get(bone.name)
        return np.zeros((frames, len(bone.dof))) if values is None else values

    # The root: AMC translations are added to the ASF's preset position (the root's OFFSET).
    root = _PlannedJoint(Joint(ROOT_NAME, -1, skeleton.root_position.copy(), ()))
    translations = [(n, token[1]) for n, token in enumerate(skeleton.root_order) if token.startswith("T")]
    rotations = [(n, token[1]) for n, token in enumerate(skeleton.root_order) if token.startswith("R")]
    if translations:
        root.position_channels = tuple(f"{axis}position" for _, axis in translations)
        root.positions = np.stack([amc.root[:, n] + skeleton.root_position["XYZ".index(axis)] for n, axis in translations], axis=1)
    root_frame = acclaim_rotation(skeleton.root_orientation, skeleton.root_axis)
    _plan_rotation(root, root_frame, "".join(axis for _, axis in rotations), amc.root[:, [n for n, _ in rotations]], pending)
    plans = [root]

    end_sites: list[EndSite] = []
    stretching_leaves = []
    axis_frames = _axis_frames([bones[name] for name in order])
    for name, axis_frame in zip(order, axis_frames):
        bone = bones[name]
        parent = bones.get(parent_of[name])
        rest_offset = parent.direction * parent.length if parent is not None else np.zeros(3)
        plan = _PlannedJoint(Joint(name, index_of[parent_of[name]], rest_offset, ()))
        values = bone_values(bone)
        _plan_rotation(plan, axis_frame, *_rotation_columns(bone.dof, values), pending)
        plan.positions = _translation(bone, values, axis_frame, parent, bone_values(parent) if parent else None, rest_offset)
        if plan.positions is not None:
            plan.position_channels = ("Xposition", "Yposition", "Zposition")
        plans.append(plan)
        if not skeleton.children.get(name):
            end_sites.append(EndSite(index_of[name], bone.direction * bone.length))
            if LENGTH_DOF in bone.dof:
                stretching_leaves.append(name)
    if stretching_leaves:
        warnings.append("the tips of " + ", ".join(stretching_leaves) + " use the rest length: an End Site cannot follow the 'l' dof")

    for target, items in pending.items():
        angles = matrix_to_euler_continuous(_local_rotations(items, frames), target)
        # C·M·C⁻¹ leaves round-off residues (1e-16 degrees) where M is the identity; a zero stays zero.
        angles[np.abs(angles) < 1e-10] = 0.0
        for slot, item in enumerate(items):
            item.plan.angles = angles[:, slot]

    columns: list[np.ndarray] = []
    for plan in plans:
        plan.joint.channels = plan.position_channels + plan.rotation_channels
        for block in (plan.positions, plan.angles):
            if block is not None and block.size:
                columns.extend(block.T)
    values = np.stack(columns, axis=1) if columns else np.zeros((frames, 0))
    return Motion(Skeleton([plan.joint for plan in plans], end_sites), values, frame_time, warnings, None, "asf/amc")


def _local_rotations(items: list[_PendingRotation], frames: int) -> np.ndarray:
    """``(frames, len(items), 3, 3)`` local rotations C·M·C⁻¹, one numpy pass per distinct dof list.

    M comes from the closed-form Euler entries FK uses; conjugating by a fixed C is a fixed
    linear map of M's nine entries (C ⊗ C), so each group is one batched matrix product.
    """
    local = np.empty((len(items), frames, 9))
    groups: dict[str, list[int]] = {}
    for slot, item in enumerate(items):
        groups.setdefault(item.axes, []).append(slot)
    for axes, slots in groups.items():
        frame = np.stack([items[slot].axis_frame for slot in slots])  # (B, 3, 3)
        angles = np.radians(np.stack([items[slot].angles for slot in slots]))  # (B, F, k)
        # Fixed axes applied first to last: M = R_last ... R_first, BVH's order reversed.
        turn = euler_rotations(angles[..., ::-1], axes[::-1]).reshape(len(slots), frames, 9)
        conjugate = np.einsum("bij,blk->biljk", frame, frame).reshape(len(slots), 9, 9)  # L[i,l] = C[i,j] M[j,k] C[l,k]
        local[slots] = turn @ np.swapaxes(conjugate, -1, -2)
    return np.moveaxis(local.reshape(len(items), frames, 3, 3), 0, 1)


def _translation(bone: AsfBone, values: np.ndarray, axis_frame: np.ndarray, parent: AsfBone | None,
                 parent_values: np.ndarray | None, rest_offset: np.ndarray) -> np.ndarray | None:
    """Per-frame local position of the bone's start, or None when it never leaves the rest offset.

    A bone's tx/ty/tz move its start along its own axes; the parent's ``l`` stretches the parent.
    """
    moved = any(d in TRANSLATION_DOFS for d in bone.dof)
    stretched = parent is not None and LENGTH_DOF in parent.dof
    if not moved and not stretched:
        return None
    frames = values.shape[0]
    position = np.broadcast_to(rest_offset, (frames, 3)).copy()
    if stretched:
        position += parent_values[:, [parent.dof.index(LENGTH_DOF)]] * parent.direction
    if moved:
        shift = np.zeros((frames, 3))
        for n, dof in enumerate(bone.dof):
            if dof in TRANSLATION_DOFS:
                shift[:, TRANSLATION_DOFS.index(dof)] = values[:, n]
        position += shift @ axis_frame.T
    return position


# ---------------------------------------------------------------- common model -> Acclaim


class AcclaimConversionError(ValueError):
    """The motion cannot be expressed as ASF/AMC (e.g. it has several roots)."""


def _asf_name(name: str, used: set[str]) -> str:
    """A bone name ASF can hold (no white space, no leading ``:`` or ``#``), unique among ``used``.

    >>> used = {"root"}
    >>> [_asf_name(n, used) for n in ["Left Arm", "root", ":Hips", "Left_Arm"]]
    ['Left_Arm', 'root_2', 'j_Hips', 'Left_Arm_2']
    """
    base = "_".join(name.split()) or "joint"
    if base[0] in ":#":
        base = "j_" + base.lstrip(":#")
    candidate, suffix = base, 2
    while candidate in used:
        candidate, suffix = f"{base}_{suffix}", suffix + 1
    used.add(candidate)
    return candidate


def acclaim_names(skeleton: Skeleton) -> list[str]:
    """The ASF bone name each joint gets: ``root`` for the root, the others made ASF-safe and unique."""
    used = {ROOT_NAME}
    return [ROOT_NAME if joint.parent < 0 else _asf_name(joint.name, used) for joint in skeleton.joints]


def _segment(vector: np.ndarray, tolerance: float) -> tuple[np.ndarray, float]:
    length = float(np.linalg.norm(vector))
    if length <= tolerance:
        return np.array([0.0, 0.0, 1.0]), 0.0
    return vector / length, length


def motion_to_acclaim(motion: Motion, name: str = "skeleton") -> tuple[AsfSkeleton, AmcMotion]:
    """ASF bones and AMC values with the same world positions as ``motion``.

    Every joint becomes a bone starting at the joint, with axis 0 0 0 (so the AMC holds the
    joint's own Euler angles, its dof listing BVH's rotation channels in reverse) and its tip
    at its first child (or End Site). Children and End Sites elsewhere hang from dof-less
    ``<child>_offset`` bones that carry the BVH OFFSET; the root's children likewise, since an
    ASF root has no length. Position channels become tx/ty/tz dofs relative to the OFFSET.
    """
    skeleton = motion.skeleton
    roots = [i for i, joint in enumerate(skeleton.joints) if joint.parent < 0]
    if len(roots) != 1:
        raise AcclaimConversionError(f"an ASF skeleton has exactly one root; this motion has {len(roots)}")
    tolerance = 1e-9 * skeleton.size()
    names = acclaim_names(skeleton)
    used = set(names)
    frames = motion.frame_count
    starts = skeleton.channel_starts
    kids: dict[int, list[int]] = {i: [] for i in range(len(skeleton.joints))}
    for index, joint in enumerate(skeleton.joints):  # one pass: asking each joint for its children is quadratic
        if joint.parent >= 0:
            kids[joint.parent].append(index)
    sites: dict[int, list[np.ndarray]] = {}
    for site in skeleton.end_sites:
        sites.setdefault(site.parent, []).append(site.offset)

    bones: list[AsfBone] = []
    children: dict[str, list[str]] = {}
    values: dict[str, np.ndarray] = {}
    tips: dict[int, np.ndarray] = {roots[0]: np.zeros(3)}  # each joint's bone tip in its own frame

    def joint_dofs(index: int) -> tuple[tuple[str, ...], np.ndarray]:
        joint = skeleton.joints[index]
        column = int(starts[index])
        translations = [(n, c) for n, c in enumerate(joint.channels) if c.endswith("position")]
        rotations = [(n, c) for n, c in enumerate(joint.channels) if c.endswith("rotation")][::-1]
        dof = tuple(f"t{c[0].lower()}" for _, c in translations) + tuple(f"r{c[0].lower()}" for _, c in rotations)
        table = [motion.values[:, column + n] - joint.offset["XYZ".index(c[0])] for n, c in translations]
        table += [motion.values[:, column + n] for n, c in rotations]
        return dof, (np.stack(table, axis=1) if table else np.zeros((frames, 0)))

    def attach(parent_index: int, parent_name: str, child_name: str, offset: np.ndarray) -> None:
        """Hang ``child_name`` at ``offset`` (in the parent joint's frame) below ``parent_name``."""
        gap = offset - tips[parent_index]
        if np.linalg.norm(gap) <= tolerance:
            children.setdefault(parent_name, []).append(child_name)
            return
        link = _asf_name(f"{child_name}_offset", used)
        direction, length = _segment(gap, tolerance)
        bones.append(AsfBone(link, direction, length, np.zeros(3), "XYZ"))
        children.setdefault(parent_name, []).append(link)
        children.setdefault(link, []).append(child_name)

    for index in depth_first_order(skeleton):
        joint = skeleton.joints[index]
        own_sites = sites.get(index, [])
        if joint.parent >= 0:
            targets = [skeleton.joints[k].offset for k in kids[index]] + own_sites
            tip = targets[0] if targets else np.zeros(3)
            direction, length = _segment(tip, tolerance)
            tips[index] = direction * length
            dof, table = joint_dofs(index)
            attach(joint.parent, names[joint.parent], names[index], joint.offset)
            bones.append(AsfBone(names[index], direction, length, np.zeros(3), "XYZ", dof))
            if dof:
                values[names[index]] = table
        # A leaf's first End Site is its bone's tip; any other End Site needs a bone of its own.
        linked_sites = own_sites[1:] if joint.parent >= 0 and not kids[index] else own_sites
        for number, offset in enumerate(linked_sites, start=2):
            end_name = _asf_name(f"{names[index]}_end{number}", used)
            gap = offset - tips[index]
            direction, length = _segment(gap, tolerance)
            bones.append(AsfBone(end_name, direction, length, np.zeros(3), "XYZ"))
            children.setdefault(names[index], []).append(end_name)

    root = skeleton.joints[roots[0]]
    root_dof, root_table = joint_dofs(roots[0])
    asf = AsfSkeleton(
        bones=bones,
        children=children,
        root_order=tuple(d.upper() for d in root_dof),
        root_axis="XYZ",
        root_position=root.offset.copy(),
        root_orientation=np.zeros(3),
        name=name,
        documentation=f"Converted from {motion.source.name if motion.source else 'a ' + motion.format.upper() + ' motion'}; "
                      f"the root joint was named {root.name}.",
    )
    return asf, AmcMotion(root_table, values, np.arange(1, frames + 1, dtype=np.int64))
