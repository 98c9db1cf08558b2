"""The mark-up screen's live 3D check: follows edits, flips with d, steps through
uncertain bones, and the reconstruction settings dialog."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import numpy as np
from test_markup_snapshots import marked_horse, settle_depth_check

from tui_mocap.ui.markup.depth_check_view import DepthCheckView


def foreshortened(tmp_path: Path):
    """The marked horse with its left fore cannon drawn half as long: that bone leaves the picture."""
    app = marked_horse(tmp_path)
    session = app.session
    knee, fetlock = session.skeleton.index("left_fore_knee"), session.skeleton.index("left_fore_fetlock")
    for frame in (0, 2):
        session.select_frame(frame)
        session.select_joint(fetlock)
        a, b = session.markup.points[frame, knee], session.markup.points[frame, fetlock]
        session.place(*(a + 0.5 * (b - a)))
    session.select_frame(0)
    return app, fetlock


def test_the_3d_check_draws_this_frame_and_d_moves_it_at_once(tmp_path: Path) -> None:
    asyncio.run(_the_3d_check_draws_this_frame_and_d_moves_it_at_once(tmp_path))


async def _the_3d_check_draws_this_frame_and_d_moves_it_at_once(tmp_path: Path) -> None:
    app, fetlock = foreshortened(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        await settle_depth_check(pilot)
        screen = app.screen
        view = screen.query_one(DepthCheckView)
        assert view.raster.plain().strip()
        knee = app.session.skeleton.index("left_fore_knee")
        lean = lambda: view.pose.positions[fetlock, 2] - view.pose.positions[knee, 2]
        before, drawn = lean(), view.raster.plain()
        assert abs(before) > 1.0  # the shortened bone leaves the picture
        await pilot.press("d")  # no waiting for the whole-clip solve: the fast path redraws
        await pilot.pause()
        assert np.sign(lean()) == -np.sign(before)
        assert view.raster.plain() != drawn


def test_c_steps_through_uncertain_bones_like_a_spell_checker(tmp_path: Path) -> None:
    asyncio.run(_c_steps_through_uncertain_bones_like_a_spell_checker(tmp_path))


async def _c_steps_through_uncertain_bones_like_a_spell_checker(tmp_path: Path) -> None:
    app, _ = foreshortened(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        await settle_depth_check(pilot)
        screen = app.screen
        assert screen._clip is not None
        unsure = screen._clip.unsure & (app.session.markup.depth_signs == 0) & app.session.markup.present
        await pilot.press("c")
        await pilot.pause()
        if unsure.any():
            assert unsure[app.session.frame, app.session.joint]
        else:
            assert "no uncertain" in " ".join(n.message for n in app._notifications)


def test_the_settings_dialog_saves_a_pinhole_camera_in_the_project(tmp_path: Path) -> None:
    asyncio.run(_the_settings_dialog_saves_a_pinhole_camera_in_the_project(tmp_path))


async def _the_settings_dialog_saves_a_pinhole_camera_in_the_project(tmp_path: Path) -> None:
    app = marked_horse(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        await settle_depth_check(pilot)
        await pilot.press("R")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#smoothing").value = "3"
        dialog.query_one("#fov_degrees").value = "60"
        dialog.query_one("#fov_degrees").focus()
        await pilot.press("enter")
        await pilot.pause()
    data = json.loads((app.session.project.folder / "project.json").read_text())
    block = data["reconstruction"]  # the document's settings block (docs/project-format.md)
    assert block["smoothing"] == 3 and block["camera"] == "pinhole" and block["fov_degrees"] == 60.0


def test_the_settings_dialog_turns_the_refinement_off_and_on(tmp_path: Path) -> None:
    asyncio.run(_the_settings_dialog_turns_the_refinement_off_and_on(tmp_path))


async def _the_settings_dialog_turns_the_refinement_off_and_on(tmp_path: Path) -> None:
    app = marked_horse(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        for expected in (False, True):
            await pilot.press("R")
            await pilot.pause()
            dialog = app.screen
            refine = dialog.query_one("#refine")
            assert refine.value is not expected  # on by default, then as saved
            refine.focus()
            await pilot.press("space")
            dialog.query_one("#smoothing").focus()
            await pilot.press("enter")
            await pilot.pause()
            app.session.flush()  # the document saves in the background; the test reads the file
            data = json.loads((app.session.project.folder / "project.json").read_text())
            assert data["reconstruction"]["refine"] is expected


def test_a_bad_setting_is_told_in_the_dialog_not_saved(tmp_path: Path) -> None:
    asyncio.run(_a_bad_setting_is_told_in_the_dialog_not_saved(tmp_path))


async def _a_bad_setting_is_told_in_the_dialog_not_saved(tmp_path: Path) -> None:
    app = marked_horse(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.press("R")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#fov_degrees").value = "400"
        dialog.query_one("#fov_degrees").focus()
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog and "field of view" in str(dialog.query_one("#error").content)


def test_the_3d_check_draws_the_root_path_as_filmed_for_a_folder_of_images(tmp_path: Path) -> None:
    asyncio.run(_the_3d_check_draws_the_root_path_as_filmed_for_a_folder_of_images(tmp_path))


async def _the_3d_check_draws_the_root_path_as_filmed_for_a_folder_of_images(tmp_path: Path) -> None:
    app = marked_horse(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        await settle_depth_check(pilot)
        view = app.screen.query_one(DepthCheckView)
        assert view.border_subtitle == "root path as filmed"
        assert "folder of images" in str(view.tooltip)
        assert view.trail is not None and len(view.trail) == app.session.frame_count
        np.testing.assert_allclose(view.trail[app.session.frame], 0.0, atol=1e-9)  # through this frame's root


def test_a_failing_3d_check_is_told_and_the_mark_up_goes_on(tmp_path: Path, monkeypatch) -> None:
    asyncio.run(_a_failing_3d_check_is_told_and_the_mark_up_goes_on(tmp_path, monkeypatch))


async def _a_failing_3d_check_is_told_and_the_mark_up_goes_on(tmp_path: Path, monkeypatch) -> None:
    import tui_mocap.ui.markup.screen as markup_screen

    def broken(*_args, **_kwargs):
        raise TypeError("something the solver did not expect")

    monkeypatch.setattr(markup_screen, "solve_clip", broken)
    app = marked_horse(tmp_path)
    async with app.run_test(size=(120, 36)) as pilot:
        await settle_depth_check(pilot)
        await pilot.pause(0.2)
        messages = [str(n.message) for n in app._notifications]
        assert any("3D check: could not solve the clip" in m and "did not expect" in m for m in messages)
        await pilot.press("full_stop")  # the screen still takes keys: . steps to the next frame
        await pilot.pause()
        assert app.session.frame == 1
