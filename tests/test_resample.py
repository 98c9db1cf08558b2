"""Irregularly grabbed frames written at the source's rate: rotations slerped between the
grabbed frames, flagged as interpolated, and said so by `convert PROJECT` and `w`."""

from __future__ import annotations

import asyncio
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from markup_projects import horse_frames, make_project

from tui_mocap import load, positions
from tui_mocap.cli import main
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.project import load_project
from tui_mocap.reconstruction import reconstruct
from tui_mocap.reconstruction.resample import (at_source_rate, matrix_to_quaternion, quaternion_to_matrix, slerp,
                                               timeline_step)
from tui_mocap.rotations import euler_to_matrix
from tui_mocap.ui.markup import MarkupApp

GRABBED = [20, 24, 25, 27, 31, 32, 36, 39]  # what k-means picks: no regular spacing


def test_timeline_step_keeps_regular_grabs_regular() -> None:
    assert timeline_step(GRABBED) == 1
    assert timeline_step([3, 9, 15, 27]) == 6


def test_quaternions_round_trip_and_slerp_follows_the_great_circle() -> None:
    rng = np.random.default_rng(4)
    angles = rng.uniform(-170, 170, (50, 3))
    matrices = euler_to_matrix(angles, "ZXY")
    assert np.allclose(quaternion_to_matrix(matrix_to_quaternion(matrices)), matrices, atol=1e-9)
    q0, q1 = matrix_to_quaternion(matrices[:25]), matrix_to_quaternion(matrices[25:])
    total = 2 * np.arccos(np.clip(np.abs(np.sum(q0 * q1, axis=-1)), 0, 1))
    for t in (0.25, 0.5, 0.8):
        middle = slerp(q0, q1, np.full(25, t))
        from_start = 2 * np.arccos(np.clip(np.abs(np.sum(q0 * middle, axis=-1)), 0, 1))
        to_end = 2 * np.arccos(np.clip(np.abs(np.sum(middle * q1, axis=-1)), 0, 1))
        assert from_start == pytest.approx(t * total, abs=1e-7)  # the shortest way, at constant speed
        assert to_end == pytest.approx((1 - t) * total, abs=1e-7)


@pytest.fixture(scope="module")
def trot():
    """A horse's true 2D points at 30 fps over 40 source frames, and its skeleton."""
    _, points, definition = horse_frames(40)
    return points, definition


def test_irregular_grabs_come_out_at_the_source_rate_flagged(trot) -> None:
    points, definition = trot
    grabbed = reconstruct(points[GRABBED], definition).motion
    timed = at_source_rate(grabbed, GRABBED, 30.0)
    assert timed.source_frames.tolist() == list(range(20, 40))
    assert timed.motion.frame_time == pytest.approx(1 / 30)
    assert timed.interpolated.tolist() == [i not in GRABBED for i in range(20, 40)]
    assert timed.interpolated_count == 12
    assert "12 of 20 frames interpolated" in timed.notes[0] and timed.notes[0] in timed.motion.warnings
    rows = [i - 20 for i in GRABBED]
    assert np.array_equal(timed.motion.values[rows], grabbed.values)  # the grabbed frames are written as they were


def test_interpolated_frames_are_near_the_truth(trot) -> None:
    """Every source frame reconstructed is the truth; frames slerped between the grabbed
    ones must stay close to it, and keep every bone its length."""
    points, definition = trot
    truth = positions(reconstruct(points[20:40], definition).motion)
    timed = at_source_rate(reconstruct(points[GRABBED], definition).motion, GRABBED, 30.0)
    written = positions(timed.motion)
    scale = np.ptp(truth[..., :2], axis=(0, 1)).max()
    error = np.linalg.norm(written - truth, axis=-1)[timed.interpolated] / scale
    assert np.median(error) < 0.02 and error.max() < 0.08
    skeleton = timed.motion.skeleton
    parents = np.array([j.parent for j in skeleton.joints] + [s.parent for s in skeleton.end_sites])
    child = np.flatnonzero(parents >= 0)
    bones = np.linalg.norm(written[:, child] - written[:, parents[child]], axis=-1)
    assert np.allclose(bones, bones[0], rtol=1e-6)  # rigid: slerp never shortens a bone


def test_regular_grabs_are_written_as_they_are(trot) -> None:
    points, definition = trot
    motion = reconstruct(points[[0, 4, 8, 12]], definition).motion
    timed = at_source_rate(motion, [0, 4, 8, 12], 30.0)
    assert timed.motion.frame_count == 4 and not timed.interpolated.any() and not timed.notes
    assert timed.motion.frame_time == pytest.approx(4 / 30)


def _irregular_project(tmp_path: Path) -> Path:
    images, truth, _ = horse_frames(40)
    folder = tmp_path / "kmeans.mocap"
    project = make_project(folder, [images[GRABBED[0]]])
    project.source = dataclasses.replace(project.source, frame_count=len(images))  # grabbed from a 40-frame clip
    project.frames.clear()
    for index in GRABBED:
        project.add(index, images[index])
    project.save()
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for row, index in enumerate(GRABBED):
        session.select_frame(row)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[index, joint])
    session.flush()
    session.project.close()  # on disk, the lock let go: as after quitting the mark-up
    return folder


def test_convert_of_an_irregular_project_writes_every_source_frame_and_says_so(tmp_path: Path, capsys) -> None:
    folder = _irregular_project(tmp_path)
    assert load_project(folder).indices == GRABBED
    assert main(["convert", str(folder), "-o", str(tmp_path / "out.bvh")]) == 0
    written = load(tmp_path / "out.bvh")
    assert written.frame_count == 20 and written.frame_time == pytest.approx(1 / 30, rel=1e-5)
    assert "12 of 20 frames interpolated" in capsys.readouterr().err


def test_w_writes_the_source_rate_and_says_how_many_frames_were_interpolated(tmp_path: Path) -> None:
    asyncio.run(_test_w(tmp_path))


async def _test_w(tmp_path: Path) -> None:
    folder = _irregular_project(tmp_path)
    app = MarkupApp(MarkupSession.open(folder))
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("w")
        await app.workers.wait_for_complete()  # the BVH is written in a thread
        await pilot.pause()
        messages = [n.message for n in app._notifications if n.message.startswith("wrote")]
        assert messages and "12 of 20 frames interpolated" in messages[0]
        written = app.session.written
        assert written is not None and written.interpolated.sum() == 12
    assert load(folder / "kmeans.bvh").frame_count == 20
