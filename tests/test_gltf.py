"""glTF out: the document's structure, the skin's bind matrices, the animation's times and
poses read back through pygltflib (tests/gltf_pose.py), names, units and the CLI paths."""

from __future__ import annotations

import sys

import numpy as np
import pytest

pygltflib = pytest.importorskip("pygltflib")

import gltf_pose  # noqa: E402
from test_workflows import marked_project  # noqa: E402
from tui_mocap import load, positions, save  # noqa: E402
from tui_mocap.cli import main  # noqa: E402
from tui_mocap.errors import MotionFileError  # noqa: E402
from tui_mocap.formats.gltf import write_gltf  # noqa: E402
from tui_mocap.formats.gltf.animation import continuous, matrices_to_quaternions  # noqa: E402
from tui_mocap.kinematics import euler_rotations  # noqa: E402
from tui_mocap.motion import Motion  # noqa: E402
from tui_mocap.skeleton import EndSite, Joint, Skeleton  # noqa: E402
from tui_mocap.synthetic import trotting_horse  # noqa: E402

ROTATIONS = ("Zrotation", "Xrotation", "Yrotation")
MOVES = ("Xposition", "Yposition", "Zposition") + ROTATIONS


def two_rooted_motion(frames: int = 5) -> Motion:
    """Two roots, repeated names (one is the armature's), a still joint and a joint without End Site."""
    joints = [Joint("hip", -1, [0, 90, 0], MOVES), Joint("leg", 0, [10, -40, 0], ROTATIONS),
              Joint("leg", 0, [-10, -40, 0], ROTATIONS), Joint("Armature", 2, [0, -40, 5], ROTATIONS),
              Joint("prop", -1, [50, 0, 0], ("Xposition", "Yposition", "Zposition"))]
    sites = [EndSite(1, [0, -45, 0]), EndSite(3, [0, 0, 12])]
    skeleton = Skeleton(joints, sites)
    rng = np.random.default_rng(3)
    values = rng.uniform(-60, 60, (frames, skeleton.channel_count))
    values[:, 12:15] = 7.5  # "Armature" holds one rotation throughout
    return Motion(skeleton, values, frame_time=0.04)


def read(path):
    return gltf_pose.load(path)


def test_the_document_has_a_node_per_joint_and_end_site_and_a_bone_per_segment(tmp_path) -> None:
    motion = two_rooted_motion()
    path = tmp_path / "take.glb"
    write_gltf(motion, path, units="cm")
    gltf, buffers = read(path)
    points = len(motion.skeleton.joints) + len(motion.skeleton.end_sites)
    skin = gltf.skins[0]
    assert len(skin.joints) == points and gltf.accessors[skin.inverseBindMatrices].count == points
    primitive = gltf.meshes[0].primitives[0]
    # hip to both legs, each leg on (to its End Site, to "Armature"), "Armature" to its End Site;
    # the prop, a root without children, gets a marker.
    bones = 5 + 1
    assert gltf.accessors[primitive.attributes.POSITION].count == 6 * bones
    assert gltf.accessors[primitive.attributes.JOINTS_0].count == 6 * bones
    assert gltf.accessors[primitive.attributes.WEIGHTS_0].count == 6 * bones
    assert gltf.accessors[primitive.indices].count == 3 * 8 * bones
    weights = gltf_pose.accessor(gltf, buffers, primitive.attributes.WEIGHTS_0)
    assert (weights.sum(axis=1) == 1).all()
    owners = gltf_pose.accessor(gltf, buffers, primitive.attributes.JOINTS_0)[:, 0].astype(int)
    assert set(owners.tolist()) == set(range(len(motion.skeleton.joints)))  # End Sites carry no vertex
    scene_roots = [gltf.nodes[n].name for n in gltf.scenes[0].nodes]
    assert scene_roots == ["Armature", "Bones"]


def test_inverse_bind_matrices_undo_the_rest_pose(tmp_path) -> None:
    path = tmp_path / "take.gltf"
    write_gltf(two_rooted_motion(), path)
    gltf, buffers = read(path)
    rest = gltf_pose.world_matrices(path)  # the nodes' own TRS: the rest pose
    inverse = gltf_pose.accessor(gltf, buffers, gltf.skins[0].inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
    for joint, bind in zip(gltf.skins[0].joints, inverse):
        assert np.allclose(rest[gltf.nodes[joint].name][0] @ bind, np.eye(4), atol=1e-6)


def test_animation_keys_are_the_frame_times_and_a_held_value_is_one_key(tmp_path) -> None:
    motion = two_rooted_motion(frames=7)
    path = tmp_path / "take.glb"
    write_gltf(motion, path)
    gltf, buffers = read(path)
    animation = gltf.animations[0]
    by_target = {(gltf.nodes[c.target.node].name, c.target.path): animation.samplers[c.sampler] for c in animation.channels}
    keys = gltf_pose.accessor(gltf, buffers, by_target["hip", "rotation"].input)[:, 0]
    assert np.allclose(keys, np.arange(7) * 0.04, atol=1e-7)
    assert {path for _, path in by_target} == {"rotation", "translation"}
    assert ("prop", "translation") in by_target and ("prop", "rotation") not in by_target
    held = by_target["Armature_2", "rotation"]
    assert gltf.accessors[held.input].count == gltf.accessors[held.output].count == 1
    assert gltf.accessors[by_target["hip", "rotation"].output].count == 7


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_poses_read_back_through_pygltflib_are_the_forward_kinematics(tmp_path, suffix) -> None:
    motion = trotting_horse(frames=20, turn_degrees=90)
    path = tmp_path / f"horse{suffix}"
    write_gltf(motion, path, units="m")
    found = gltf_pose.world_positions(path, np.arange(motion.frame_count) * motion.frame_time)
    expected = positions(motion)
    assert set(motion.skeleton.point_names) <= set(found)
    points = np.stack([found[name] for name in motion.skeleton.point_names], axis=1)
    assert np.abs(points - expected).max() <= 1e-5 * motion.skeleton.size()


def test_names_are_made_unique_in_order(tmp_path) -> None:
    path = tmp_path / "take.glb"
    write_gltf(two_rooted_motion(), path)
    gltf, _ = read(path)
    names = [node.name for node in gltf.nodes]
    assert names == ["Armature", "hip", "leg", "leg_2", "Armature_2", "prop", "leg_End", "Armature_End", "Bones"]


def test_quaternions_match_the_rotation_matrices_also_near_half_turns() -> None:
    rng = np.random.default_rng(7)
    angles = np.concatenate([rng.uniform(-180, 180, (500, 3)), [[180, 0, 0], [0, 179.999, 0], [90, 180, -90]]])
    matrices = euler_rotations(np.radians(angles), "ZXY")
    quaternions = matrices_to_quaternions(matrices)
    assert np.allclose(np.linalg.norm(quaternions, axis=1), 1)
    assert np.allclose(gltf_pose.quaternion_matrices(quaternions), matrices, atol=1e-12)


def test_quaternions_keep_to_one_hemisphere_from_frame_to_frame() -> None:
    turning = euler_rotations(np.radians(np.linspace(0, 720, 200))[:, None], "Y")
    steady = continuous(matrices_to_quaternions(turning))
    assert (np.sum(steady[1:] * steady[:-1], axis=1) > 0).all()


def test_a_skeleton_past_256_nodes_takes_wider_joint_indices(tmp_path) -> None:
    joints = [Joint(f"j{n}", n - 1, [0, 1, 0], ROTATIONS) for n in range(300)]
    motion = Motion(Skeleton(joints), np.zeros((2, 900)))
    path = tmp_path / "chain.glb"
    write_gltf(motion, path)
    gltf, _ = read(path)
    assert gltf.accessors[gltf.meshes[0].primitives[0].attributes.JOINTS_0].componentType == 5123  # UNSIGNED_SHORT


def test_a_motion_without_frames_is_a_skin_without_animation(tmp_path) -> None:
    motion = trotting_horse(frames=3)
    motion.values = motion.values[:0]
    path = tmp_path / "still.glb"
    write_gltf(motion, path)
    gltf, _ = read(path)
    assert gltf.animations == [] and len(gltf.skins[0].joints) == len(motion.skeleton.point_names)


def test_a_skeleton_without_joints_is_refused_with_the_reason(tmp_path) -> None:
    with pytest.raises(MotionFileError, match="needs at least one joint"):
        write_gltf(Motion(Skeleton([]), np.zeros((0, 0))), tmp_path / "empty.glb")
    assert not (tmp_path / "empty.glb").exists()


@pytest.fixture
def horse_file(tmp_path):
    path = tmp_path / "horse.bvh"
    save(trotting_horse(frames=12), path)
    return path


def test_convert_writes_glb_and_gltf_with_its_bin(capsys, horse_file, tmp_path) -> None:
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "horse.glb")]) == 0
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "horse.gltf")]) == 0
    assert (tmp_path / "horse.glb").read_bytes()[:4] == b"glTF"
    gltf, buffers = read(tmp_path / "horse.gltf")
    assert gltf.buffers[0].uri == "horse.bin" and len(buffers[0]) == (tmp_path / "horse.bin").stat().st_size
    motion = load(horse_file)
    times = np.arange(motion.frame_count) * motion.frame_time
    glb = gltf_pose.world_positions(tmp_path / "horse.glb", times)
    separate = gltf_pose.world_positions(tmp_path / "horse.gltf", times)
    assert all(np.array_equal(glb[name], separate[name]) for name in glb)
    hips = motion.skeleton.names[0]
    assert np.allclose(glb[hips], positions(motion)[:, 0] * 0.01, atol=1e-6)  # cm by default


def test_a_gltf_names_its_bin_as_a_uri(tmp_path) -> None:
    path = tmp_path / "walk cycle #2.gltf"
    write_gltf(trotting_horse(frames=3), path)
    gltf, buffers = read(path)
    assert gltf.buffers[0].uri == "walk%20cycle%20%232.bin"
    assert buffers[0] == (tmp_path / "walk cycle #2.bin").read_bytes()


def test_convert_units_scale_to_metres_and_are_refused_elsewhere(capsys, horse_file, tmp_path) -> None:
    main(["convert", str(horse_file), "-o", str(tmp_path / "cm.glb")])
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "inch.glb"), "--units", "inch"]) == 0
    hips = load(horse_file).skeleton.names[0]
    in_cm = gltf_pose.world_positions(tmp_path / "cm.glb")[hips]
    assert np.allclose(gltf_pose.world_positions(tmp_path / "inch.glb")[hips], in_cm * 2.54, atol=1e-5)
    capsys.readouterr()
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "x.glb"), "--units", "cubit"]) == 2
    assert "--units: unknown unit 'cubit'" in capsys.readouterr().err
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "x.bvh"), "--units", "m"]) == 2
    assert "--units gives the input's length unit for a .glb or .gltf" in capsys.readouterr().err


def test_convert_folder_to_glb(capsys, horse_file, tmp_path) -> None:
    out = tmp_path / "engine"
    assert main(["convert", str(horse_file.parent), "-o", str(out), "--format", "glb"]) == 0
    assert (out / "horse.glb").read_bytes()[:4] == b"glTF"


def test_convert_without_pygltflib_says_how_to_install_it(capsys, horse_file, tmp_path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "pygltflib", None)  # import pygltflib raises ImportError, as when not installed
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "horse.glb")]) == 1
    err = capsys.readouterr().err
    assert "writing glTF needs the pygltflib package" in err and "pip install 'tui-mocap[gltf]'" in err
    assert not (tmp_path / "horse.glb").exists()


def test_a_gltf_never_writes_its_bin_over_the_motion_it_came_from(tmp_path) -> None:
    source = tmp_path / "take.bin"
    source.write_bytes(b"the take, in a format of its own")
    horse = trotting_horse(frames=2)
    horse.source = source
    with pytest.raises(MotionFileError, match="is an input of this command"):
        write_gltf(horse, tmp_path / "take.gltf")
    assert source.read_bytes() == b"the take, in a format of its own" and not (tmp_path / "take.gltf").exists()


def test_convert_of_a_project_writes_the_glb_of_the_bvh_it_reconstructs(capsys, tmp_path) -> None:
    folder = marked_project(tmp_path, 6, step=1)
    assert main(["convert", str(folder), "-o", str(tmp_path / "horse.glb"), "--units", "m"]) == 0
    assert main(["convert", str(folder), "-o", str(tmp_path / "horse.bvh"), "--precision", "17"]) == 0
    motion = load(tmp_path / "horse.bvh")
    found = gltf_pose.world_positions(tmp_path / "horse.glb", np.arange(motion.frame_count) * motion.frame_time)
    points = np.stack([found[name] for name in motion.skeleton.point_names], axis=1)
    assert np.abs(points - positions(motion)).max() <= 1e-5 * motion.skeleton.size()


def test_the_buffer_beside_a_gltf_is_an_output_no_other_option_may_name(tmp_path) -> None:
    folder = marked_project(tmp_path, 4, step=1)
    out = tmp_path / "horse.gltf"
    assert main(["convert", str(folder), "-o", str(out), "--report", str(tmp_path / "horse.bin")]) == 2
    assert not out.exists() and not (tmp_path / "horse.bin").exists()
