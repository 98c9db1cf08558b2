"""Portable BVH: every file tui-mocap writes imports in bvh and bvhio with the same world
positions, and ``validate`` says what in a file other importers stumble on.

Blender's importer is checked by bench/portable_bvh_check.py (one Blender start per file is
too slow for the suite); the readers here are the PyPI ones of the ``test`` extra.
"""

from __future__ import annotations

import numpy as np
import pytest

from bvh_peers import bvh_package_positions, bvhio_joint_positions, odd_layouts_motion
from conftest import CORPUS, corpus_file, corpus_files
from tui_mocap import Joint, Motion, Skeleton, load, positions, save
from tui_mocap.cli import main
from tui_mocap.formats.bvh import in_file_order, parse_bvh
from tui_mocap.formats.portable import portability_warnings, portable_motion
from tui_mocap.skeleton import CHANNEL_NAMES, POSITION_CHANNELS, ROTATION_CHANNELS
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

CORPUS_SOURCES = [p.relative_to(CORPUS).as_posix() for p in
                  corpus_files("bvh", "*.bvh") + corpus_files("peers", "*.bvh")
                  + corpus_files("asfamc", "*.amc") + corpus_files("asfamc", "*.asf")]
FRAMES = 24  # the layout is what is tested; a few frames of each file keep the readers quick


def horse_reconstruction() -> Motion:
    """What the mark-up's ``w`` (and ``convert PROJECT``) writes for an exactly marked horse."""
    from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct

    view = orthographic_view(trotting_horse(frames=FRAMES), 1.2, (960, 540), HORSE_END_NAMES)
    return reconstruct(view.points, view.definition,
                       options=ReconstructionOptions(scale=view.pixels_per_unit, signs=view.signs)).motion


def source_motion(name: str) -> Motion:
    if name == "reconstruction":
        return horse_reconstruction()
    if name == "odd layouts":
        return odd_layouts_motion()
    motion = load(corpus_file(name))
    motion.values = motion.values[:FRAMES]
    return motion


SOURCES = (CORPUS_SOURCES or [pytest.param("corpus", marks=pytest.mark.skip(reason="../shared/corpus not found"))]) + ["reconstruction", "odd layouts"]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """Each source written once with the default layout: (source in file order, path)."""
    folder = tmp_path_factory.mktemp("portable")
    cache: dict[str, tuple[Motion, object]] = {}

    def write(name: str):
        if name not in cache:
            source = in_file_order(source_motion(name))
            path = folder / f"{len(cache):02d}.bvh"
            save(source, path)
            cache[name] = (source, path)
        return cache[name]

    return write


def frames_of(motion: Motion) -> list[int]:
    return sorted({0, motion.frame_count // 2, motion.frame_count - 1})


@pytest.mark.parametrize("name", SOURCES)
def test_every_joint_gets_three_rotation_channels_and_positions_stay(name, written) -> None:
    source, path = written(name)
    again = load(path)
    assert [sum(c in ROTATION_CHANNELS for c in j.channels) for j in again.skeleton.joints] == [3] * len(again.skeleton.joints)
    assert len(set(again.skeleton.names)) == len(again.skeleton.names)
    assert again.frame_count == source.frame_count
    error = np.abs(positions(again) - positions(source)).max()
    assert error <= 1e-6 * source.skeleton.size()


@pytest.mark.parametrize("name", SOURCES)
def test_bvh_package_reads_the_same_world_positions(name, written) -> None:
    pytest.importorskip("bvh", reason="the bvh reader (pip install bvh) is not installed")
    source, path = written(name)
    frames = frames_of(source)
    names, points = bvh_package_positions(path, frames)
    assert names == load(path).skeleton.point_names
    assert np.abs(points - positions(source)[frames]).max() <= 1e-6 * source.skeleton.size()


@pytest.mark.parametrize("name", SOURCES)
def test_bvhio_reads_the_same_world_positions(name, written) -> None:
    pytest.importorskip("bvhio", reason="the bvhio reader (pip install bvhio) is not installed")
    source, path = written(name)
    frames = frames_of(source)
    names, points = bvhio_joint_positions(path, frames)
    assert names == load(path).skeleton.names
    joints = len(source.skeleton.joints)
    assert np.abs(points - positions(source)[frames, :joints]).max() <= 1e-5 * source.skeleton.size()  # float32


def test_convert_amc_writes_no_short_channel_lists_and_exact_keeps_them(tmp_path, capsys) -> None:
    amc = corpus_file("asfamc/cmu/01_01.amc")
    portable, exact = tmp_path / "walk.bvh", tmp_path / "exact.bvh"
    assert main(["convert", str(amc), "-o", str(portable)]) == 0
    assert main(["convert", str(amc), "-o", str(exact), "--channels", "exact"]) == 0
    counts = {line.split()[1] for line in portable.read_text().splitlines() if line.strip().startswith("CHANNELS")}
    assert counts == {"3", "6"}
    exact_text = exact.read_text()
    assert "CHANNELS 2 Zrotation Yrotation" in exact_text and "CHANNELS 0" in exact_text
    a, b = load(portable), load(exact)
    assert a.skeleton.point_names == b.skeleton.point_names
    assert np.abs(positions(a) - positions(b)).max() <= 1e-9


def test_padded_rotations_follow_the_skeletons_own_order() -> None:
    skeleton = Skeleton([
        Joint("hips", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", "Yrotation", "Xrotation", "Zrotation")),
        Joint("clavicle", 0, np.array([0, 1.0, 0]), ("Yrotation", "Zrotation")),  # fits YXZ
        Joint("wrist", 1, np.array([0, 1.0, 0]), ("Zrotation", "Yrotation")),  # does not: first order with Z before Y
        Joint("finger", 2, np.array([0, 1.0, 0]), ("Xposition",)),
    ])
    portable = portable_motion(Motion(skeleton, np.ones((2, skeleton.channel_count))))
    assert [j.channels for j in portable.skeleton.joints[1:]] == [
        ("Yrotation", "Xrotation", "Zrotation"),
        ("Zrotation", "Xrotation", "Yrotation"),
        ("Xposition", "Yrotation", "Xrotation", "Zrotation"),  # nothing to keep: the skeleton's order
    ]


def test_any_channel_subset_keeps_every_world_position() -> None:
    rng = np.random.default_rng(12)
    for _ in range(40):
        joints = []
        for index in range(6):
            channels = tuple(c for c in rng.permutation(CHANNEL_NAMES) if rng.random() < 0.5)
            joints.append(Joint(f"j{index}", index - 1 if index else -1, rng.normal(size=3), channels))
        skeleton = Skeleton(joints)
        motion = Motion(skeleton, rng.uniform(-180, 180, (5, skeleton.channel_count)))
        portable = portable_motion(motion)
        assert all(sum(c in ROTATION_CHANNELS for c in j.channels) == 3 for j in portable.skeleton.joints)
        assert [c for j in portable.skeleton.joints for c in j.channels if c in POSITION_CHANNELS] == \
               [c for j in skeleton.joints for c in j.channels if c in POSITION_CHANNELS]
        assert np.abs(positions(portable) - positions(motion)).max() < 1e-9
        assert parse_bvh_positions_match(portable)


def parse_bvh_positions_match(motion: Motion) -> bool:
    from tui_mocap.formats.bvh import format_bvh

    again = parse_bvh(format_bvh(motion, precision=9))
    return bool(np.abs(positions(again) - positions(motion)).max() < 1e-6)


def test_no_frames_becomes_one_rest_pose_frame(tmp_path, capsys) -> None:
    source = tmp_path / "empty.bvh"
    motion = trotting_horse(frames=1)
    motion.values = motion.values[:0]
    save(motion, source, channels="exact")
    assert "Frames: 0" in source.read_text()
    out = tmp_path / "out.bvh"
    assert main(["convert", str(source), "-o", str(out)]) == 0
    assert "wrote the rest pose as one frame" in capsys.readouterr().err
    again = load(out)
    assert again.frame_count == 1
    # The rest pose: no rotation, and the root where its OFFSET puts it.
    skeleton = motion.skeleton
    expected = positions(Motion(skeleton, np.zeros((1, skeleton.channel_count)))) + skeleton.joints[0].offset
    assert np.abs(positions(again) - expected).max() < 1e-9


def test_repeated_names_are_numbered(tmp_path) -> None:
    source = load(corpus_file("bvh/human/mixamo/t-pose.bvh"))
    assert source.skeleton.names.count("Site") > 1
    out = tmp_path / "t.bvh"
    save(source, out)
    names = load(out).skeleton.names
    assert len(set(names)) == len(names) and "Site" in names and "Site_2" in names


def test_validate_warns_about_what_importers_fail_on(tmp_path, capsys) -> None:
    two = tmp_path / "two.bvh"
    save(load(corpus_file("asfamc/cmu/01_01.amc")), two, channels="exact")
    empty = tmp_path / "empty.bvh"
    motion = trotting_horse(frames=1)
    motion.values = motion.values[:0]
    save(motion, empty, channels="exact")
    portable = tmp_path / "portable.bvh"
    save(load(two), portable)
    assert main(["validate", str(two), str(empty), str(portable)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith(f"warning  {two}: 2751 frames, 31 joints; ")
    assert "Blender's importer fails on joints with 2 rotation channels (lclavicle, rclavicle)" in lines[0]
    assert lines[1].startswith(f"warning  {empty}: 0 frames") and "Blender's importer fails on Frames: 0" in lines[1]
    assert lines[2] == f"ok       {portable}: 2751 frames, 31 joints"


def test_portability_warnings_name_position_channels_below_the_root() -> None:
    elephant = load(corpus_file("bvh/animal/truebones_elephant_idle1.bvh"))
    warnings = portability_warnings(elephant)
    assert len(warnings) == 1 and warnings[0].startswith("position channels below the root (")
