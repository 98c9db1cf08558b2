"""Skeletons of thousands of bones read in one pass (bench/bench_formats.py times 1,000 and 12,000)."""

from __future__ import annotations

import numpy as np

from tui_mocap.formats.acclaim import acclaim_to_motion
from tui_mocap.formats.asf import parse_asf
from tui_mocap.formats.htr import parse_htr
from tui_mocap.rotations import euler_to_matrix

BONES = 3000


def chain_asf(bones: int) -> str:
    """An ASF of ``bones`` bones, every second one hanging from the previous (deep) or from the first (wide)."""
    lines = [":version 1.10", ":name many", ":root", "  order TX TY TZ RX RY RZ", "  axis XYZ", "  position 0 0 0",
             "  orientation 0 0 0", ":bonedata"]
    for i in range(1, bones + 1):
        lines += ["  begin", f"    id {i}", f"    name b{i}", "    direction 0 1 0", "    length 1", f"    axis 0 0 {i % 30} XYZ",
                  "    dof rx rz", "    limits (-180 180)", "           (-90 90)", "  end"]
    lines += [":hierarchy", "  begin", "    root b1"]
    lines += [f"    b{i} b{i + 1}" for i in range(1, bones, 2)]
    lines += ["    b1 " + " ".join(f"b{i}" for i in range(3, bones + 1, 2)), "  end", ""]
    return "\n".join(lines)


def test_asf_with_thousands_of_bones() -> None:
    skeleton = parse_asf(chain_asf(BONES))
    assert len(skeleton.bones) == BONES
    assert [skeleton.bone(f"b{i}").bone_id for i in (1, BONES // 2, BONES)] == [1, BONES // 2, BONES]
    motion = acclaim_to_motion(skeleton)
    assert len(motion.skeleton.joints) == BONES + 1
    assert len(motion.skeleton.levels()) == 4  # root, b1, the odd bones, the even bones below them


def many_segments_htr(segments: int, frames: int = 3) -> str:
    lines = ["[Header]", "FileType htr", "DataType HTRS", "FileVersion 1", f"NumSegments {segments}", f"NumFrames {frames}",
             "DataFrameRate 60", "EulerRotationOrder ZYX", "CalibrationUnits mm", "RotationUnits Degrees",
             "GlobalAxisofGravity Y", "BoneLengthAxis Y", "ScaleFactor 1.0", "[SegmentNames&Hierarchy]"]
    lines += [f"s{i} {'GLOBAL' if i == 1 else f's{i - 1}'}" for i in range(1, segments + 1)]
    lines += ["[BasePosition]"] + [f"s{i} 0 10 0 {i % 7} 0 {i % 5} 10" for i in range(1, segments + 1)]
    for i in range(1, segments + 1):
        lines += [f"[s{i}]"] + [f"{f + 1} 0 0 0 {f * 10} 2 3 1" for f in range(frames)]
    return "\n".join(lines + ["[EndOfFile]", ""])


def test_htr_with_thousands_of_segments_composes_base_and_frame_rotations() -> None:
    motion = parse_htr(many_segments_htr(BONES))
    skeleton = motion.skeleton
    assert len(skeleton.joints) == BONES and len(skeleton.end_sites) == 1
    assert len(skeleton.levels()) == BONES  # one chain
    starts = skeleton.channel_starts
    for index in (1, 5, BONES - 1):  # segment s{index + 1}: base rotation Rx = (index+1) % 7, Rz = (index+1) % 5
        number = index + 1
        angles = motion.values[:, starts[index]:starts[index] + 3]  # Z Y X
        expected = euler_to_matrix(np.array([number % 5, 0.0, number % 7]), "ZYX") @ euler_to_matrix(np.array([[3.0, 2.0, f * 10.0] for f in range(3)]), "ZYX")
        assert np.allclose(euler_to_matrix(angles, "ZYX"), expected, atol=1e-12)
