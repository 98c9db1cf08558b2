"""The BVH writer: load(save(m)) reproduces every corpus file."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from conftest import corpus_files
from tui_mocap import Joint, Motion, Skeleton, load, positions, save
from tui_mocap.formats.bvh import format_bvh, parse_bvh
from tui_mocap.project import write_frame_image
from tui_mocap.reorder import with_rotation_order
from tui_mocap.synthetic import trotting_horse

CORPUS_BVH = corpus_files("bvh", "*.bvh") + corpus_files("peers", "*.bvh")


def assert_same_motion(a: Motion, b: Motion, atol: float) -> None:
    assert a.skeleton.names == b.skeleton.names
    assert [j.parent for j in a.skeleton.joints] == [j.parent for j in b.skeleton.joints]
    assert [j.channels for j in a.skeleton.joints] == [j.channels for j in b.skeleton.joints]
    np.testing.assert_allclose([j.offset for j in a.skeleton.joints], [j.offset for j in b.skeleton.joints], atol=atol)
    assert [s.parent for s in a.skeleton.end_sites] == [s.parent for s in b.skeleton.end_sites]
    np.testing.assert_allclose([s.offset for s in a.skeleton.end_sites] or np.zeros((0, 3)),
                               [s.offset for s in b.skeleton.end_sites] or np.zeros((0, 3)), atol=atol)
    np.testing.assert_allclose(a.values, b.values, atol=atol)
    assert a.frame_time == pytest.approx(b.frame_time, rel=1e-6)


@pytest.mark.skipif(not CORPUS_BVH, reason="../shared/corpus not found beside the repository")
@pytest.mark.parametrize("path", CORPUS_BVH, ids=lambda p: p.name)
def test_corpus_round_trip(path, tmp_path) -> None:
    original = load(path)
    out = tmp_path / "copy.bvh"
    save(original, out, channels="exact")
    assert_same_motion(original, load(out), atol=5e-7)


def test_precision_is_decimals() -> None:
    motion = trotting_horse(frames=3)
    text = format_bvh(motion, precision=2)
    again = parse_bvh(text)
    assert_same_motion(motion, again, atol=0.005 + 1e-12)


def test_programmatic_skeleton_in_any_order_is_written_depth_first() -> None:
    # Breadth-first joint order: a, b, c where c is b's child and d is a's second child.
    skeleton = Skeleton([
        Joint("a", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", "Zrotation")),
        Joint("b", 0, np.array([1.0, 0, 0]), ("Xrotation",)),
        Joint("d", 0, np.array([0, 1.0, 0]), ("Yrotation",)),
        Joint("c", 1, np.array([1.0, 0, 0]), ("Zrotation",)),
    ])
    motion = Motion(skeleton, np.array([[1, 2, 3, 10, 20, 30, 40]], dtype=float))
    again = parse_bvh(format_bvh(motion))
    assert again.skeleton.names == ["a", "b", "c", "d"]
    expected = positions(motion)[0, [0, 1, 3, 2]]
    np.testing.assert_allclose(positions(again)[0], expected, atol=1e-9)


def test_writes_are_atomic(tmp_path, monkeypatch) -> None:
    out = tmp_path / "keep.bvh"
    save(trotting_horse(frames=2), out)
    before = out.read_text()

    def explode(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr("tui_mocap.formats.bvh.format_bvh", explode)
    with pytest.raises(RuntimeError):
        save(trotting_horse(frames=5), out)
    assert out.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.bvh"]


@pytest.mark.parametrize("order", ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"])
def test_rotation_order_change_keeps_every_pose(order) -> None:
    motion = trotting_horse(frames=40, turn_degrees=270)
    converted = with_rotation_order(motion, order)
    assert all(j.channels[-3:] == tuple(f"{a}rotation" for a in order) for j in converted.skeleton.joints)
    size = motion.skeleton.size()
    assert np.abs(positions(motion) - positions(converted)).max() < 1e-9 * size
    # Continuous curves: no 360-degree jumps between frames.
    assert np.abs(np.diff(converted.values, axis=0)).max() < 90


def test_rotation_order_through_gimbal_lock() -> None:
    skeleton = Skeleton([Joint("root", -1, np.zeros(3), ("Zrotation", "Xrotation", "Yrotation")),
                         Joint("tip", 0, np.array([0.0, 1.0, 0.3]), ())])
    x = np.linspace(-120, 120, 49)  # passes X = 90 (gimbal lock for ZXY) exactly
    values = np.stack([np.full_like(x, 30.0), x, np.full_like(x, 40.0)], axis=1)
    motion = Motion(skeleton, values)
    for order in ("ZXY", "YZX"):
        converted = with_rotation_order(with_rotation_order(motion, order), "ZXY")
        assert np.abs(positions(motion) - positions(converted)).max() < 1e-9


def test_written_files_get_the_usual_permissions(tmp_path) -> None:
    # A temporary file is private (0600); the file it becomes is not: umask rules, and
    # a file written over keeps its mode.
    umask = os.umask(0o022)
    try:
        fresh = tmp_path / "fresh.bvh"
        save(trotting_horse(frames=2), fresh)
        assert stat.S_IMODE(fresh.stat().st_mode) == 0o644
        shared = tmp_path / "shared.bvh"
        shared.write_text("")
        shared.chmod(0o664)
        save(trotting_horse(frames=2), shared)
        assert stat.S_IMODE(shared.stat().st_mode) == 0o664
        frame = write_frame_image(tmp_path / "frames", 0, np.zeros((4, 4, 3), np.uint8))
        assert stat.S_IMODE(frame.stat().st_mode) == 0o644
    finally:
        os.umask(umask)
