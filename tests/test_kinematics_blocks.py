"""FK in frame blocks and level chunks gives what one frame at a time gives."""

from __future__ import annotations

import numpy as np
import pytest

from tui_mocap.kinematics import block_length, forward_kinematics, positions
from tui_mocap.motion import Motion
from tui_mocap.skeleton import EndSite, Joint, Skeleton


def _skeleton(joint_count: int, shape: str) -> Skeleton:
    root = Joint("root", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"))
    orders = [("Zrotation", "Xrotation", "Yrotation"), ("Xrotation", "Yrotation", "Zrotation"), ("Yrotation",), ()]
    joints = [root]
    for index in range(1, joint_count):
        parent = {"deep": index - 1, "wide": 0, "tree": (index - 1) // 2}[shape]
        joints.append(Joint(f"j{index}", parent, np.array([0.1 * index, 1.0, -0.5]), orders[index % len(orders)]))
    return Skeleton(joints=joints, end_sites=[EndSite(joint_count - 1, np.array([0.0, 2.0, 0.0])), EndSite(0, np.array([1.0, 0.0, 0.0]))])


@pytest.mark.parametrize(("joint_count", "shape"), [(22, "tree"), (300, "deep"), (300, "wide"), (300, "tree")])
def test_blocks_and_chunks_match_single_frames(joint_count: int, shape: str) -> None:
    skeleton = _skeleton(joint_count, shape)
    frames = 2 * block_length(joint_count, len(skeleton.levels())) + 3  # crosses two block boundaries
    values = np.random.default_rng(joint_count).uniform(-180, 180, (frames, skeleton.channel_count))
    world_pos, world_rot = forward_kinematics(skeleton, values)
    for frame in (0, frames // 2, frames - 1):
        pos, rot = forward_kinematics(skeleton, values[frame:frame + 1])
        np.testing.assert_allclose(world_pos[frame], pos[0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(world_rot[frame], rot[0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(positions(Motion(skeleton, values, 1 / 30)), world_pos)


def test_empty_motion_has_no_positions() -> None:
    skeleton = _skeleton(5, "tree")
    assert positions(Motion(skeleton, np.zeros((0, skeleton.channel_count)), 1 / 30)).shape == (0, 7, 3)
