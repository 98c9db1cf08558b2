"""One settings table and one project-to-BVH workflow, seen from every surface: the
project codec, the command line, the mark-up's settings dialog, ``w`` and the Python API."""

from __future__ import annotations

import asyncio
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from markup_projects import horse_frames, make_project
from test_stabilize_cli import clip, video  # noqa: F401 (fixtures: a hand-held clip and its video)
from test_stabilize_cli import make_project as video_project

from tui_mocap import jsonpath as J
from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup
from tui_mocap.cli import main
from tui_mocap.markup_editor.session import MarkupActionError, MarkupSession
from tui_mocap.project import load_project
from tui_mocap.project.settings_codec import decode_settings, encode_settings
from tui_mocap.reconstruction.settings import SETTINGS, ReconstructionSettings, SettingsError, settings_from_text
from tui_mocap.stabilize.project_link import CACHE_FILE
from tui_mocap.stabilize.settings import StabilizeSettings
from tui_mocap.workflows import bvh_bytes, reconstruct_project, write_bvh_and_report

STEP = 3  # every third source frame is grabbed: rows and source frames differ


def marked_project(tmp_path: Path, count: int = 8, step: int = STEP, name: str = "horse.mocap") -> Path:
    """A project of the trotting horse, every point placed by the user."""
    images, points, definition = horse_frames(count)
    folder = tmp_path / name
    project = make_project(folder, images, step=step)
    markup = empty_markup(definition, count)
    markup.points[:] = points
    markup.visibility[:] = Visibility.VISIBLE
    markup.source[:] = PointSource.USER
    project.store_markup(markup)
    project.save()
    return folder


@pytest.fixture(scope="module")
def small_project(tmp_path_factory) -> Path:
    return marked_project(tmp_path_factory.mktemp("small"))


# ---- the table: every surface accepts and refuses alike ---------------------------------------

OPTIONS = {"scale": "--scale", "side_on_frame": "--side-on-frame", "smoothing": "--smoothing", "fov_degrees": "--fov",
           "elevation_degrees": "--elevation"}
CASES = [("smoothing", "0", True), ("smoothing", "3", True), ("smoothing", "1001", True), ("smoothing", "4", False),
         ("smoothing", "1003", False), ("smoothing", "-1", False), ("smoothing", "5000", False),
         ("fov_degrees", "60", True), ("fov_degrees", "179.5", True), ("fov_degrees", "180", False),
         ("fov_degrees", "0", False), ("elevation_degrees", "-89.5", True), ("elevation_degrees", "90", False),
         ("scale", "2.5", True), ("scale", "0", False), ("scale", "1e13", False),
         ("side_on_frame", "6", True), ("side_on_frame", "-1", False)]


def json_value(name: str, text: str) -> object:
    return int(text) if name in ("smoothing", "side_on_frame") else float(text)


def codec_verdict(name: str, text: str) -> str | None:
    block = {name: json_value(name, text), **({"camera": "pinhole"} if name == "fov_degrees" else {})}
    try:
        decode_settings(block, source_frame_count=100)
    except J.Invalid as error:
        assert error.path == ["reconstruction", name]
        return error.message
    return None


def dialog_verdict(name: str, text: str) -> str | None:
    try:
        settings_from_text(ReconstructionSettings(), {name: text})
    except SettingsError as error:
        assert error.name == name
        return error.message
    return None


def cli_verdict(folder: Path, out: Path, name: str, text: str, capsys) -> str | None:
    code = main(["convert", str(folder), "-o", str(out), f"{OPTIONS[name]}={text}", "--no-refine"])
    err = capsys.readouterr().err
    if code == 0:
        return None
    assert code == 2 and OPTIONS[name] in err, err
    return err.split(f"{OPTIONS[name]}: ", 1)[1].strip()


@pytest.mark.parametrize("name, text, accepted", CASES)
def test_a_setting_is_accepted_or_refused_alike_with_one_message(small_project, tmp_path, capsys, name, text, accepted):
    verdicts = [codec_verdict(name, text), dialog_verdict(name, text), cli_verdict(small_project, tmp_path / "o.bvh", name, text, capsys)]
    if accepted:
        assert verdicts == [None, None, None]
    else:
        assert verdicts[0] is not None and verdicts == [verdicts[0]] * 3  # the table's message, everywhere
        assert verdicts[0].startswith("expected ")


def test_the_table_is_the_settings_class() -> None:
    assert [setting.name for setting in SETTINGS] == list(ReconstructionSettings().to_dict())
    settings = ReconstructionSettings(scale=2.0, side_on_frame=4, smoothing=5, camera="pinhole", fov_degrees=50.0)
    stabilization = StabilizeSettings(False, ((1, 2, 3, 4),))
    assert decode_settings(json.loads(json.dumps(encode_settings(settings, stabilization)))) == (settings, stabilization)


def test_a_project_saved_with_an_even_window_opens_and_reconstructs_as_before(small_project, tmp_path) -> None:
    folder = tmp_path / "even.mocap"
    shutil.copytree(small_project, folder)
    document = json.loads((folder / "project.json").read_text())
    document["reconstruction"]["smoothing"] = 4  # earlier versions accepted it and averaged over 5
    (folder / "project.json").write_text(json.dumps(document))
    project = load_project(folder, read_only=True)
    assert project.settings.smoothing == 5 and "smoothing 4 is read as 5" in project.warnings[0]
    five = reconstruct_project(load_project(small_project, read_only=True), {"smoothing": 5}, follow_camera=False)
    assert bvh_bytes(reconstruct_project(project, follow_camera=False).motion) == bvh_bytes(five.motion)


# ---- side_on_frame is a source frame ----------------------------------------------------------

def test_side_on_frame_is_a_source_frame_on_the_command_line(small_project, tmp_path, capsys) -> None:
    report = tmp_path / "r.json"
    assert main(["convert", str(small_project), "-o", str(tmp_path / "a.bvh"), "--side-on-frame", "6",
                 "--report", str(report)]) == 0
    assert json.loads(report.read_text())["scale_method"] == "side-on frame"
    project = load_project(small_project, read_only=True)
    row_two = reconstruct_project(project, {"side_on_frame": 6})  # source frame 6 is row 2 (every third grabbed)
    assert (tmp_path / "a.bvh").read_bytes() == bvh_bytes(row_two.motion)
    assert main(["convert", str(small_project), "-o", str(tmp_path / "b.bvh"), "--side-on-frame", "2"]) == 2
    assert "--side-on-frame: source frame 2 is not one of the grabbed frames (0, 3, 6" in capsys.readouterr().err


def test_side_on_frame_is_a_source_frame_in_the_dialog(tmp_path: Path) -> None:
    asyncio.run(_side_on_frame_in_the_dialog(tmp_path))


async def _side_on_frame_in_the_dialog(tmp_path: Path) -> None:
    from tui_mocap.ui.markup.app import MarkupApp

    session = MarkupSession.open(marked_project(tmp_path))
    session.select_frame(2)
    app = MarkupApp(session)
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.press("R")
        await pilot.pause()
        dialog = app.screen
        assert "this one: 6, Frame 3/" in " ".join(str(label.content) for label in dialog.query("Label"))
        field = dialog.query_one("#side_on_frame")
        field.value = "7"  # not grabbed
        field.focus()
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog and "source frame 7 is not one of the grabbed frames" in str(dialog.query_one("#error").content)
        field.value = "6"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is not dialog and session.reconstruction_settings().side_on_frame == 6
        session.flush()
    assert json.loads((session.project.folder / "project.json").read_text())["reconstruction"]["side_on_frame"] == 6


# ---- the three callers write the same file ------------------------------------------------------

IRREGULAR_ROWS = np.array([0, 4, 8, 12, 20, 24, 28, 36])  # a gap: the motion is resampled to the source's rate


def test_convert_w_and_the_python_api_write_the_same_bvh(clip, video, tmp_path, capsys) -> None:  # noqa: F811
    folder = tmp_path / "clip.mocap"
    video_project(folder, video, clip, IRREGULAR_ROWS)
    fresh = tmp_path / "fresh.mocap"
    shutil.copytree(folder, fresh)
    session = MarkupSession.open(folder)
    assert session.camera_motion_needed()
    path, warnings = session.write_bvh(tmp_path / "w.bvh")
    assert any("(similarity)" in w for w in warnings) and any("interpolated" in w for w in warnings)
    session.project.close()
    assert main(["convert", str(folder), "-o", str(tmp_path / "cli.bvh")]) == 0
    assert main(["convert", str(fresh), "-o", str(tmp_path / "fresh.bvh")]) == 0  # following the camera itself
    capsys.readouterr()
    outcome = reconstruct_project(load_project(folder, read_only=True))
    written = {name: (tmp_path / name).read_bytes() for name in ("w.bvh", "cli.bvh", "fresh.bvh")}
    assert outcome.steady.applied and set(written.values()) == {bvh_bytes(outcome.motion)}


def test_convert_fills_the_camera_motion_cache_and_names_the_model_used(clip, video, tmp_path, capsys) -> None:  # noqa: F811
    folder = tmp_path / "clip.mocap"
    video_project(folder, video, clip)
    assert main(["convert", str(folder), "-o", str(tmp_path / "a.bvh")]) == 0
    assert "(similarity)" in capsys.readouterr().err and (folder / CACHE_FILE).exists()
    session = MarkupSession.open(folder, read_only=True)
    assert not session.camera_motion_needed()  # the 3D check shows the steadied path at once
    from tui_mocap.markup_editor.depth_check import solve_clip

    assert solve_clip(session.snapshot()).subtitle == "root path steadied"
    assert main(["convert", str(folder), "-o", str(tmp_path / "b.bvh"), "--fov", "60"]) == 0
    assert "camera motion taken out over frames 1-37 (rotation)" in capsys.readouterr().err


# ---- w in a read-only session, and the undo stack after w -----------------------------------------

def test_a_read_only_session_writes_only_outside_the_project(tmp_path, monkeypatch) -> None:
    folder = marked_project(tmp_path)
    holder = MarkupSession.open(folder)
    before = sorted((p.relative_to(folder), p.stat().st_mtime_ns) for p in folder.rglob("*") if p.name != "project.lock")
    viewer = MarkupSession.open(folder, read_only=True)
    with pytest.raises(MarkupActionError, match="outside the project folder"):
        viewer.write_bvh(folder / "horse.bvh")
    monkeypatch.chdir(folder / "frames")  # the working folder inside the project: the file goes beside it
    assert viewer.default_bvh_path() == tmp_path / "horse.bvh"
    path, _ = viewer.write_bvh()
    assert path == tmp_path / "horse.bvh" and path.read_bytes().startswith(b"HIERARCHY")
    after = sorted((p.relative_to(folder), p.stat().st_mtime_ns) for p in folder.rglob("*") if p.name != "project.lock")
    assert after == before  # nothing of the project another session holds was touched
    holder.project.close()


def test_w_in_a_read_only_mark_up_asks_for_a_file_outside_the_project(tmp_path, monkeypatch) -> None:
    asyncio.run(_w_read_only(tmp_path, monkeypatch))


async def _w_read_only(tmp_path: Path, monkeypatch) -> None:
    from tui_mocap.ui.markup.app import MarkupApp
    from tui_mocap.ui.markup.prompts import NamePrompt

    folder = marked_project(tmp_path)
    holder = MarkupSession.open(folder)
    monkeypatch.chdir(tmp_path)
    app = MarkupApp(MarkupSession.open(folder, read_only=True))
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.press("w")
        await pilot.pause()
        assert isinstance(app.screen, NamePrompt)
        app.screen.query_one("#name").value = str(folder / "inside.bvh")
        await pilot.press("enter")
        await pilot.pause()
        assert not (folder / "inside.bvh").exists()
        # Refused in the dialog, which stays open with the focus to name another file.
        assert isinstance(app.screen, NamePrompt) and "outside the project folder" in str(app.screen.query_one("#problem").render())
        app.screen.query_one("#name").value = str(tmp_path / "horse.bvh")
        await pilot.press("enter")
        await app.workers.wait_for_complete()
        await pilot.pause()
    assert (tmp_path / "horse.bvh").exists()
    holder.project.close()


def test_w_flags_doubtful_depths_without_taking_the_users_undo_step(tmp_path) -> None:
    session = MarkupSession.open(marked_project(tmp_path))
    session.select_frame(1)
    session.select_joint(3)
    # 60 px off: its bones are drawn longer than the clip's lengths allow, which the
    # reconstruction doubts (a clean procedural clip leaves nothing to flag).
    session.place(*(session.markup.points[1, 3] + 60.0))
    session.toggle_keyframe()
    steps = [edit.label for edit in session.history.done]
    session.markup.review[:] = False
    session.write_bvh(tmp_path / "out.bvh")
    flagged = session.markup.review.copy()
    assert flagged.any() and [edit.label for edit in session.history.done] == steps  # w is no undo step
    assert session.undo() == "undid: toggle keyframe"  # u undoes the user's last edit
    assert session.markup.review.sum() == flagged.sum()  # and the flags stay
    session.project.close()
    assert load_project(session.project.folder, read_only=True).markup_view().review.sum() == flagged.sum()


def test_the_timeline_is_redrawn_after_w(tmp_path: Path) -> None:
    asyncio.run(_timeline_after_w(tmp_path))


async def _timeline_after_w(tmp_path: Path) -> None:
    from tui_mocap.ui.markup.app import MarkupApp
    from tui_mocap.ui.markup.timeline import Timeline

    session = MarkupSession.open(marked_project(tmp_path))
    session.select_frame(1)
    session.select_joint(3)
    session.place(*(session.markup.points[1, 3] + 60.0))  # a bone the reconstruction doubts (see above)
    session.markup.review[:] = False
    app = MarkupApp(session)
    async with app.run_test(size=(120, 36)) as pilot:
        timeline = app.screen.query_one(Timeline)
        shown = lambda: repr(timeline.render_line(0))
        drawn = shown()
        await pilot.press("w")
        await app.workers.wait_for_complete()  # the BVH is written in a thread
        await pilot.pause()
        assert session.markup.review.any() and shown() != drawn


# ---- the BVH and the report: both or neither -----------------------------------------------------

def test_the_bvh_and_its_report_are_written_together_or_not_at_all(small_project, tmp_path, capsys) -> None:
    bvh, report = tmp_path / "out.bvh", tmp_path / "out.json"
    assert main(["convert", str(small_project), "-o", str(bvh), "--report", str(report)]) == 0
    assert bvh.exists() and json.loads(report.read_text())["frames"] == 8
    bvh.unlink()
    report.unlink()
    report.mkdir()  # the report cannot be written: neither is
    assert main(["convert", str(small_project), "-o", str(bvh), "--report", str(report)]) != 0
    assert not bvh.exists()
    capsys.readouterr()


def test_a_failed_pair_leaves_the_files_before_it(small_project, tmp_path) -> None:
    outcome = reconstruct_project(load_project(small_project, read_only=True))
    bvh, report = tmp_path / "out.bvh", tmp_path / "report"
    bvh.write_text("the file before")
    report.mkdir()
    with pytest.raises(OSError):
        write_bvh_and_report(outcome.motion, bvh, outcome.report(), report)
    assert bvh.read_text() == "the file before"
    write_bvh_and_report(outcome.motion, bvh, outcome.report(), tmp_path / "report.json")
    assert bvh.read_bytes() == bvh_bytes(outcome.motion) and (tmp_path / "report.json").exists()


def test_the_3d_checks_solve_inputs_change_with_the_skeletons_shape_not_with_selection(tmp_path: Path) -> None:
    from tui_mocap.markup_editor.depth_check import solve_inputs

    session = MarkupSession.open(marked_project(tmp_path))
    state = lambda: (session.project.settings, session.project.stabilization, session.project.indices)  # noqa: E731
    before = solve_inputs(session.markup, *state())
    session.select_frame(1)
    session.select_joint(3)
    assert solve_inputs(session.markup, *state()) == before  # looking around solves nothing again
    session.reparent(session.parent_choices()[0])
    assert solve_inputs(session.markup, *state()) != before  # a new parent is a new skeleton to solve
    session.project.close()
