"""ASF/AMC: kinematics against the CMU BVH conversion, exact conversion to BVH, round trips."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import corpus_file

from tui_mocap import load, positions, save
from tui_mocap.cli import main
from tui_mocap.formats.acclaim import acclaim_names, acclaim_rotation
from tui_mocap.formats.amc import parse_amc, read_amc
from tui_mocap.formats.asf import parse_asf


@pytest.fixture(scope="module")
def cmu_amc():
    return read_amc(corpus_file("asfamc/cmu/01_01.amc"))


@pytest.fixture(scope="module")
def cmu_bvh():
    return load(corpus_file("bvh/human/cmu/01_01.bvh"))


def bone_vectors(motion, frames=slice(None)) -> dict[int, np.ndarray]:
    """For each joint with a child or End Site, the vector from it to its first one."""
    skeleton = motion.skeleton
    points = positions(motion, frames)
    count = len(skeleton.joints)
    vectors = {}
    for joint in range(count):
        kids = skeleton.children(joint)
        sites = [count + n for n, site in enumerate(skeleton.end_sites) if site.parent == joint]
        tip = kids[0] if kids else (sites[0] if sites else None)
        if tip is not None:
            vectors[joint] = points[:, tip] - points[:, joint]
    return vectors


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = (a * b).sum(-1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


def test_cmu_bone_directions_match_the_cmu_bvh_frame_for_frame(cmu_amc, cmu_bvh):
    bvh = cmu_bvh
    assert (cmu_amc.skeleton.parents == bvh.skeleton.parents).all()
    assert bvh.frame_count == cmu_amc.frame_count + 1  # the BVH adds a rest pose first
    ours, theirs = bone_vectors(cmu_amc), bone_vectors(bvh, slice(1, None))
    compared = 0
    for joint, vector in ours.items():
        if np.linalg.norm(theirs[joint], axis=-1).min() < 1e-6:
            continue  # the BVH drops the thorax and wrist lengths
        # The BVH is written with 5 decimals, so directions agree to about 1e-3 degrees.
        assert angle_between(vector, theirs[joint]).max() < 2e-3, cmu_amc.skeleton.names[joint]
        compared += 1
    assert compared == 27


def test_cmu_root_positions_match_the_cmu_bvh(cmu_amc, cmu_bvh):
    bvh = cmu_bvh
    root_ours = positions(cmu_amc)[:, 0]
    root_theirs = positions(bvh, slice(1, None))[:, 0]
    assert np.abs(root_ours - root_theirs).max() < 1e-4


@pytest.mark.parametrize("relative", ["asfamc/cmu/01_01.amc", "asfamc/other/priman.amc", "asfamc/other/walk_01.amc", "asfamc/cmu/01.asf"])
def test_convert_to_bvh_keeps_every_world_position(relative, tmp_path, capsys):
    source_path = corpus_file(relative)
    out = tmp_path / "out.bvh"
    assert main(["convert", str(source_path), "-o", str(out)]) == 0
    source, converted = load(source_path), load(out)
    assert converted.skeleton.point_names == source.skeleton.point_names
    error = np.abs(positions(source) - positions(converted)).max()
    assert error <= 1e-4 * source.skeleton.size()


def test_asf_alone_is_the_base_pose_of_the_motion(cmu_amc):
    base = load(corpus_file("asfamc/cmu/01.asf"))
    assert base.frame_count == 1 and not base.values.any()
    zeroed = type(cmu_amc)(cmu_amc.skeleton, np.zeros((1, cmu_amc.skeleton.channel_count)))
    assert np.abs(positions(base) - positions(zeroed)).max() < 1e-12


def test_amc_round_trip_keeps_positions(cmu_amc, tmp_path):
    save(cmu_amc, tmp_path / "copy.amc")
    assert (tmp_path / "copy.asf").exists()
    back = load(tmp_path / "copy.amc")
    assert back.skeleton.point_names == cmu_amc.skeleton.point_names
    assert np.abs(positions(back) - positions(cmu_amc)).max() <= 1e-5 * cmu_amc.skeleton.size()


@pytest.mark.parametrize("relative", [
    "bvh/human/cmu/01_01.bvh",
    "bvh/human/secondlife/kneel.bvh",  # mixed rotation orders per joint
    "bvh/animal/truebones_elephant_idle1.bvh",  # position channels on every joint
    "bvh/human/mixamo/t-pose.bvh",  # duplicate joint names, CHANNELS 0, no End Sites
])
def test_bvh_to_asf_amc_round_trip_keeps_positions(relative, tmp_path):
    source = load(corpus_file(relative))
    source.values = source.values[:200]
    save(source, tmp_path / "take.amc")
    back = load(tmp_path / "take.amc")
    assert back.frame_time == pytest.approx(source.frame_time)
    names = acclaim_names(source.skeleton)
    index = [back.skeleton.names.index(name) for name in names]
    joints = len(source.skeleton.joints)
    error = np.abs(positions(source)[:, :joints] - positions(back)[:, index]).max()
    assert error <= 1e-5 * source.skeleton.size()


def test_written_asf_alone_reads_back_as_the_base_pose(tmp_path):
    source = load(corpus_file("bvh/human/cmu/01_01.bvh"))
    save(source, tmp_path / "rig.asf")
    back = load(tmp_path / "rig.asf")
    zero = type(source)(source.skeleton, np.zeros((1, source.skeleton.channel_count)))
    index = [back.skeleton.names.index(name) for name in acclaim_names(source.skeleton)]
    error = np.abs(positions(zero)[:, : len(index)] - positions(back)[:, index]).max()
    assert error <= 1e-5 * source.skeleton.size()


# ---------------------------------------------------------------- general ASF semantics

ASF_GENERAL = """\
# a skeleton exercising axes, dof orders, translations and stretching
:version 1.10
:name test
:units
  mass 1.0
  length 1.0
  angle deg
:documentation
  hand written
:root
  order RY TX RZ TY RX TZ
  axis ZXY
  position 1 2 3
  orientation 10 -20 30
:bonedata
  begin
    id 1
    name spine
    direction 0 1 0
    length 2
    axis 15 -40 70 YZX
    dof rz rx ty l
    limits (-180 180) (-90 90) (-1 1)
           (0 1)
  end
  begin
    id 2
    name arm
    direction 0.6 0 0.8
    length 1.5
    axis 0 0 0 XYZ
    dof ry tx
  end
  begin
    id 3
    name leg
    direction 0, -1, 0
    length 3
    axis 30 0 -10 XYZ
    dof rx ry rz
  end
:hierarchy
  begin
    root spine leg
    spine arm
  end
"""


def reference_positions(asf_text: str, rows: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Straight from the ASF definition, one bone and one frame at a time (slow on purpose)."""
    skeleton = parse_asf(asf_text)
    frames = len(rows["root"])
    out: dict[str, list[np.ndarray]] = {}
    for f in range(frames):
        root_values = dict(zip(skeleton.root_order, rows["root"][f]))
        c_root = acclaim_rotation(skeleton.root_orientation, skeleton.root_axis)
        rot_tokens = [t for t in skeleton.root_order if t.startswith("R")]
        m_root = acclaim_rotation(np.array([root_values[t] for t in rot_tokens]), "".join(t[1] for t in rot_tokens))
        world = {"root": c_root @ m_root @ c_root.T}
        tip = {"root": skeleton.root_position + np.array([root_values.get(f"T{a}", 0.0) for a in "XYZ"])}
        out.setdefault("root", []).append(tip["root"])
        parent_of = skeleton.parent_of()
        for name in skeleton.depth_first():
            bone = skeleton.bone(name)
            values = dict(zip(bone.dof, rows[name][f])) if name in rows else {}
            c = acclaim_rotation(bone.axis, bone.axis_order)
            rot = [d for d in bone.dof if d.startswith("r")]
            m = acclaim_rotation(np.array([values.get(d, 0.0) for d in rot]), "".join(d[1].upper() for d in rot))
            parent = parent_of[name]
            world[name] = world[parent] @ c @ m @ c.T
            shift = c @ np.array([values.get(f"t{a}", 0.0) for a in "xyz"])
            start = tip[parent] + world[parent] @ shift
            out.setdefault(name, []).append(start)
            tip[name] = start + world[name] @ (bone.direction * (bone.length + values.get("l", 0.0)))
    return {name: np.array(points) for name, points in out.items()}


def test_general_axes_dof_orders_translations_and_stretch_follow_the_definition():
    rng = np.random.default_rng(7)
    frames = 6
    rows = {"root": rng.uniform(-90, 90, (frames, 6)), "spine": rng.uniform(-90, 90, (frames, 4)),
            "arm": rng.uniform(-90, 90, (frames, 2)), "leg": rng.uniform(-90, 90, (frames, 3))}
    rows["spine"][:, 2:] /= 100  # ty and l are lengths
    rows["arm"][:, 1] /= 100
    lines = [":FULLY-SPECIFIED", ":DEGREES"]
    for f in range(frames):
        lines.append(str(f + 1))
        lines.extend(f"{name} " + " ".join(repr(float(v)) for v in rows[name][f]) for name in ("root", "leg", "arm", "spine"))
    skeleton = parse_asf(ASF_GENERAL)
    from tui_mocap.formats.acclaim import acclaim_to_motion

    motion = acclaim_to_motion(skeleton, parse_amc("\n".join(lines) + "\n", skeleton))
    ours = positions(motion)
    expected = reference_positions(ASF_GENERAL, rows)
    for name, points in expected.items():
        assert np.abs(ours[:, motion.skeleton.names.index(name)] - points).max() < 1e-9, name


def test_radians_equal_degrees():
    skeleton = parse_asf(ASF_GENERAL)
    degrees = ":DEGREES\n1\nroot 10 1 20 2 30 3\nspine 40 50 0.1 0.2\narm 60 0.3\nleg 70 80 90\n"
    radians = ":RADIANS\n1\nroot {} 1 {} 2 {} 3\nspine {} {} 0.1 0.2\narm {} 0.3\nleg {} {} {}\n".format(
        *np.radians([10, 20, 30, 40, 50, 60, 70, 80, 90]).tolist())
    a, b = parse_amc(degrees, skeleton), parse_amc(radians, skeleton)
    assert np.allclose(a.root, b.root) and all(np.allclose(a.bones[n], b.bones[n]) for n in a.bones)


def test_regular_and_line_by_line_parsers_agree():
    skeleton = parse_asf(ASF_GENERAL)
    frames = ["1", "root 1 2 3 4 5 6", "spine 7 8 9 10", "arm 11 12", "leg 13 14 15",
              "2", "root 6 5 4 3 2 1", "spine 1 2 3 4", "arm 5 6", "leg 7 8 9"]
    regular = parse_amc("\n".join(frames) + "\n", skeleton)
    shuffled = frames[:1] + frames[4:0:-1] + ["# a comment"] + frames[5:6] + frames[9:5:-1]
    mixed = parse_amc("\n".join(shuffled) + "\n", skeleton)
    assert np.array_equal(regular.root, mixed.root)
    assert all(np.array_equal(regular.bones[n], mixed.bones[n]) for n in regular.bones)
    assert regular.frame_numbers.tolist() == [1, 2]


# ---------------------------------------------------------------- located errors

AMC_HEADER = ":FULLY-SPECIFIED\n:DEGREES\n"


@pytest.mark.parametrize("body, line, column, words", [
    ("1\nroot 1 2 3 4 5 6\nspine 1 2 3 4\narm 1 2\nleg 1 2 3\nhand 1\n", 8, 1, "bone not in the skeleton"),
    ("1\nroot 1 2 3 4 5 6\nspine 1 2 3\narm 1 2\nleg 1 2 3\n", 5, 12, "takes 4 values but 3"),
    # the right number of values per frame, one of them on the wrong line
    ("1\nroot 1 2 3 4 5 6\nspine 1 2 3\narm 1 2 3\nleg 1 2 3\n2\nroot 1 2 3 4 5 6\nspine 1 2 3 4\narm 1 2\nleg 1 2 3\n", 5, 12, "takes 4 values but 3"),
    ("1\nroot 1 2 3 4 5 6\nspine 1 2 3 4 5\narm 1 2\nleg 1 2 3\n", 5, 15, "takes 4 values but 5"),
    ("1\nroot 1 2 3 4 5 6\nspine 1 2 x 4\narm 1 2\nleg 1 2 3\n", 5, 11, "malformed number"),
    ("1\nroot 1 2 3 4 5 nan\nspine 1 2 3 4\narm 1 2\nleg 1 2 3\n", 4, 16, "non-finite"),
    ("1\nroot 1 2 3 4 5 6\narm 1 2\nleg 1 2 3\n", 3, 1, "lacks bone 'spine'"),
    ("root 1 2 3 4 5 6\n", 3, 1, "expected a frame number"),
    ("1\nroot 1 2 3 4 5 6\nroot 1 2 3 4 5 6\n", 5, 1, "appears twice"),
])
def test_amc_errors_are_located(body, line, column, words):
    from tui_mocap.errors import AmcError

    with pytest.raises(AmcError) as caught:
        parse_amc(AMC_HEADER + body, parse_asf(ASF_GENERAL), "take.amc")
    error = caught.value
    assert (error.line, error.column) == (line, column) and words in error.message, str(error)


@pytest.mark.parametrize("old, new, where, words", [
    ("    dof rz rx ty l\n", "    dof rz rx ty q\n", "dof rz rx ty q", "unknown degree of freedom"),
    ("           (0 1)\n", "", "    limits", "3 limits for 4 degrees of freedom"),
    ("    spine arm\n", "    spine hand\n", "    spine hand", "unknown bone in :hierarchy"),
    ("    name leg\n", "    name lower\n", "    root spine leg", "unknown bone in :hierarchy"),
    ("    root spine leg\n", "    root spine\n", "    id 3", "not connected to the root"),
    ("    length 1.5\n", "    length 1.5x\n", "length 1.5x", "malformed number"),
    ("  axis ZXY\n", "  axis ZZY\n", "axis ZZY", "expected an axis order"),
    ("    axis 0 0 0 XYZ\n", "    axis 0 0 XYZ\n", "axis 0 0 XYZ", "expected a number"),
    (":root\n", ":rooot\n", None, "no :root section"),
])
def test_asf_errors_are_located(old, new, where, words):
    from tui_mocap.errors import AsfError

    assert old in ASF_GENERAL
    text = ASF_GENERAL.replace(old, new)
    lines = text.split("\n")
    # The line the error points at: the edited line, the bone's block, or the end of the file.
    expected_line = len(lines) if where is None else next(n for n, line in enumerate(lines, 1) if where in line)
    if where == "    id 3":
        expected_line -= 1  # the bone's 'begin'
    with pytest.raises(AsfError) as caught:
        parse_asf(text, "rig.asf")
    assert caught.value.line == expected_line and words in caught.value.message, str(caught.value)


def test_cli_reports_located_errors_without_traceback(tmp_path, capsys):
    bad = tmp_path / "rig.asf"
    bad.write_text(ASF_GENERAL.replace("    length 1.5\n", "    length 1.5x\n"))
    assert main(["info", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:30:12: error: a malformed number") and "Traceback" not in err


# ---------------------------------------------------------------- finding the skeleton


def _motion_text() -> str:
    return AMC_HEADER + "1\nroot 1 2 3 4 5 6\nspine 1 2 0 0\narm 1 0\nleg 1 2 3\n"


@pytest.mark.parametrize("asf_name, amc_name", [("walk.asf", "walk.amc"), ("07.asf", "07_12.amc"), ("anything.asf", "take.amc")])
def test_skeleton_is_found_beside_the_motion(asf_name, amc_name, tmp_path):
    (tmp_path / asf_name).write_text(ASF_GENERAL)
    (tmp_path / amc_name).write_text(_motion_text())
    assert load(tmp_path / amc_name).frame_count == 1


def test_same_stem_wins_over_subject_and_skeleton_option_overrides(tmp_path):
    (tmp_path / "07.asf").write_text(ASF_GENERAL)
    (tmp_path / "07_12.asf").write_text(ASF_GENERAL.replace("length 3\n", "length 5\n"))
    (tmp_path / "07_12.amc").write_text(_motion_text())
    assert load(tmp_path / "07_12.amc").skeleton.end_sites[-1].offset[1] == pytest.approx(-5)
    chosen = load(tmp_path / "07_12.amc", skeleton=tmp_path / "07.asf")
    assert chosen.skeleton.end_sites[-1].offset[1] == pytest.approx(-3)


def test_ambiguous_skeleton_asks_for_the_option(tmp_path, capsys):
    (tmp_path / "a.asf").write_text(ASF_GENERAL)
    (tmp_path / "b.asf").write_text(ASF_GENERAL)
    (tmp_path / "take.amc").write_text(_motion_text())
    assert main(["info", str(tmp_path / "take.amc")]) == 1
    err = capsys.readouterr().err
    assert "pass --skeleton" in err and "2 .asf files" in err
    assert main(["info", "--skeleton", str(tmp_path / "b.asf"), str(tmp_path / "take.amc")]) == 0


def test_skeleton_option_on_other_files_is_a_usage_error(capsys):
    assert main(["info", "--skeleton", "x.asf", "walk.bvh"]) == 2


def test_cmu_subject_skeleton_is_found_in_the_corpus(capsys):
    take = corpus_file("asfamc/cmu/01_01.amc")  # no 01_01.asf beside it: the subject's 01.asf is used
    assert main(["validate", str(take)]) == 0


def test_cmu_takes_use_the_one_call_per_bone_parser():
    from tui_mocap.formats.amc import _header_lines, _parse_regular_body
    from tui_mocap.formats.asf import read_asf_skeleton
    from tui_mocap.formats.text import read_text

    skeleton = read_asf_skeleton(corpus_file("asfamc/cmu/01.asf"))
    text = read_text(corpus_file("asfamc/cmu/01_01.amc"))
    regular = _parse_regular_body(text[_header_lines(text)[1]:], skeleton)
    assert regular is not None and regular.frame_count == 2751


def test_several_roots_cannot_become_asf(tmp_path, capsys):
    bva = Path(__file__).parent / "data" / "two_segments.bva"
    assert main(["convert", str(bva), "-o", str(tmp_path / "out.amc")]) == 1
    assert "exactly one root; this motion has 2" in capsys.readouterr().err
    assert not (tmp_path / "out.amc").exists() and not (tmp_path / "out.asf").exists()


def test_positions_of_an_amc_name_joints_by_bone(capsys):
    take = corpus_file("asfamc/cmu/01_01.amc")
    assert main(["positions", "--frames", "10:12", "--format", "csv", str(take)]) == 0
    header, first, second = capsys.readouterr().out.splitlines()
    assert header.startswith("frame,root.x,root.y,root.z,lhipjoint.x") and "ltoes_End.z" in header
    assert first.startswith("10,") and second.startswith("11,")


def test_validate_applies_the_skeleton_option_to_amc_files_only(tmp_path, capsys):
    (tmp_path / "a.asf").write_text(ASF_GENERAL)
    (tmp_path / "b.asf").write_text(ASF_GENERAL)
    (tmp_path / "take.amc").write_text(_motion_text())
    other = Path(__file__).parent / "data" / "leg.htr"
    assert main(["validate", "--skeleton", str(tmp_path / "a.asf"), str(tmp_path / "take.amc"), str(other)]) == 0
    assert capsys.readouterr().out.count("ok ") == 2
