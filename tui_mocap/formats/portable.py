"""Portable BVH: a channel layout every common importer reads, with the same world positions.

BVH lets a joint list any subset of the six channels, and real files do (``CHANNELS 2
Zrotation Yrotation`` for an ASF bone with two degrees of freedom, ``CHANNELS 0`` for one
with none). Importers are less tolerant than the format: Blender's (3.4) fails on a joint
with 1 or 2 rotation channels and on ``Frames: 0``, and readers that look joints up by
name misplace repeated names. A portable motion gives every joint exactly three rotation
channels (zeros where the source has no such degree of freedom), names that are single
tokens used once, and at least one frame. A rotation by zero degrees is the identity
wherever it sits in the product, so every pose, and so every world position, is unchanged.

:func:`portable_motion` makes the layout; :func:`portability_warnings` says what in a
motion's own layout an importer would stumble on, for ``validate``.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from ..motion import Motion
from ..skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, EndSite, Joint, Skeleton, rotation_order

CHANNEL_LAYOUTS = ("portable", "exact")
# Tried after the orders the skeleton itself uses: BVH's most common order first.
_FALLBACK_ORDERS = ("ZXY", "ZYX", "XYZ", "XZY", "YXZ", "YZX")
_BLENDER = "Blender's importer"


def is_subsequence(part: str, whole: str) -> bool:
    """Whether the letters of ``part`` appear in ``whole`` in the same order.

    >>> is_subsequence("ZY", "ZXY"), is_subsequence("YZ", "ZXY")
    (True, False)
    """
    letters = iter(whole)
    return all(letter in letters for letter in part)


def full_rotation_order(axes: str, preferred: tuple[str, ...] = ()) -> str:
    """A three-axis order that keeps ``axes`` (a joint's rotation axes) in their order.

    The first of ``preferred`` (e.g. the orders the other joints use) that fits wins, so a
    padded joint reads like its neighbours.

    >>> full_rotation_order("ZY", ("ZXY",)), full_rotation_order("YZ", ("ZXY",)), full_rotation_order("")
    ('ZXY', 'XYZ', 'ZXY')
    """
    for order in (*preferred, *_FALLBACK_ORDERS):
        if is_subsequence(axes, order):
            return order
    raise ValueError(f"not a rotation order: {axes!r}")  # only repeated axes get here


def portable_names(names: list[str]) -> list[str]:
    """Joint names as one token each (white space becomes ``_``), each used once: importers
    look joints up by name, so a repeated name misplaces joints (a later one gets ``_2``...).

    >>> portable_names(["Site", "Left Arm", "Site", "Site_2", "Site"])
    ['Site', 'Left_Arm', 'Site_3', 'Site_2', 'Site_4']
    """
    tokens = ["_".join(name.split()) or "joint" for name in names]
    used = set(tokens)
    seen: set[str] = set()
    result = []
    for token in tokens:
        candidate, suffix = token, 2
        if token in seen:
            while candidate in used:
                candidate, suffix = f"{token}_{suffix}", suffix + 1
            used.add(candidate)
        seen.add(candidate)
        result.append(candidate)
    return result


def _rotation_count(joint: Joint) -> int:
    return sum(channel in ROTATION_CHANNELS for channel in joint.channels)


def needs_portable_layout(motion: Motion) -> bool:
    """Whether :func:`portable_motion` would change anything."""
    skeleton = motion.skeleton
    return (motion.frame_count == 0 or any(_rotation_count(joint) != 3 for joint in skeleton.joints)
            or portable_names(skeleton.names) != skeleton.names)


def rest_pose_values(skeleton: Skeleton) -> np.ndarray:
    """One frame ``(1, channels)`` of the rest pose: no rotation, position channels at OFFSET
    (they replace it, so the OFFSET is their rest value).

    >>> rest_pose_values(Skeleton([Joint("a", -1, np.array([1.0, 2, 3]), ("Xposition", "Zrotation"))]))
    array([[1., 0.]])
    """
    row = [joint.offset[POSITION_CHANNELS.index(c)] if c in POSITION_CHANNELS else 0.0
           for joint in skeleton.joints for c in joint.channels]
    return np.array([row], dtype=np.float64).reshape(1, skeleton.channel_count)


def portable_motion(motion: Motion) -> Motion:
    """``motion`` with three rotation channels on every joint, at least one frame, and
    joint names that are single tokens used once (see :func:`portable_names`).

    Joints that already rotate about three axes keep their channels untouched. Others keep
    their position channels (first, as is usual) and their rotation channels in their
    order, with the missing axes inserted at zero to make a three-axis order the skeleton
    already uses where one fits. A motion without frames gets one frame of the rest pose.
    Offsets, End Sites and every world position stay as they were.

    >>> skeleton = Skeleton([Joint("hip", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")),
    ...                      Joint("clavicle", 0, np.array([0, 1.0, 0]), ("Zrotation", "Yrotation")),
    ...                      Joint("finger", 1, np.array([0, 1.0, 0]))])
    >>> portable = portable_motion(Motion(skeleton, np.arange(8.0).reshape(1, 8)))
    >>> [" ".join(joint.channels) for joint in portable.skeleton.joints[1:]]
    ['Zrotation Xrotation Yrotation', 'Zrotation Xrotation Yrotation']
    >>> portable.values.tolist()
    [[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.0, 7.0, 0.0, 0.0, 0.0]]
    """
    if not needs_portable_layout(motion):
        return motion
    skeleton = motion.skeleton
    values = motion.values if motion.frame_count else rest_pose_values(skeleton)
    usual = tuple(order for order, _ in Counter(
        rotation_order(joint.channels) for joint in skeleton.joints if _rotation_count(joint) == 3).most_common())
    starts = skeleton.channel_starts
    joints: list[Joint] = []
    sources: list[int] = []  # for every new column, the old column or -1 for a zero
    names = portable_names(skeleton.names)
    for index, joint in enumerate(skeleton.joints):
        columns = {channel: int(starts[index]) + n for n, channel in enumerate(joint.channels)}
        if _rotation_count(joint) == 3:
            channels = joint.channels
        else:
            order = full_rotation_order(rotation_order(joint.channels), usual)
            channels = tuple(c for c in joint.channels if c in POSITION_CHANNELS) + tuple(f"{axis}rotation" for axis in order)
        joints.append(Joint(names[index], joint.parent, joint.offset.copy(), channels))
        sources.extend(columns.get(channel, -1) for channel in channels)
    source = np.asarray(sources, dtype=np.int64)
    padded = np.concatenate([values, np.zeros((values.shape[0], 1))], axis=1)  # column -1 reads 0
    end_sites = [EndSite(site.parent, site.offset.copy()) for site in skeleton.end_sites]
    return Motion(Skeleton(joints, end_sites), padded[:, source], motion.frame_time, list(motion.warnings),
                  motion.source, motion.format)


def with_channel_layout(motion: Motion, channels: str = "portable") -> Motion:
    """The motion a BVH writer writes: ``"portable"`` (the default) or ``"exact"`` (as given)."""
    if channels not in CHANNEL_LAYOUTS:
        raise ValueError(f"channels must be one of {', '.join(CHANNEL_LAYOUTS)}, got {channels!r}")
    return motion if channels == "exact" else portable_motion(motion)


def writing_notes(motion: Motion, channels: str = "portable") -> list[str]:
    """What the portable layout changes that a user would not expect, as warnings.

    >>> writing_notes(Motion(Skeleton([Joint("a", -1, np.zeros(3), ("Zrotation",))]), np.zeros((0, 1))))
    ['the motion has no frames: wrote the rest pose as one frame, since importers refuse Frames: 0 (--channels exact keeps Frames: 0)']
    """
    if channels == "portable" and motion.frame_count == 0:
        return ["the motion has no frames: wrote the rest pose as one frame, since importers refuse Frames: 0 (--channels exact keeps Frames: 0)"]
    return []


def _listed(names: list[str], limit: int = 4) -> str:
    shown = ", ".join(names[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")


def portability_warnings(motion: Motion) -> list[str]:
    """What in a BVH motion's layout other importers would fail on or read differently.

    >>> skeleton = Skeleton([Joint("hip", -1, np.zeros(3), ("Zrotation", "Xrotation", "Yrotation")),
    ...                      Joint("clavicle", 0, np.array([0, 1.0, 0]), ("Zrotation", "Yrotation"))])
    >>> portability_warnings(Motion(skeleton, np.zeros((0, 5))))  # doctest: +NORMALIZE_WHITESPACE
    ["Blender's importer fails on joints with 2 rotation channels (clavicle);
      `tui-mocap convert` writes 3",
     "Blender's importer fails on Frames: 0; `tui-mocap convert` writes the rest pose as one frame"]
    """
    skeleton = motion.skeleton
    warnings: list[str] = []
    by_count: dict[int, list[str]] = {}
    for joint in skeleton.joints:
        by_count.setdefault(_rotation_count(joint), []).append(joint.name)
    for count in (1, 2):
        if count in by_count:
            channel_word = "channel" if count == 1 else "channels"
            warnings.append(f"{_BLENDER} fails on joints with {count} rotation {channel_word} ({_listed(by_count[count])}); "
                            "`tui-mocap convert` writes 3")
    if motion.frame_count == 0:
        warnings.append(f"{_BLENDER} fails on Frames: 0; `tui-mocap convert` writes the rest pose as one frame")
    moved = [joint.name for joint in skeleton.joints if joint.parent >= 0 and any(c in POSITION_CHANNELS for c in joint.channels)]
    if moved:
        warnings.append(f"position channels below the root ({_listed(moved)}): importers disagree on them "
                        "(Blender and bvhio replace the OFFSET with them, others add them or ignore them)")
    repeated = [name for name, count in Counter(skeleton.names).items() if count > 1]
    if repeated:
        warnings.append(f"joint names repeat ({_listed(repeated)}): Blender's importer and others that look joints up "
                        "by name place them wrongly; `tui-mocap convert` numbers the repeats")
    return warnings
