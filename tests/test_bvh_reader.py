"""The BVH reader: real-world quirks it accepts, and located errors for the rest."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import corpus_file, corpus_files
from tui_mocap import BvhError, load, positions
from tui_mocap.formats.bvh import parse_bvh

SIMPLE = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 10 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Chest
\t{
\t\tOFFSET 0 5 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 3 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.5
1 2 3 0 0 0 0 0 0
4 5 6 90 0 0 0 0 90
"""


def error_for(text: str) -> BvhError:
    with pytest.raises(BvhError) as caught:
        parse_bvh(text, "test.bvh")
    return caught.value


def test_simple_file_values_and_positions() -> None:
    motion = parse_bvh(SIMPLE, "simple.bvh")
    assert motion.skeleton.names == ["Hips", "Chest"]
    assert motion.skeleton.joints[1].parent == 0
    assert motion.frame_count == 2 and motion.frame_time == 0.5
    points = positions(motion)
    # Position channels replace the root OFFSET (0 10 0).
    np.testing.assert_allclose(points[0, 0], [1, 2, 3])
    np.testing.assert_allclose(points[0, 1], [1, 7, 3])
    np.testing.assert_allclose(points[0, 2], [1, 10, 3])
    # Frame 2: the root turns 90 degrees about Z, so "up" becomes -X.
    np.testing.assert_allclose(points[1, 1], [4 - 5, 5, 6], atol=1e-12)
    # The chest adds 90 degrees about Y, which leaves its own Y axis (the bone) alone.
    np.testing.assert_allclose(points[1, 2], [4 - 8, 5, 6], atol=1e-12)


@pytest.mark.parametrize("transform", [
    lambda t: t.replace("\n", "\r\n"),
    lambda t: t.replace("\n", "\r"),
    lambda t: t.replace("\t", "    "),
    lambda t: t.replace("End Site", "End site"),
    lambda t: t.replace("\n", "\n\n"),
    lambda t: t.replace("Frame Time: 0.5", "Frame Time:\t.5"),
    lambda t: t.replace("Frames: 2", "Frames:\t2"),
    lambda t: t.replace("1 2 3", "1e0 2.0E+00 3.000e-000"),
    lambda t: "\ufeff" + t,
])
def test_tolerated_variations_read_the_same(transform) -> None:
    expected = parse_bvh(SIMPLE)
    motion = parse_bvh(transform(SIMPLE))
    assert motion.skeleton.names == expected.skeleton.names
    np.testing.assert_allclose(motion.values, expected.values)
    assert motion.frame_time == expected.frame_time
    assert motion.warnings == []


def test_names_with_colons_and_non_ascii_letters() -> None:
    motion = parse_bvh(SIMPLE.replace("Hips", "mixamorig7:Hüfte").replace("Chest", "Brust Oben"))
    assert motion.skeleton.names == ["mixamorig7:Hüfte", "Brust Oben"]


def test_extra_data_lines_use_the_declared_count_with_a_warning() -> None:
    motion = parse_bvh(SIMPLE + "7 8 9 0 0 0 0 0 0\n")
    assert motion.frame_count == 2
    assert "1 data line(s) after the 2 declared frames" in motion.warnings[0]


def test_trailing_junk_is_ignored_with_a_warning() -> None:
    motion = parse_bvh(SIMPLE + "END OF FILE written by some exporter\n")
    assert motion.frame_count == 2
    assert motion.warnings == ["line 21: trailing lines after the motion data were ignored"]


def test_root_written_joint_is_read_as_root() -> None:
    motion = parse_bvh(SIMPLE.replace("ROOT Hips", "JOINT Hips"))
    assert motion.skeleton.joints[0].parent == -1
    assert "root is written JOINT" in motion.warnings[0]


def test_channels_zero_and_position_channels_on_any_joint() -> None:
    text = SIMPLE.replace("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 1 Yposition").replace(
        "0 0 0 0 0 0\n", "0 0 0 7\n").replace("90 0 0 0 0 90", "90 0 0 7")
    motion = parse_bvh(text)
    assert motion.skeleton.joints[1].channels == ("Yposition",)
    np.testing.assert_allclose(positions(motion)[0, 1], [1, 9, 3])  # Y position replaces OFFSET y=5
    zero = parse_bvh(SIMPLE.replace("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 0").replace(
        " 0 0 0\n", "\n").replace(" 0 0 90\n", "\n"))
    assert zero.skeleton.joints[1].channels == ()
    assert zero.values.shape == (2, 6)


def test_zero_frames() -> None:
    motion = parse_bvh(SIMPLE.split("Frames:")[0] + "Frames: 0\nFrame Time: 0.1\n")
    assert motion.values.shape == (0, 9)


@pytest.mark.parametrize("text, line, column, words", [
    ("", 1, 1, "empty file"),
    ("   \n\n", 1, 1, "empty file"),
    ("ROOT Hips\n{\n}\nMOTION\n", 1, 1, "expected HIERARCHY"),
    (SIMPLE.split("MOTION")[0], 15, 1, "expected MOTION"),  # the last character of the file
    (SIMPLE.replace("\t}\n}\nMOTION", "\t}\nMOTION"), 2, 6, "unbalanced braces"),
    (SIMPLE.replace("\t\t}\n\t}\n}", "\t\t}\n\t}\n}\n}"), 16, 1, "unbalanced braces"),
    (SIMPLE.replace("Zrotation Xrotation Yrotation\n\t\tEnd", "Zrotation Xrotation Wrotation\n\t\tEnd"), 9, 34, "unknown channel name"),
    (SIMPLE.replace("CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation"), 9, 12, "CHANNELS says 2 but 3"),
    (SIMPLE.replace("CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation"), 10, 3, "CHANNELS says 4 but 3"),
    (SIMPLE.replace("OFFSET 0 5 0", "OFFSET 0 5x 0"), 8, 12, "malformed number"),
    (SIMPLE.replace("OFFSET 0 5 0", "OFFSET 0 nan 0"), 8, 12, "non-finite"),
    (SIMPLE.replace("4 5 6 90", "4 5 6 9o"), 20, 7, "malformed number"),
    (SIMPLE.replace("4 5 6 90", "4 5 6 inf"), 20, 7, "non-finite"),
    (SIMPLE.replace("4 5 6 90", "4 5 6 NaN"), 20, 7, "non-finite"),
    (SIMPLE.replace("4 5 6 90 0", "4 5 6 90"), 20, 1, "has 8 values but the hierarchy has 9"),
    (SIMPLE.replace("1 2 3 0", "1 2 3 0 0"), 19, 1, "has 10 values"),
    (SIMPLE.replace("Frames: 2", "Frames: 3"), 17, 9, "only 2 frames found"),
    (SIMPLE.replace("Frames: 2", "Frames: 1000000000000"), 17, 9, "only 2 frames found"),
    (SIMPLE.replace("Frames: 2", "Frames: two"), 17, 9, "expected a frame count"),
    (SIMPLE.replace("Frame Time: 0.5", "Frame Time: 0"), 18, 13, "positive frame time"),
    (SIMPLE.replace("Frame Time: 0.5", "Time: 0.5"), 18, 1, "expected 'Frame Time:'"),
    (SIMPLE.replace("\t\tEnd Site", "\t\tEnd Sight"), 10, 7, "expected 'Site'"),
    (SIMPLE.replace("JOINT Chest\n\t{", "JOINT Chest\n\tOFFSET"), 7, 2, "expected '{'"),
    (SIMPLE.replace("\tOFFSET 0 10 0", "\tOFFSET 0 10 0\n\tBOGUS"), 5, 2, "unexpected 'BOGUS'"),
])
def test_errors_are_located(text: str, line: int, column: int, words: str) -> None:
    error = error_for(text)
    assert (error.line, error.column) == (line, column), str(error)
    assert words in str(error)
    assert str(error).startswith(f"test.bvh:{line}:{column}: error: ")


def test_error_names_what_was_found_and_expected() -> None:
    error = error_for(SIMPLE.replace("CHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd", "CHANNELS 3 Zrotation Xrotation Yrot\n\t\tEnd"))
    assert error.found == "Yrot" or "3 channel" in (error.expected or "")
    assert error.expected


def test_deep_hierarchy_has_no_recursion_limit() -> None:
    depth = 5000
    lines = ["HIERARCHY"]
    for level in range(depth):
        lines += [("ROOT" if level == 0 else "JOINT") + f" j{level}", "{", "OFFSET 0 1 0", "CHANNELS 1 Zrotation"]
    lines += ["End Site", "{", "OFFSET 0 1 0", "}"] + ["}"] * depth
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.1", " ".join(["1"] * depth)]
    motion = parse_bvh("\n".join(lines))
    assert len(motion.skeleton.joints) == depth
    points = positions(motion)
    assert points.shape == (1, depth + 1, 3)
    assert np.isfinite(points).all()
    from tui_mocap.formats.bvh import format_bvh
    assert parse_bvh(format_bvh(motion)).skeleton.names == motion.skeleton.names


CORPUS_BVH = corpus_files("bvh", "*.bvh") + corpus_files("peers", "*.bvh")


@pytest.mark.skipif(not CORPUS_BVH, reason="../shared/corpus not found beside the repository")
@pytest.mark.parametrize("path", CORPUS_BVH, ids=lambda p: p.name)
def test_every_corpus_file_loads(path) -> None:
    motion = load(path)
    assert motion.frame_count >= 1
    assert motion.values.shape == (motion.frame_count, motion.skeleton.channel_count)
    assert np.isfinite(positions(motion, slice(0, 3))).all()


def test_quirky_corpus_files_warn() -> None:
    boxing = load(corpus_file("bvh/human/cmu/Boxing_Toes.bvh"))
    assert boxing.frame_count == 3069 and "1 data line(s)" in boxing.warnings[0]
    tpose = load(corpus_file("bvh/human/mixamo/t-pose.bvh"))
    assert tpose.skeleton.joints[0].name == "Beta:Hips" and "JOINT" in tpose.warnings[0]
    mac = load(corpus_file("bvh/human/secondlife/~walk_Female.bvh"))  # CR line ends
    assert mac.frame_count == 31


def test_positions_match_the_bvh_toolbox_reference() -> None:
    import csv

    motion = load(corpus_file("peers/bvh-toolbox/walk01.bvh"))
    with open(corpus_file("peers/bvh-toolbox/walk01_pos.csv")) as stream:
        rows = list(csv.reader(stream))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    points = positions(motion)
    names = motion.skeleton.point_names
    compared = 0
    for name in names:
        column = header.index(f"{name}.x")
        np.testing.assert_allclose(points[: len(data), names.index(name)], data[:, column:column + 3], atol=1e-4)
        compared += 1
    assert compared == len(names) == 24


def test_position_channels_replace_offset_on_non_root_joints() -> None:
    # Bandai files carry their motion in the second joint's position channels; readers that
    # add OFFSET and channel disagree with Blender by hundreds of units here.
    motion = load(corpus_file("bvh/human/bandai/dataset-2_raise-up-both-hands_active_001.bvh"))
    hips = motion.skeleton.index("Hips") if "Hips" in motion.skeleton.names else 1
    start = int(motion.skeleton.channel_starts[hips])
    root_points = positions(motion)[:, 0]
    world = positions(motion)[:, hips]
    rotation = __import__("tui_mocap").forward_kinematics(motion)[1][:, 0]
    expected = root_points + np.einsum("fab,fb->fa", rotation, motion.values[:, start:start + 3])
    np.testing.assert_allclose(world, expected, atol=1e-9)
