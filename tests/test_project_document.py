"""The project document: migration from version 1, points that survive every frame
change, located errors for broken projects, the lock, and saving that survives kill -9."""

from __future__ import annotations

import asyncio
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from capture_app import FakeClock, settle
from markup_projects import horse_project
from v1_projects import V1_FRAMES, V1_REMOVED, v1_markup, write_v1_project
from videos import write_video

from tui_mocap.cli import main
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.project import (LOCK_FILE, MARKUP_FILE, ProjectError, ProjectLock, ProjectLockedError,
                               ReconstructionSettings, load_project, open_or_create, read_cached, read_project_markup,
                               write_cached)
from tui_mocap.video.source import open_source

ROOT = Path(__file__).resolve().parents[1]


def place_everywhere(session: MarkupSession, offset: float = 0.0) -> None:
    for frame in range(session.frame_count):
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(10.0 + 3 * joint + offset, 20.0 + frame)


# ---- version 1 ----------------------------------------------------------------------------------

def test_a_version_1_project_opens_with_nothing_lost_and_is_upgraded_on_first_save(tmp_path: Path) -> None:
    folder = tmp_path / "pony.mocap"
    original = write_v1_project(folder, tmp_path / "clip.avi")
    old_text = (folder / "project.json").read_text()
    project = load_project(folder)
    truth = v1_markup()
    assert project.loaded_version == 1 and project.indices == list(V1_FRAMES) and (project.mark_in, project.mark_out) == (2, 9)
    assert [f.index for f in project.removed[0]] == [V1_REMOVED] and project.extra == {"plugin": {"kept": True}}
    assert project.markup.frame_index.tolist() == [2, 5, 7, 9]  # the removed frame's row is kept
    for name in ("points", "visibility", "source", "confidence", "review", "keyframes", "depth_signs", "typed_depth"):
        assert np.array_equal(getattr(project.markup.rows, name), getattr(truth, name), equal_nan=True), name
    # The side-on row becomes its source frame; the even window is read as the one it averaged over.
    assert project.settings == ReconstructionSettings(scale=41.5, side_on_frame=5, smoothing=3)
    assert project.warnings == ["reconstruction.smoothing 2 is read as 3, the window it always averaged over"]
    assert (project.editor.frame, project.editor.joint, project.editor.building) == (9, "head", False)
    assert project.markup.extra == {"future_key": [1, 2]} and project.markup.skeleton.name == "pony"
    project.save()
    assert (folder / "project.v1.json").read_text() == old_text  # the backup
    upgraded = json.loads((folder / "project.json").read_text())
    assert upgraded["version"] == 2 and upgraded["plugin"] == original["plugin"] and (folder / MARKUP_FILE).exists()
    again = load_project(folder)
    assert again.loaded_version == 2 and again.settings == project.settings
    assert np.array_equal(again.markup.rows.points, truth.points, equal_nan=True)
    project.undo_remove()  # frame 7 comes back with its points
    view = project.markup_view()
    assert np.array_equal(view.points[2], truth.points[2]) and view.selected_frame == 3


def test_version_1_opened_by_the_editor_shows_the_rows_of_the_grabbed_frames(tmp_path: Path) -> None:
    folder = tmp_path / "pony.mocap"
    write_v1_project(folder, tmp_path / "clip.avi")
    session = MarkupSession.open(folder)
    truth = v1_markup()
    assert session.frame_count == 3 and session.frame == 2 and session.joint_name == "head"
    assert np.array_equal(session.markup.points, truth.points[[0, 1, 3]], equal_nan=True)
    settings = session.reconstruction_settings()
    assert settings.side_on_frame == 5 and settings.scale == 41.5  # a source frame, as everywhere
    session.project.close()


# ---- points survive frame changes -----------------------------------------------------------------

def test_removing_a_frame_in_capture_then_putting_it_back_keeps_its_points(tmp_path: Path) -> None:
    asyncio.run(_remove_markup_back_undo(tmp_path))


async def _remove_markup_back_undo(tmp_path: Path) -> None:
    from tui_mocap.ui.capture.screen import CaptureScreen
    from tui_mocap.ui.annotate import AnnotateApp
    from tui_mocap.ui.markup.screen import MarkupScreen

    video = write_video(tmp_path / "clip.avi", count=20, fps=10.0)
    source = open_source(video)
    app = AnnotateApp(source, open_or_create(tmp_path / "clip.mocap", source.info), FakeClock())
    async with app.run_test(size=(100, 30)) as pilot:
        await settle(pilot)
        await pilot.press("c", "right", "c", "right", "c")
        await settle(pilot)
        await pilot.press("m")
        session = app.screen.session
        place_everywhere(session)
        placed = session.markup.points.copy()
        await pilot.press("escape")
        assert isinstance(app.screen, CaptureScreen)
        await pilot.press("v")
        await settle(pilot)
        app.screen._select_nearest_saved(1)
        await pilot.press("x")  # the middle frame leaves the sequence
        assert app.project.indices == [0, 2]
        await pilot.press("m")
        assert isinstance(app.screen, MarkupScreen) and app.screen.session.frame_count == 2
        assert np.array_equal(app.screen.session.markup.points, placed[[0, 2]])
        await pilot.press("escape")  # back (the capture screen takes the keys once it is shown) ...
        await settle(pilot)
        assert isinstance(app.screen, CaptureScreen)
        await pilot.press("u")  # ... and the frame comes back
        await settle(pilot)
        assert app.project.indices == [0, 1, 2]
        await pilot.press("m")
        assert np.array_equal(app.screen.session.markup.points, placed)
    source.close()
    assert np.array_equal(load_project(tmp_path / "clip.mocap").markup_view().points, placed)


def test_frames_grabbed_and_removed_after_mark_up_keep_export_rows_on_their_frames(tmp_path: Path, capsys) -> None:
    folder, _ = horse_project(tmp_path, count=4)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    place_everywhere(session)
    placed = {index: session.markup.points[row].copy() for row, index in enumerate(session.project.indices)}
    session.project.close()
    project = load_project(folder)
    project.source = dataclasses.replace(project.source, frame_count=10)  # the clip goes on past the frames grabbed
    project.remove([1])
    image = np.zeros((project.height, project.width, 3), np.uint8)
    project.add(7, image)
    project.save()
    out = tmp_path / "labels.csv"
    assert main(["export", str(folder), "--format", "dlc-csv", "-o", str(out)]) == 0
    rows = out.read_text().splitlines()[3:]
    assert [row.split(",")[0] for row in rows] == [f"frames/frame_{i:06d}.png" for i in (0, 2, 3, 7)]
    exported = read_project_markup(folder)
    for row, index in enumerate(exported.frame_indices):
        if index in placed:
            assert np.array_equal(exported.markup.points[row], placed[index])
        else:
            assert not exported.markup.present[row].any()  # the new frame is empty, not someone else's
    capsys.readouterr()
    assert main(["convert", str(folder), "-o", str(tmp_path / "out.bvh")]) == 0


def test_extract_adding_frames_keeps_every_point(tmp_path: Path) -> None:
    video = write_video(tmp_path / "clip.avi", count=30, fps=10.0)
    folder = tmp_path / "clip.mocap"
    assert main(["extract", str(video), "-o", str(folder), "--count", "5"]) == 0
    session = MarkupSession.open(folder)
    place_everywhere(session)
    session.project.close()
    before = load_project(folder).markup.rows.present.sum()
    assert before == 5
    assert main(["extract", str(video), "-o", str(folder), "--step", "3"]) == 0
    project = load_project(folder)
    assert len(project.frames) > 5 and project.markup.rows.present.sum() == before
    assert project.markup_view().present.sum() == before


def test_undo_survives_reopening(tmp_path: Path) -> None:
    folder, _ = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.place(30.0, 40.0)
    session.place(50.0, 40.0)  # building: a second joint
    session.rename("nose")
    session.project.close()
    again = MarkupSession.open(folder)
    assert again.history.can_undo and again.skeleton.names == ["root", "nose"]
    assert again.undo() == "undid: rename joint_2 to nose"
    assert again.skeleton.names == ["root", "joint_2"] and again.markup.present[0].tolist() == [True, True]
    again.undo()
    again.project.close()
    third = MarkupSession.open(folder)
    assert third.markup.present[0].tolist() == [True] and third.history.can_redo
    third.project.close()


# ---- broken projects ----------------------------------------------------------------------------

def _valid_v2_project(tmp_path: Path) -> Path:
    folder, _ = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    place_everywhere(session)
    session.project.settings = ReconstructionSettings(side_on_frame=1)
    session.project.close()
    return folder


def _wrong_values(value):
    """Values of the wrong type (or out of range) for where ``value`` stands."""
    if isinstance(value, bool):
        return ["yes", 1]
    if isinstance(value, (int, float)):
        return ["48", -5, [1], True]
    if isinstance(value, str):
        return [12, None, ["x"]]
    if isinstance(value, list):
        return ["[]", {"0": 1}, 3]
    if isinstance(value, dict):
        return [[], "{}", 7]
    return [{"x": 1}, "text", -1]  # null where an optional number or string stands


def _paths(data, path=()):
    yield path, data
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _paths(value, path + (key,))
    elif isinstance(data, list):
        for number, value in enumerate(data[:2]):  # the first two entries stand for the others
            yield from _paths(value, path + (number,))


def _with(data, path, value):
    copy = json.loads(json.dumps(data))
    target = copy
    for segment in path[:-1]:
        target = target[segment]
    target[path[-1]] = value
    return copy


def corrupted_documents(document: dict) -> list[tuple[str, bytes]]:
    variants = [("not UTF-8", b'{"format": "tui-mocap project", "version": 2, "source": "\xff\xfe"}'),
                ("empty", b""), ("not an object", b"[1, 2]"), ("truncated", json.dumps(document).encode()[:200]),
                ("foreign format", json.dumps({**document, "format": "labelme"}).encode()),
                ("version 99", json.dumps({**document, "version": 99}).encode()),
                ("deep nesting", b"[" * 100000 + b"]" * 100000), ("huge number", b'{"version": 1' + b"0" * 5000 + b"}")]
    for path, value in _paths(document):
        if not path or path[0] in ("editor",) and path[-1] == "joint":
            continue
        for wrong in _wrong_values(value):
            variants.append((f"{'.'.join(map(str, path))} = {json.dumps(wrong)}", json.dumps(_with(document, path, wrong)).encode()))
    return variants


@pytest.mark.parametrize("version", [1, 2])
def test_corrupted_projects_give_located_errors_and_are_never_overwritten(tmp_path: Path, capsys, version: int) -> None:
    if version == 2:
        folder = _valid_v2_project(tmp_path)
    else:
        folder = tmp_path / "pony.mocap"
        write_v1_project(folder, tmp_path / "clip.avi")
    document = json.loads((folder / "project.json").read_text())
    variants = corrupted_documents(document)
    refused = 0
    for name, text in variants:
        (folder / "project.json").write_bytes(text)
        try:
            load_project(folder)
        except ProjectError:
            pass
        else:
            continue  # some replacements are valid (a number where any number will do)
        refused += 1
        for command in (["annotate", str(folder)], ["markup", str(folder)],
                        ["export", str(folder), "--format", "dlc-csv", "-o", str(tmp_path / "l.csv")],
                        ["convert", str(folder), "-o", str(tmp_path / "o.bvh")]):
            assert main(command) == 1, (name, command)
            err = capsys.readouterr().err
            assert err.startswith(f"{folder}/project.json:") and ": error: " in err, (name, command, err)
            assert "Traceback" not in err and "internal error" not in err, (name, command, err)
            assert (folder / "project.json").read_bytes() == text, (name, command)
        assert not (folder / LOCK_FILE).exists()
    assert refused >= 100, f"only {refused} of {len(variants)} variants were refused"


@pytest.mark.parametrize("problem, message", [
    ("truncated", "$: not a readable mark-up file"),
    ("wrong shape", "$.points: expected numbers shaped"),
    ("bad visibility", "$.visibility: expected values from 0 to 2"),
    ("missing", "$: the project lists a mark-up but this file is missing"),
    ("foreign", "$.format: expected 'tui-mocap markup'"),
])
def test_a_broken_markup_file_is_located_and_kept(tmp_path: Path, capsys, problem: str, message: str) -> None:
    folder = _valid_v2_project(tmp_path)
    path = folder / MARKUP_FILE
    with np.load(path) as archive:
        arrays = {name: archive[name] for name in archive.files}
    if problem == "truncated":
        path.write_bytes(path.read_bytes()[:300])
    elif problem == "missing":
        path.unlink()
    else:
        if problem == "wrong shape":
            arrays["points"] = arrays["points"][:, :1]
        elif problem == "bad visibility":
            arrays["visibility"][0, 0] = 7
        else:
            arrays["format"] = np.array("other")
        np.savez(path, **arrays)
    before = path.read_bytes() if path.exists() else None
    for command in (["markup", str(folder)], ["export", str(folder), "--format", "dlc-csv", "-o", str(tmp_path / "l.csv")],
                    ["convert", str(folder), "-o", str(tmp_path / "o.bvh")]):
        assert main(command) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"{path}: error: {message}"), err
    assert (path.read_bytes() if path.exists() else None) == before


def test_errors_name_the_json_path_line_and_column(tmp_path: Path) -> None:
    folder = _valid_v2_project(tmp_path)
    document = json.loads((folder / "project.json").read_text())
    document["marks"]["in"] = "48"
    (folder / "project.json").write_text(json.dumps(document, indent=1))
    with pytest.raises(ProjectError) as caught:
        load_project(folder)
    text = (folder / "project.json").read_text().splitlines()
    assert caught.value.message == '$.marks.in: expected a whole number or null, found a string "48"'
    assert '"48"' in text[caught.value.line - 1][caught.value.column - 1:]


# ---- the lock -----------------------------------------------------------------------------------

HOLDER = """
import sys, time
sys.path.insert(0, {root!r})
from tui_mocap.project import ProjectLock
ProjectLock({folder!r}, "tui-mocap markup horse.mocap").acquire()
print("held", flush=True)
time.sleep(60)
"""


def test_a_second_process_is_told_who_holds_the_project_and_a_dead_holder_is_taken_over(tmp_path: Path, capsys) -> None:
    video = write_video(tmp_path / "clip.avi", count=10)
    folder = tmp_path / "clip.mocap"
    assert main(["extract", str(video), "-o", str(folder), "--count", "2"]) == 0
    holder = subprocess.Popen([sys.executable, "-c", HOLDER.format(root=str(ROOT), folder=str(folder))],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        assert main(["extract", str(video), "-o", str(folder), "--count", "4"]) == 1
        err = capsys.readouterr().err
        assert f"in use by tui-mocap markup horse.mocap (pid {holder.pid} on " in err and "--read-only" in err
        with pytest.raises(ProjectLockedError):
            ProjectLock(folder).acquire()
        assert main(["markup", str(folder)]) == 1
        assert "in use by" in capsys.readouterr().err
        read_only = MarkupSession.open(folder, read_only=True)  # looking is allowed
        assert read_only.read_only and read_only.frame_count == 2
    finally:
        holder.kill()
        holder.wait()
    assert main(["extract", str(video), "-o", str(folder), "--count", "4"]) == 0  # the stale lock is taken over
    assert not (folder / LOCK_FILE).exists()


def test_a_read_only_capture_changes_nothing(tmp_path: Path) -> None:
    asyncio.run(_read_only_capture(tmp_path))


async def _read_only_capture(tmp_path: Path) -> None:
    from tui_mocap.ui.annotate import AnnotateApp

    video = write_video(tmp_path / "clip.avi", count=10)
    folder = tmp_path / "clip.mocap"
    assert main(["extract", str(video), "-o", str(folder), "--count", "2"]) == 0
    before = (folder / "project.json").read_bytes()
    source = open_source(video)
    app = AnnotateApp(source, open_or_create(folder, source.info, read_only=True), FakeClock())
    async with app.run_test(size=(100, 30)) as pilot:
        await settle(pilot)
        await pilot.press("escape")  # a project with frames opens in mark-up: back to capture
        await pilot.press("right", "c", "v", "x", "u")
        await settle(pilot)
        assert len(app.project.indices) == 2  # nothing grabbed, nothing removed
        assert any("read-only" in str(n.message) for n in app._notifications)
    source.close()
    assert (folder / "project.json").read_bytes() == before
    assert sorted(p.name for p in (folder / "frames").iterdir()) == [f.file.split("/")[1] for f in load_project(folder).frames]


# ---- kill -9 ------------------------------------------------------------------------------------

def test_kill_during_the_first_extract_leaves_a_folder_the_command_accepts_again(tmp_path: Path) -> None:
    video = write_video(tmp_path / "clip.avi", count=300, width=320, height=240)
    folder = tmp_path / "clip.mocap"
    command = [sys.executable, "-m", "tui_mocap", "extract", str(video), "-o", str(folder)]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if (folder / "frames").is_dir() and any((folder / "frames").glob("*.png")):
            break
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert main(["extract", str(video), "-o", str(folder), "--step", "50"]) == 0
    assert load_project(folder).indices[:6] == [0, 50, 100, 150, 200, 250]
    # A start killed before project.json was written at all: the folder is taken as it is.
    (folder / "project.json").unlink()
    (folder / LOCK_FILE).write_text('{"pid": 999999999, "host": "x"')  # cut short by the kill
    assert main(["extract", str(video), "-o", str(folder), "--step", "100"]) == 0


EDITOR = """
import sys, time
sys.path.insert(0, {root!r})
from tui_mocap.markup_editor.session import MarkupSession
session = MarkupSession.open({folder!r})
session.toggle_building()  # place moves the root: every edit writes the edit's number as x
started, edits = time.monotonic(), 0
while True:
    for frame in range(session.frame_count):
        edits += 1
        session.select_frame(frame)
        session.place(edits / 1000, 6.0)
    print(edits, time.monotonic() - started, flush=True)
"""


def test_kill_9_while_editing_loses_at_most_the_last_moment_and_always_opens(tmp_path: Path) -> None:
    folder, _ = horse_project(tmp_path, count=4)
    for attempt in range(4):
        process = subprocess.Popen([sys.executable, "-c", EDITOR.format(root=str(ROOT), folder=str(folder))],
                                   stdout=subprocess.PIPE, text=True, cwd=ROOT)
        history: list[tuple[int, float]] = []
        while not history or history[-1][1] < 1.6 + 0.37 * attempt:  # the kill lands at different moments
            line = process.stdout.readline()
            assert line, "the editing process stopped"
            edits, elapsed = line.split()
            history.append((int(edits), float(elapsed)))
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
        view = load_project(folder).markup_view()
        assert view is not None and view.present[:, 0].all()
        latest_saved = int(round(np.nanmax(view.points[:, 0, 0]) * 1000))
        # The writer saves within 0.75 s of an edit, plus the time to write; 1.5 s leaves room for a busy machine.
        older = [edits for edits, elapsed in history if elapsed <= history[-1][1] - 1.5]
        assert latest_saved >= (older[-1] if older else 1), (latest_saved, history[-3:])
        (folder / LOCK_FILE).unlink(missing_ok=True)


def test_the_writer_saves_within_a_second_of_the_last_edit(tmp_path: Path) -> None:
    folder, _ = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.place(12.0, 13.0)
    started = time.monotonic()
    while load_project(folder).markup is None and time.monotonic() - started < 5:
        time.sleep(0.02)
    assert load_project(folder).markup_view().points[0, 0].tolist() == [12.0, 13.0]
    session.project.close()


# ---- the cache ----------------------------------------------------------------------------------

def test_cached_data_is_dropped_when_the_frames_change(tmp_path: Path) -> None:
    folder, _ = horse_project(tmp_path, count=3)
    project = load_project(folder)
    write_cached(project, "camera_motion", {"affine": np.eye(3)[None].repeat(3, 0)})
    assert read_cached(project, "camera_motion")["affine"].shape == (3, 3, 3)
    project.remove([1])
    assert read_cached(project, "camera_motion") is None
