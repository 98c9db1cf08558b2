"""World positions of a BVH file as the PyPI readers ``bvhio`` and ``bvh`` see it.

``bvhio`` has its own forward kinematics (joints only, single precision). ``bvh`` (20tab)
only parses, so its joint tree, offsets, channel lists and frame values are run through a
small forward kinematics written here from the BVH definition (position channels replace
the OFFSET, ``CHANNELS 3 Zrotation Xrotation Yrotation`` is Rz·Rx·Ry), independent of
tui_mocap's. Both raise whatever the reader raises: a file a reader refuses fails the test.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def bvhio_joint_positions(path: Path, frames: list[int]) -> tuple[list[str], np.ndarray]:
    """Joint names (file order) and world positions ``(len(frames), joints, 3)`` from bvhio."""
    import bvhio

    root = bvhio.readAsHierarchy(str(path))
    layout = root.layout()
    names = [joint.Name for joint, _, _ in layout]
    points = np.empty((len(frames), len(layout), 3))
    for row, frame in enumerate(frames):
        root.loadPose(frame)
        points[row] = [tuple(joint.PositionWorld) for joint, _, _ in layout]
    return names, points


def _axis_rotation(axis: str, degrees: np.ndarray) -> np.ndarray:
    radians = np.radians(degrees)
    c, s = np.cos(radians), np.sin(radians)
    one, zero = np.ones_like(c), np.zeros_like(c)
    rows = {
        "X": [[one, zero, zero], [zero, c, -s], [zero, s, c]],
        "Y": [[c, zero, s], [zero, one, zero], [-s, zero, c]],
        "Z": [[c, -s, zero], [s, c, zero], [zero, zero, one]],
    }[axis]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def bvh_package_positions(path: Path, frames: list[int]) -> tuple[list[str], np.ndarray]:
    """Point names (joints in file order, then End Sites as ``<joint>_End``) and world
    positions ``(len(frames), points, 3)`` from what the ``bvh`` package parses."""
    from bvh import Bvh

    with open(path) as stream:
        parsed = Bvh(stream.read())
    names = parsed.get_joints_names()
    width = sum(len(parsed.joint_channels(name)) for name in names)
    values = np.array(parsed.frames, dtype=np.float64).reshape(len(parsed.frames), width)[frames]
    column = 0
    world_rotation: dict[str, np.ndarray] = {}
    world_position: dict[str, np.ndarray] = {}
    site_names, site_points = [], []
    sites_of: dict[str, int] = {}
    for name in names:
        offset = np.array(parsed.joint_offset(name), dtype=np.float64)
        channels = parsed.joint_channels(name)
        translation = np.broadcast_to(offset, (len(frames), 3)).copy()
        rotation = np.broadcast_to(np.eye(3), (len(frames), 3, 3)).copy()
        for channel in channels:
            axis, kind = channel[0].upper(), channel[1:].lower()
            if kind == "position":
                translation[:, "XYZ".index(axis)] = values[:, column]
            else:
                rotation = rotation @ _axis_rotation(axis, values[:, column])
            column += 1
        parent = parsed.joint_parent(name)
        if parent is None:
            world_rotation[name], world_position[name] = rotation, translation
        else:
            above = world_rotation[parent.name]
            world_position[name] = world_position[parent.name] + np.einsum("fab,fb->fa", above, translation)
            world_rotation[name] = above @ rotation
        for child in parsed.get_joint(name).children:
            if child.value[:2] == ["End", "Site"]:
                site_offset = np.array([float(v) for v in child["OFFSET"]])
                sites_of[name] = sites_of.get(name, 0) + 1
                site_names.append(f"{name}_End" + (str(sites_of[name]) if sites_of[name] > 1 else ""))
                site_points.append(world_position[name] + np.einsum("fab,b->fa", world_rotation[name], site_offset))
    joints = np.stack([world_position[name] for name in names], axis=1)
    points = np.concatenate([joints, np.stack(site_points, axis=1)], axis=1) if site_points else joints
    return names + site_names, points


def odd_layouts_motion():
    """A small motion with every layout importers stumble on: a root without position
    channels, ``CHANNELS 0``, one and two rotation channels, position channels only, a
    leaf joint without End Site, two End Sites on one joint, a name with a space, a
    repeated name."""
    from tui_mocap import EndSite, Joint, Motion, Skeleton

    joints = [
        Joint("root", -1, np.array([1.0, 2.0, 3.0]), ("Zrotation", "Xrotation", "Yrotation")),
        Joint("hip joint", 0, np.array([0.0, -1.0, 0.5]), ()),
        Joint("Site", 1, np.array([0.0, -2.0, 0.0]), ("Yrotation",)),
        Joint("slider", 2, np.array([0.3, -2.0, 0.0]), ("Xposition", "Yposition", "Zposition")),
        Joint("Site", 3, np.array([0.0, -1.0, 0.4]), ("Xrotation", "Zrotation")),
        Joint("spine", 0, np.array([0.0, 2.0, 0.0]), ("Zrotation", "Yrotation", "Xrotation")),
    ]
    skeleton = Skeleton(joints, [EndSite(5, np.array([0.0, 1.5, 0.0])), EndSite(5, np.array([0.5, 1.0, 0.0]))])
    rng = np.random.default_rng(3)
    values = rng.uniform(-170, 170, (6, skeleton.channel_count))
    slider = int(skeleton.channel_starts[3])
    values[:, slider : slider + 3] = rng.uniform(-2, 2, (6, 3))
    return Motion(skeleton, values)
