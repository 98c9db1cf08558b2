"""The reconstruction drawn over the footage: where the joints land, how the errors are
coloured, ``render PROJECT --overlay`` to MP4, GIF and a PNG contact sheet, the report's
worst frames, and the mark-up's overlay key."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image
from test_stabilize_cli import clip, video  # noqa: F401 (fixtures: a hand-held clip and its video)
from test_stabilize_cli import make_project as video_project
from test_workflows import marked_project

from tui_mocap.cli import main
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.project import load_project
from tui_mocap.render.overlay import BAD_PIXELS, draw_reprojection, error_colours
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.markup.markup_keys import OVERLAY_KEY
from tui_mocap.ui.markup.overlay_view import OverlayScreen
from tui_mocap.workflows import reconstruct_project
from tui_mocap.workflows.overlay_check import OverlayPictures, overlay_check

FRAMES = 8


@pytest.fixture(scope="module")
def horse(tmp_path_factory) -> Path:
    return marked_project(tmp_path_factory.mktemp("overlay"), count=FRAMES)


def check_of(folder: Path, overrides: dict | None = None):
    project = load_project(folder, read_only=True)
    return overlay_check(reconstruct_project(project, overrides, follow_camera=False)), project


def test_an_exact_reconstruction_lands_on_the_marks_and_is_drawn_green(horse):
    check, project = check_of(horse)
    assert check.reprojected.shape == check.marked.shape == (FRAMES, len(check.names), 2)
    assert np.nanmax(check.errors) < 0.01
    image = cv2.cvtColor(cv2.imread(str(project.folder / project.frames[3].file)), cv2.COLOR_BGR2RGB)
    drawn = draw_reprojection(image, check.marked[3], check.reprojected[3], check.errors[3], check.parents)
    centres = np.round(check.reprojected[3]).astype(int)
    inside = (centres[:, 0] >= 0) & (centres[:, 0] < image.shape[1]) & (centres[:, 1] >= 0) & (centres[:, 1] < image.shape[0])
    on_joints = drawn[centres[inside, 1], centres[inside, 0]]
    assert inside.sum() >= len(check.names) - 2
    assert (on_joints == error_colours(np.zeros(1))[0]).all(axis=1).mean() > 0.9  # a joint drawn over another may hide it


def test_a_mark_the_reconstruction_misses_is_red_and_its_frame_listed_first(horse, tmp_path):
    project = load_project(horse, read_only=True)
    markup = project.markup_view()
    joint = markup.skeleton.names.index(markup.skeleton.names[-1])
    markup.points[5, joint] += (25.0, 0.0)  # smoothing pulls the reconstruction back towards its neighbours
    from tui_mocap.workflows import take_snapshot

    outcome = reconstruct_project(take_snapshot(project, markup), {"smoothing": 3}, follow_camera=False)
    check = overlay_check(outcome)
    assert check.errors[5, joint] > BAD_PIXELS
    assert (error_colours(check.errors[5, joint:joint + 1]) == (255, 0, 0)).all()
    worst = check.worst()
    assert worst[0]["row"] == 5 and worst[0]["frame"] == project.indices[5] and worst[0]["worst_joint"] == check.names[joint]


def test_a_suggestion_the_reconstruction_left_out_is_no_error_of_it(horse):
    """A tracked or pre-labelled point not yet accepted is not used: a bad one neither
    shows as an error nor puts its frame among the worst."""
    from tui_mocap.annotation.markup import PointSource
    from tui_mocap.workflows import take_snapshot

    project = load_project(horse, read_only=True)
    markup = project.markup_view()
    joint = len(markup.skeleton.names) - 1
    markup.points[5, joint] += (40.0, 0.0)
    markup.source[5, joint] = PointSource.SUGGESTED
    check = overlay_check(reconstruct_project(take_snapshot(project, markup), None, follow_camera=False))
    assert np.isnan(check.errors[5, joint])
    assert all(entry["max_error_pixels"] < 1.0 for entry in check.worst())


def test_a_steadied_reconstruction_is_drawn_back_in_the_filmed_frames(clip, video, tmp_path):  # noqa: F811
    """The stabiliser's transforms are undone: the joints land on the marks in each hand-held frame."""
    rows = np.arange(0, 24, 3)
    folder = tmp_path / "clip.mocap"
    video_project(folder, video, clip, rows)
    project = load_project(folder, read_only=True)
    outcome = reconstruct_project(project)
    assert outcome.steady.applied and outcome.steady.transforms is not None
    check = overlay_check(outcome)
    steadied_error = np.linalg.norm(outcome.steady.points - check.marked, axis=-1)
    assert np.nanmedian(steadied_error) > 2.0  # the camera moved: without undoing it the joints would miss
    assert np.nanmax(check.errors) < 0.05


def test_the_picture_puts_the_turned_view_beside_the_frame(horse):
    check, project = check_of(horse)
    image = np.zeros((108, 192, 3), np.uint8)
    picture = OverlayPictures(check).picture(0, image)
    assert picture.shape == (108, 192 + 108, 3)
    panel = picture[:, 192:]
    assert (panel != panel[0, 0]).any(axis=-1).sum() > 100  # the pose is drawn on the panel


@pytest.mark.parametrize("suffix", [".mp4", ".gif", ".png"])
def test_render_overlay_writes_each_kind_of_file(horse, tmp_path, capsys, suffix):
    out = tmp_path / f"check{suffix}"
    assert main(["render", str(horse), "-o", str(out), "--overlay"]) == 0
    assert f"{FRAMES} frames with the reconstruction drawn over them" in capsys.readouterr().out
    if suffix == ".mp4":
        reader = cv2.VideoCapture(str(out))
        count = int(reader.get(cv2.CAP_PROP_FRAME_COUNT))
        ok, first = reader.read()
        reader.release()
        assert ok and count == FRAMES and first.shape == (108, 300, 3)
    elif suffix == ".gif":
        with Image.open(out) as gif:
            assert gif.n_frames == FRAMES and gif.size == (300, 108)
    else:
        with Image.open(out) as sheet:  # 8 frames: 3 columns by 3 rows of 480-pixel tiles
            assert sheet.size == (3 * 480, 3 * round(108 * 480 / 300))
    assert not list(tmp_path.glob("*.part*"))


def test_render_overlay_takes_a_frame_range_and_refuses_what_it_cannot_draw(horse, tmp_path, capsys):
    assert main(["render", str(horse), "-o", str(tmp_path / "two.gif"), "--overlay", "--frames", "2:4"]) == 0
    with Image.open(tmp_path / "two.gif") as gif:
        assert gif.n_frames == 2
    assert main(["render", str(horse), "-o", str(tmp_path / "x.bmp"), "--overlay"]) == 2
    assert main(["render", str(tmp_path / "nothing"), "-o", str(tmp_path / "x.png"), "--overlay"]) == 2
    error = capsys.readouterr().err
    assert "use .png, .gif or .mp4" in error and "give a project folder" in error


def test_convert_report_lists_the_worst_reprojected_frames(horse, tmp_path, capsys):
    report = tmp_path / "report.json"
    assert main(["convert", str(horse), "-o", str(tmp_path / "out.bvh"), "--report", str(report), "--smoothing", "3"]) == 0
    entries = json.loads(report.read_text())["worst_reprojection_frames"]
    assert len(entries) == 5 and entries == sorted(entries, key=lambda e: -e["mean_error_pixels"])
    assert set(entries[0]) == {"frame", "row", "mean_error_pixels", "max_error_pixels", "worst_joint"}
    assert "worst reprojection: frame" in capsys.readouterr().out


def test_the_overlay_key_opens_this_frame_and_steps_with_the_mark_up(horse, tmp_path):
    asyncio.run(_overlay_key(horse))


async def _overlay_key(folder: Path) -> None:
    app = MarkupApp(MarkupSession.open(folder, read_only=True))
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("full_stop")
        assert app.session.frame == 1
        await pilot.press(OVERLAY_KEY)
        for _ in range(100):  # the reconstruction runs in a thread
            await pilot.pause(0.05)
            if isinstance(app.screen, OverlayScreen):
                break
        overlay = app.screen
        assert isinstance(overlay, OverlayScreen) and overlay.row == 1
        await pilot.pause()
        assert overlay.query_one("HalfBlockPicture").size_shown[0] > 0
        await pilot.press("full_stop", "full_stop")
        assert overlay.row == 3
        await pilot.press("escape")
        await pilot.pause()
        assert not isinstance(app.screen, OverlayScreen) and app.session.frame == 3
