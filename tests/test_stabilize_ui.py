"""Pilot tests: the capture screen's steadied picture and the mark-up screen's camera-motion setting."""

from __future__ import annotations

import asyncio
from pathlib import Path

import numpy as np
import pytest

from capture_app import make_app, screen_of
from test_stabilize_cli import make_project, write_clip
from tui_mocap.project import load_project
from tui_mocap.stabilize.project_link import CACHE_FILE, stabilize_choice
from tui_mocap.synthetic import trotting_horse
from tui_mocap.synthetic.handheld import handheld_clip
from tui_mocap.ui.halfblock_picture import HalfBlockPicture

ROWS = np.arange(0, 24, 4)


@pytest.fixture(scope="module")
def clip():
    return handheld_clip(trotting_horse(frames=24), size=(160, 90), seed=4)


async def wait_steady(pilot, screen) -> None:
    for _ in range(500):
        await pilot.app.workers.wait_for_complete()
        await pilot.pause()
        if not screen.steady.computing:
            break
        await asyncio.sleep(0.02)
    await asyncio.get_running_loop().run_in_executor(None, screen.fetcher.wait_idle, 2.0)
    await pilot.pause()


async def test_s_shows_the_steadied_picture_and_back(clip, tmp_path: Path):
    video = write_clip(tmp_path / "clip.avi", clip.frames)
    project = make_project(tmp_path / "clip.mocap", video, clip, ROWS)
    app = make_app(tmp_path, project=project, source_path=video)
    async with app.run_test(size=(100, 34)) as pilot:
        await pilot.pause()
        screen = screen_of(app)
        await pilot.press("right", "right", "right")
        await pilot.press("S")
        await wait_steady(pilot, screen)
        picture = screen.query_one("#source-picture", HalfBlockPicture)
        assert screen.steady.on and picture.shown_key == ("source", 3, "steady")
        assert "steady" in screen.query_one("#status").content
        assert (project.folder / CACHE_FILE).exists()
        await pilot.press("S")
        await wait_steady(pilot, screen)
        assert not screen.steady.on and picture.shown_key == ("source", 3)


async def test_steadying_a_featureless_picture_says_why(tmp_path: Path):
    plain = handheld_clip(trotting_horse(frames=12), size=(160, 90), background="plain")
    video = write_clip(tmp_path / "plain.avi", plain.frames)
    project = make_project(tmp_path / "plain.mocap", video, plain, np.array([0, 6, 11]))
    app = make_app(tmp_path, project=project, source_path=video)
    messages = []
    async with app.run_test(size=(100, 34)) as pilot:
        await pilot.pause()
        screen = screen_of(app)
        original = screen.notify
        screen.notify = lambda message, **kw: (messages.append(message), original(message, **kw))
        await pilot.press("S")
        await wait_steady(pilot, screen)
        assert not screen.steady.on
        assert any("too few features" in m for m in messages)


async def test_c_cycles_the_camera_setting_and_w_writes_a_steadied_bvh(clip, tmp_path: Path):
    from tui_mocap import load
    from tui_mocap.markup_editor.session import MarkupSession
    from tui_mocap.ui.markup.app import MarkupApp

    video = write_clip(tmp_path / "clip.avi", clip.frames)
    project = make_project(tmp_path / "clip.mocap", video, clip, ROWS)
    session = MarkupSession.open(project.folder)
    assert session.camera_setting() == "automatic" and session.camera_motion_needed()
    app = MarkupApp(session)
    async with app.run_test(size=(110, 34)) as pilot:
        await pilot.pause()
        screen = app.screen
        await pilot.press("C")
        session.project.flush()  # the background writer has it on disk within a second; now at once
        assert stabilize_choice(load_project(project.folder)) is True
        await pilot.press("C")
        session.project.flush()
        assert stabilize_choice(load_project(project.folder)) is False
        await pilot.press("C")
        session.project.flush()
        assert stabilize_choice(load_project(project.folder)) is None
        await pilot.press("w")  # automatic, not cached yet: follows the camera in a thread
        for _ in range(500):
            await app.workers.wait_for_complete()
            await pilot.pause()
            if not screen.bvh_progress:
                break
            await asyncio.sleep(0.02)
        assert not session.camera_motion_needed()
    motion = load(session.default_bvh_path())
    travel = motion.values[:, 0] - motion.values[0, 0]
    static = clip.static_points[ROWS, 0, 0] - clip.static_points[0, 0, 0]
    assert np.abs(travel - static).max() < 1.0


async def test_the_steadied_picture_follows_new_grabs(clip, tmp_path: Path):
    video = write_clip(tmp_path / "clip.avi", clip.frames)
    project = make_project(tmp_path / "clip.mocap", video, clip, np.array([0, 8]))
    app = make_app(tmp_path, project=project, source_path=video)
    async with app.run_test(size=(100, 34)) as pilot:
        await pilot.pause()
        screen = screen_of(app)
        await pilot.press("S")
        await wait_steady(pilot, screen)
        assert screen.steady.motion.stop == 9
        await pilot.press("G", "c")  # grab the last frame: the range grows
        await app.workers.wait_for_complete()
        await pilot.press("left")
        await wait_steady(pilot, screen)
        await pilot.press("right")
        await wait_steady(pilot, screen)
        assert screen.steady.on and screen.steady.motion.stop == 24
        picture = screen.query_one("#source-picture", HalfBlockPicture)
        assert picture.shown_key == ("source", 23, "steady")


async def test_the_3d_check_draws_the_root_path_steadied_once_the_camera_is_followed(clip, tmp_path: Path):
    from test_markup_snapshots import settle_depth_check
    from tui_mocap.markup_editor.session import MarkupSession
    from tui_mocap.ui.markup.app import MarkupApp
    from tui_mocap.ui.markup.depth_check_view import DepthCheckView

    video = write_clip(tmp_path / "clip.avi", clip.frames)
    project = make_project(tmp_path / "clip.mocap", video, clip, ROWS)
    session = MarkupSession.open(project.folder)
    app = MarkupApp(session)
    async with app.run_test(size=(110, 34)) as pilot:
        await settle_depth_check(pilot)
        screen = app.screen
        view = screen.query_one(DepthCheckView)
        # Not cached: drawn as filmed at once, without reading the video on the way.
        assert not (project.folder / CACHE_FILE).exists()
        assert view.border_subtitle == "path as filmed: camera not followed yet"
        assert view.trail is not None and len(view.trail) == len(ROWS)
        assert any(role == "trail" for row in view.raster.spans for _, _, role in row)
        filmed = view.trail.copy()
        await pilot.press("w")
        for _ in range(500):
            await app.workers.wait_for_complete()
            await pilot.pause()
            if not screen.bvh_progress:
                break
            await asyncio.sleep(0.02)
        await settle_depth_check(pilot)
        assert view.border_subtitle == "root path steadied"
        steadied = view.trail
    # The camera panned after the horse: as filmed it hardly travels; steadied, it goes where it went.
    static = clip.static_points[ROWS, 0] - clip.static_points[ROWS[0], 0]
    assert np.abs(steadied[:, 0] - static[:, 0]).max() < 0.05 * np.ptp(static[:, 0])
    assert np.abs(filmed[:, 0] - static[:, 0]).max() > 0.2 * np.ptp(static[:, 0])
