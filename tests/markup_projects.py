"""Project folders for mark-up tests: the procedural horse drawn on small textured frames."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from tui_mocap.project import Project, new_project
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse
from tui_mocap.video.source import SourceInfo

WIDTH, HEIGHT = 192, 108


def textured_background(width: int = WIDTH, height: int = HEIGHT, seed: int = 7) -> np.ndarray:
    """A muted field with smooth random texture, so optical flow has something to hold on to."""
    noise = np.random.default_rng(seed).normal(0.0, 28.0, (height // 3 + 1, width // 3 + 1, 1))
    texture = cv2.resize(noise, (width, height), interpolation=cv2.INTER_CUBIC)[..., None]
    field = np.array([70, 120, 95], np.float64) + texture  # BGR: grass green, shaded
    return np.clip(field, 0, 255).astype(np.uint8)


def horse_frames(count: int, width: int = WIDTH, height: int = HEIGHT):
    """(images, ground-truth points (frames, joints, 2), definition) of a trotting horse."""
    view = orthographic_view(trotting_horse(frames=count), 0.42 * width / 192, (width, height), HORSE_END_NAMES)
    background = textured_background(width, height)
    parents = view.definition.parents
    images = []
    for points in view.points:
        image = background.copy()
        for joint, parent in enumerate(parents.tolist()):
            if parent >= 0:
                a = tuple(int(v) for v in np.round(points[parent]))
                b = tuple(int(v) for v in np.round(points[joint]))
                cv2.line(image, a, b, (60, 90, 140), 3, cv2.LINE_AA)  # a brown body
        for x, y in points:
            cv2.circle(image, (int(round(x)), int(round(y))), 2, (40, 50, 80), -1, cv2.LINE_AA)
        images.append(image)
    return images, view.points, view.definition


def make_project(folder: Path, images: list[np.ndarray], fps: float = 30.0, step: int = 1) -> Project:
    height, width = images[0].shape[:2]
    source = SourceInfo(folder.parent / "clip", "images", width, height, len(images) * step, fps)
    project = new_project(folder, source)
    for number, image in enumerate(images):
        project.add(number * step, image)
    project.save()
    return project


def horse_project(tmp_path: Path, count: int = 4) -> tuple[Path, np.ndarray]:
    images, points, _ = horse_frames(count)
    folder = tmp_path / "horse.mocap"
    make_project(folder, images)
    return folder, points


def plain_project(tmp_path: Path, count: int = 3, width: int = 80, height: int = 60) -> Path:
    """Flat grey frames with a frame number in a corner: placement tests need no texture."""
    images = []
    for number in range(count):
        image = np.full((height, width, 3), 90, np.uint8)
        cv2.rectangle(image, (2, 2), (6 + 3 * number, 6), (200, 120, 40), -1)
        images.append(image)
    folder = tmp_path / "plain.mocap"
    make_project(folder, images)
    return folder


def tracking_project(tmp_path: Path, count: int = 11):
    """A horse trotting at 60 fps, rendered as textured discs that move with its joints
    (the tracker's own test video), at 480x270; returns (folder, true points, visible)."""
    from tui_mocap.synthetic.textured_video import render_textured_video

    motion = trotting_horse(frames=count, fps=60.0, stride_frames=48.0)
    view = orthographic_view(motion, 0.75, (480, 270), HORSE_END_NAMES, length_unit=100.0)
    video = render_textured_video(view.points, view.positions[..., 2], size=(480, 270), radius=6.0, seed=3)
    folder = tmp_path / "trot.mocap"
    make_project(folder, [cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR) for frame in video.frames], fps=60.0)
    return folder, view.points, video.visible


async def until_tracked(pilot, timeout: float = 60.0) -> None:
    """After ``t``: wait until the screen has taken the tracker's result, which its worker
    posts as a message (waiting for every worker could trip over a 3D-check solve that a
    newer solve cancels)."""
    import time

    deadline = time.monotonic() + timeout
    while pilot.app.screen.tracking:
        if time.monotonic() > deadline:
            raise AssertionError("tracking did not finish")
        await pilot.pause(0.02)
    await pilot.pause()
