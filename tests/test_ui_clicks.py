"""No click, dialog or key undoes the user's work, and the screens say what they do: the
mouse's rule for placing, undo after a removed frame was grabbed again, dialogs that keep
the focus on a refusal, read-only shown from the start, `w` telling at once."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from capture_app import make_app, run_async, screen_of, settle
from markup_projects import plain_project
from textual.widgets import Input

from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.project import load_project
from tui_mocap.reconstruction.settings import ReconstructionSettings
from tui_mocap.ui.capture.screen import CaptureScreen
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.markup.inspector import JointInspector
from tui_mocap.ui.markup.markup_picture import MarkupPicture
from tui_mocap.ui.markup.prompts import NamePrompt
from tui_mocap.ui.markup.screen import MarkupScreen
from tui_mocap.ui.open_file import OpenFileScreen
from tui_mocap.video.source import open_source

SIZE = (100, 30)


def templated_app(tmp_path: Path) -> MarkupApp:
    """A plain project with the biped template: placing goes hips, spine, ... by prompt."""
    session = MarkupSession.open(plain_project(tmp_path))
    session.apply_template("biped")
    if session.building:
        session.toggle_building()
    session.select_joint(0)
    return MarkupApp(session)


def messages(app) -> list[str]:
    return [str(note.message) for note in app._notifications]


def cell_of(picture: MarkupPicture, point: np.ndarray) -> tuple[int, int]:
    return picture.view.source_to_cell(float(point[0]), float(point[1]))


async def hips_clicked(app: MarkupApp, pilot) -> tuple[MarkupSession, MarkupPicture, np.ndarray]:
    """The first click of a templated mark-up, which places the hips: the session, the
    picture and where the hips went."""
    session, picture = app.session, app.screen.query_one(MarkupPicture)
    await pilot.click(MarkupPicture, offset=(20, 8))
    return session, picture, session.markup.points[0, 0].copy()


# ---- the mouse's rule ----------------------------------------------------------------------------

@run_async
async def test_a_click_one_cell_beside_a_placed_joint_places_the_prompted_joint_there(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session, picture, hips = await hips_clicked(app, pilot)
        assert session.joint_name == "spine"  # the prompt moves on
        col, row = cell_of(picture, hips)
        for offset in ((col + 1, row), (col, row + 1)):  # one cell right, then one below: both beside the marker
            prompted = session.joint
            await pilot.click(MarkupPicture, offset=offset)
            assert session.markup.points[0, prompted].tolist() == pytest.approx(list(picture.view.cell_to_source(*offset)))
        assert session.markup.points[0, 0].tolist() == pytest.approx(hips.tolist())  # the hips never moved
        assert [name for name in session.skeleton.names[:3]] == ["hips", "spine", "chest"]
        assert session.markup.present[0, :3].all()


@run_async
async def test_a_click_on_a_markers_own_cell_selects_it_and_the_next_click_places_the_next_joint(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session, picture, hips = await hips_clicked(app, pilot)
        await pilot.click(MarkupPicture, offset=cell_of(picture, hips))  # on the marker: selects, moves nothing
        assert session.joint_name == "hips"
        assert session.markup.points[0, 0].tolist() == pytest.approx(hips.tolist())
        assert not session.markup.present[0, 1]  # and places nothing
        assert str(app.screen.query_one("#prompt").render()).strip() == "next: place: spine"
        await pilot.click(MarkupPicture, offset=(40, 3))  # elsewhere: the prompted joint, not the selected hips
        assert session.markup.points[0, 0].tolist() == pytest.approx(hips.tolist())
        assert session.markup.points[0, 1].tolist() == pytest.approx(list(picture.view.cell_to_source(40, 3)))
        # A drag that starts on the marker's own cell moves it, as one undo step.
        start = cell_of(picture, hips)
        await pilot.mouse_down(MarkupPicture, offset=start)
        await pilot.hover(MarkupPicture, offset=(start[0] + 6, start[1] + 2))
        await pilot.mouse_up(MarkupPicture, offset=(start[0] + 6, start[1] + 2))
        await pilot.pause()
        moved = picture.view.cell_to_source(start[0] + 6, start[1] + 2)
        assert session.markup.points[0, 0].tolist() == pytest.approx(list(moved))
        await pilot.press("u")
        assert messages(app)[-1] == "undid: move hips"
        assert session.markup.points[0, 0].tolist() == pytest.approx(hips.tolist())
        assert session.markup.present[0].sum() == 2  # the hips and the spine, nothing else


@run_async
async def test_with_every_joint_placed_a_click_moves_nothing_and_enter_moves_the_selected_one(tmp_path: Path) -> None:
    session = MarkupSession.open(plain_project(tmp_path))
    session.toggle_building()  # one joint, the root: placing it places every joint
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        picture = app.screen.query_one(MarkupPicture)
        await pilot.click(MarkupPicture, offset=(20, 8))
        root = session.markup.points[0, 0].copy()
        await pilot.click(MarkupPicture, offset=(40, 3))
        assert session.markup.points[0, 0].tolist() == pytest.approx(root.tolist())
        assert any("root is already placed here: enter moves it to the cursor" in m for m in messages(app))
        assert session.cursor == pytest.approx(picture.view.cell_to_source(40, 3))
        await pilot.press("enter")  # the deliberate second key: the root goes where the click was
        assert session.markup.points[0, 0].tolist() == pytest.approx(list(picture.view.cell_to_source(40, 3)))
        await pilot.press("u")
        assert messages(app)[-1] == "undid: move root"
        assert session.markup.points[0, 0].tolist() == pytest.approx(root.tolist())


@run_async
async def test_undoing_a_first_placement_says_place_and_puts_the_joint_back_to_absent(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        await pilot.click(MarkupPicture, offset=(20, 8))
        await pilot.press("u")
        assert messages(app)[-1] == "undid: place hips"
        assert not session.markup.present[0, 0]
        await pilot.press("U")
        assert messages(app)[-1] == "redid: place hips" and session.markup.present[0, 0]


def test_the_keys_help_says_the_mouse_rule() -> None:
    from tui_mocap.ui.markup.markup_keys import HELP_EXTRA

    said = dict(HELP_EXTRA)
    assert "never moves a joint you placed" in said["click"] and "enter moves it" in said["click"]
    assert "own cell" in said["click marker"] and "one cell beside it places" in said["click marker"]
    assert "one undo step" in said["drag marker"]


# ---- dialogs keep the focus -------------------------------------------------------------------------

@run_async
async def test_the_save_template_dialog_stays_open_with_the_focus_on_a_name_clash(tmp_path: Path, own_templates: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        session = app.session
        names = list(session.skeleton.names)
        await pilot.press("S")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, NamePrompt)
        dialog.query_one(Input).value = "horse"  # a built-in template's name
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog and isinstance(app.focused, Input)
        assert "built-in template" in str(dialog.query_one("#problem").render())
        await pilot.press("n", "2")  # goes on typing in the dialog: `n` renames nothing on the screen
        assert dialog.query_one(Input).value == "horsen2"
        assert list(session.skeleton.names) == names
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, MarkupScreen) and (own_templates / "horsen2.json").exists()
        # Saving again under that name asks first; enter again replaces it.
        await pilot.press("S")
        await pilot.pause()
        app.screen.query_one(Input).value = "horsen2"
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, NamePrompt) and "enter again replaces it" in str(app.screen.query_one("#problem").render())
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, MarkupScreen)
        assert any(m.startswith("saved template") for m in messages(app))


@run_async
async def test_a_rename_to_a_taken_name_keeps_the_dialog_and_its_focus(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("n")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one(Input).value = "spine"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog and isinstance(app.focused, Input)
        assert str(dialog.query_one("#problem").render()).strip()
        await pilot.press("escape")
        assert app.session.skeleton.names[:2] == ["hips", "spine"]


@run_async
async def test_the_open_dialog_starts_in_the_path_and_says_so(tmp_path: Path) -> None:
    from textual.app import App

    class Opener(App):
        def on_mount(self) -> None:
            self.push_screen(OpenFileScreen(tmp_path, recent=[]))

    app = Opener()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        path = app.screen.query_one("#open-path", Input)
        assert app.focused is path
        words = str(app.screen.query_one("Label").render())
        assert "type a path, or Tab to pick one in the tree" in words
        await pilot.press("a", ".", "b", "v", "h")  # typing completes the folder shown, it does not replace it
        assert path.value == f"{tmp_path}/a.bvh"


@run_async
async def test_D_on_the_root_refuses_before_asking(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("D")
        await pilot.pause()
        assert isinstance(app.screen, MarkupScreen)
        assert any("the root has no bone" in m for m in messages(app))


# ---- telling the user -------------------------------------------------------------------------------

@run_async
async def test_a_read_only_mark_up_says_so_in_its_header_from_the_start_even_at_80_columns(tmp_path: Path) -> None:
    folder = plain_project(tmp_path)
    app = MarkupApp(MarkupSession.open(folder, read_only=True))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        header = str(app.screen.query_one("#info").render())
        assert header.startswith("plain.mocap  read-only")


@run_async
async def test_a_read_only_mark_up_refuses_before_a_dialog_asks(tmp_path: Path) -> None:
    app = MarkupApp(MarkupSession.open(plain_project(tmp_path), read_only=True))
    async with app.run_test(size=SIZE) as pilot:
        for key in ("n", "i", "T", "R"):
            await pilot.press(key)
            await pilot.pause()
            assert isinstance(app.screen, MarkupScreen), key
        assert sum("open read-only" in m for m in messages(app)) == 4


@run_async
async def test_a_read_only_capture_says_so_in_its_header(tmp_path: Path) -> None:
    make_app(tmp_path).project.save()
    video = tmp_path / "clip.avi"
    app = make_app(tmp_path, project=load_project(tmp_path / "clip.mocap", read_only=True), source_path=video)
    async with app.run_test(size=(80, 24)) as pilot:
        await settle(pilot)
        header = str(screen_of(app).query_one("#info").render())
        assert "clip.mocap  read-only" in header


@run_async
async def test_w_says_at_once_that_it_is_writing(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("w")
        assert any(m.startswith("writing the BVH of 3 frames") for m in messages(app))
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert not app.screen.bvh_progress  # done (here: nothing to reconstruct yet, and it says why)
        assert any("cannot reconstruct yet" in m for m in messages(app))


def test_settings_saved_says_what_changed(tmp_path: Path) -> None:
    session = MarkupSession.open(plain_project(tmp_path))
    said = session.set_reconstruction_settings(ReconstructionSettings(camera="pinhole", fov_degrees=60.0))
    assert said == "reconstruction settings saved: camera orthographic -> pinhole, 60 degree field of view"
    said = session.set_reconstruction_settings(ReconstructionSettings(camera="pinhole", fov_degrees=60.0, smoothing=5))
    assert said == "reconstruction settings saved: smoothing off -> 5 frames"
    assert session.set_reconstruction_settings(session.reconstruction_settings()) == "reconstruction settings unchanged"
    session.project.close()


@run_async
async def test_the_joint_inspector_is_compact_on_a_short_terminal(tmp_path: Path) -> None:
    app = templated_app(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        inspector = app.screen.query_one(JointInspector)
        assert inspector.compact and inspector.size.height <= 5
        await pilot.resize_terminal(120, 40)
        await pilot.pause()
        assert not inspector.compact


# ---- capture: undo after a removed frame was grabbed again ---------------------------------------------

@run_async
async def test_undo_after_removing_and_grabbing_a_frame_again_says_why_it_puts_nothing_back(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    folder = tmp_path / "clip.mocap"
    with open_source(tmp_path / "clip.avi") as source:
        for index in (3, 17, 30):
            app.project.add(index, source.read(index))
    async with app.run_test(size=SIZE) as pilot:
        screen: CaptureScreen = screen_of(app)
        await pilot.press("v")
        await settle(pilot)
        await pilot.press("right")  # frame 18/40, source index 17
        await settle(pilot)
        await pilot.press("x")
        assert (folder / "removed/frame_000017.png").exists()
        await pilot.press("v")  # the source: grab the same frame again
        screen.playback.seek(17)
        screen.refresh_picture()
        await settle(pilot)
        await pilot.press("c")
        await settle(pilot)
        assert app.project.indices == [3, 17, 30]
        await pilot.press("v", "u")
        await settle(pilot)
        assert messages(app)[-1] == ("Nothing put back: Frame 18/40 was grabbed again after the removal "
                                     "(its removed copy is deleted)")
        assert app.project.indices == [3, 17, 30] and (folder / "frames/frame_000017.png").exists()
        assert not (folder / "removed/frame_000017.png").exists()
        saved = json.loads((folder / "project.json").read_text())
        assert saved["removed"] == [] and [f["index"] for f in saved["frames"]] == [3, 17, 30]
        await pilot.press("u")
        assert messages(app)[-1] == "Nothing to undo"


def test_undo_of_a_removal_puts_back_the_frames_not_grabbed_again(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    project, folder = app.project, tmp_path / "clip.mocap"
    with open_source(tmp_path / "clip.avi") as source:
        for index in (3, 17, 30):
            project.add(index, source.read(index))
        project.remove([3, 17])
        project.add(17, source.read(17))
    assert [frame.index for frame in project.grabbed_again()] == [17]
    assert [frame.index for frame in project.undo_remove()] == [3]
    assert project.indices == [3, 17, 30] and project.removed == []
    assert not any((folder / "removed").iterdir())


def test_undo_names_what_each_key_did_to_a_point(tmp_path: Path) -> None:
    session = MarkupSession.open(plain_project(tmp_path))
    session.toggle_building()  # a new project builds: placing again would add a joint
    session.place(10.0, 10.0)
    session.place(20.0, 20.0)
    for _ in range(3):  # occluded, absent, visible again where it was
        session.cycle_visibility()
    assert [session.undo() for _ in range(5)] == [
        "undid: mark root visible", "undid: mark root absent", "undid: mark root occluded", "undid: move root",
        "undid: place root"]
    session.project.close()
