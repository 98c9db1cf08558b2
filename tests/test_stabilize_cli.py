"""Stabilisation where users reach it: the CLI, the CSV row-to-frame rule, the project cache."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from tui_mocap import load
from tui_mocap.annotation.markup import Visibility, empty_markup
from tui_mocap.annotation.skeleton_json import write_skeleton
from tui_mocap.cli import main
from tui_mocap.errors import LabelsFileError
from tui_mocap.formats.dlc_csv import format_dlc_csv, frame_number, parse_dlc_csv, row_frame_numbers
from tui_mocap.project import load_project, new_project
from tui_mocap.stabilize import project_link
from tui_mocap.stabilize.project_link import CACHE_FILE, project_camera_motion, set_stabilize_choice, stabilize_choice
from tui_mocap.synthetic import trotting_horse
from tui_mocap.synthetic.handheld import handheld_clip
from tui_mocap.video.source import open_source

FRAMES = 40
ROWS = np.arange(0, FRAMES, 4)


@pytest.fixture(scope="module")
def clip():
    return handheld_clip(trotting_horse(frames=FRAMES), size=(320, 180), seed=2)


def write_clip(path: Path, frames) -> Path:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 30.0, (frames[0].shape[1], frames[0].shape[0]))
    for frame in frames:
        writer.write(frame)
    writer.release()
    return path


@pytest.fixture(scope="module")
def video(clip, tmp_path_factory) -> Path:
    return write_clip(tmp_path_factory.mktemp("clip") / "clip.avi", clip.frames)


def write_labels(path: Path, clip, rows=ROWS, names=None) -> Path:
    names = names or [f"labeled-data/clip/img{row:04d}.png" for row in rows]
    points = clip.points[rows]
    path.write_text(format_dlc_csv(clip.definition.names, points, np.ones(points.shape[:2]), names))
    return path


def root_travel(bvh: Path) -> np.ndarray:
    motion = load(bvh)
    x = motion.values[:, 0]
    return x - x[0]


def test_the_row_index_names_the_video_frame():
    assert [frame_number(t) for t in ("0", "120", "img0123.png", "a/b/img7.jpg", "m4s1\\img0042.png", "frame.png", "")] == \
        [0, 120, 123, 7, 42, None, None]
    text = "scorer,s,s\nbodyparts,a,a\ncoords,x,y\nimg0003.png,1,2\nimg0001.png,1,2\n"
    with pytest.raises(LabelsFileError, match="increasing frame order") as caught:
        row_frame_numbers(parse_dlc_csv(text, "l.csv"), "l.csv")
    assert caught.value.line == 5
    with pytest.raises(LabelsFileError, match="names no video frame"):
        row_frame_numbers(parse_dlc_csv("scorer,s,s\nbodyparts,a,a\ncoords,x,y\nnose.png,1,2\n", "l.csv"), "l.csv")


def test_convert_labels_takes_the_camera_out(clip, video, tmp_path, capsys):
    labels = write_labels(tmp_path / "labels.csv", clip)
    skeleton = tmp_path / "horse.json"
    write_skeleton(clip.definition, skeleton)
    common = ["convert", str(labels), "--skeleton", str(skeleton), "--fps", "7.5"]
    assert main([*common, "--video", str(video), "--stabilize", "-o", str(tmp_path / "steady.bvh")]) == 0
    assert "camera motion taken out over frames 0-36 of clip.avi" in capsys.readouterr().err
    assert main([*common, "-o", str(tmp_path / "filmed.bvh")]) == 0
    static = clip.static_points[ROWS, 0, 0] - clip.static_points[0, 0, 0]
    assert np.abs(root_travel(tmp_path / "steady.bvh") - static).max() < 1.0
    assert np.abs(root_travel(tmp_path / "filmed.bvh") - static).max() > 20.0  # the pan kept the horse in place


def test_a_video_shorter_than_the_labels_is_refused(clip, video, tmp_path, capsys):
    labels = write_labels(tmp_path / "labels.csv", clip, rows=np.array([0, 4, 8]),
                          names=["img0000.png", "img0004.png", "img0099.png"])
    skeleton = tmp_path / "horse.json"
    write_skeleton(clip.definition, skeleton)
    code = main(["convert", str(labels), "--skeleton", str(skeleton), "--video", str(video), "--stabilize", "-o", str(tmp_path / "o.bvh")])
    assert code == 1
    assert f"{labels}:6:1: error: the row is frame 99 (0-based) but {video} has 40 frames (0-39)" in capsys.readouterr().err


def test_stabilize_without_video_is_a_usage_error(clip, tmp_path, capsys):
    labels = write_labels(tmp_path / "labels.csv", clip)
    assert main(["convert", str(labels), "--skeleton", "s.json", "--stabilize", "-o", str(tmp_path / "o.bvh")]) == 2
    assert "needs --video" in capsys.readouterr().err


def test_stabilize_writes_one_row_per_frame(video, tmp_path, capsys):
    out = tmp_path / "camera.csv"
    assert main(["stabilize", str(video), "-o", str(out), "--end", "12"]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "frame,a,b,tx,ty,inliers,residual,status,shot"
    assert len(lines) == 13 and lines[1].endswith(",reference,0") and lines[12].startswith("11,")
    assert "12 frames (Frame 1-12; CSV frame 0-11), similarity" in capsys.readouterr().out


def test_stabilize_refuses_a_featureless_background(tmp_path, capsys):
    plain = handheld_clip(trotting_horse(frames=6), size=(160, 90), background="plain")
    video = write_clip(tmp_path / "plain.avi", plain.frames)
    labels = write_labels(tmp_path / "labels.csv", plain, rows=np.arange(6))
    assert main(["stabilize", str(video), "-o", str(tmp_path / "c.csv"), "--labels", str(labels)]) == 1
    assert f"{video}: error: the background has too few features" in capsys.readouterr().err


def make_project(folder: Path, video: Path, clip, rows=ROWS):
    with open_source(video) as source:
        project = new_project(folder, source.info)
        for row in rows:
            project.add(int(row), source.read(int(row)))
    project.save()
    markup = empty_markup(clip.definition, len(rows))
    markup.points[:] = clip.points[rows]
    markup.visibility[:] = Visibility.VISIBLE
    project.store_markup(markup)
    project.save()
    return load_project(folder)


def test_the_project_cache_is_reused_and_recomputed_when_frames_change(clip, video, tmp_path, monkeypatch):
    project = make_project(tmp_path / "clip.mocap", video, clip)
    calls = []
    real = project_link_source()

    def counting(*args, **kwargs):
        calls.append(args[1:3])
        return real(*args, **kwargs)

    monkeypatch.setattr("tui_mocap.stabilize.source_motion.source_camera_motion", counting)
    first = project_camera_motion(project)
    assert (project.folder / CACHE_FILE).exists() and calls == [(0, 37)]
    again = project_camera_motion(load_project(project.folder))
    assert calls == [(0, 37)]  # from the cache
    np.testing.assert_array_equal(first.transforms, again.transforms)
    project.remove([36])
    project_camera_motion(project)
    assert calls == [(0, 37), (0, 33)]  # frames changed: computed again over the new range


def project_link_source():
    from tui_mocap.stabilize import source_motion

    return source_motion.source_camera_motion


def test_the_setting_is_kept_in_the_project(clip, video, tmp_path):
    project = make_project(tmp_path / "clip.mocap", video, clip)
    assert stabilize_choice(project) is None
    set_stabilize_choice(project, False)
    project.save()
    assert stabilize_choice(load_project(project.folder)) is False
    assert load_project(project.folder).markup is not None  # the mark-up stays


def test_convert_project_stabilizes_by_default_and_not_when_asked(clip, video, tmp_path, capsys):
    project = make_project(tmp_path / "clip.mocap", video, clip)
    static = clip.static_points[ROWS, 0, 0] - clip.static_points[0, 0, 0]
    assert main(["convert", str(project.folder), "-o", str(tmp_path / "steady.bvh")]) == 0
    assert "camera motion taken out over frames 1-37" in capsys.readouterr().err
    assert np.abs(root_travel(tmp_path / "steady.bvh") - static).max() < 1.0
    assert main(["convert", str(project.folder), "--no-stabilize", "-o", str(tmp_path / "filmed.bvh")]) == 0
    assert np.abs(root_travel(tmp_path / "filmed.bvh") - static).max() > 20.0


def test_automatic_says_why_it_is_off_and_explicit_on_refuses(clip, tmp_path, capsys):
    plain = handheld_clip(trotting_horse(frames=FRAMES), size=(320, 180), background="plain", seed=2)
    video = write_clip(tmp_path / "plain.avi", plain.frames)
    project = make_project(tmp_path / "plain.mocap", video, plain)
    assert main(["convert", str(project.folder), "-o", str(tmp_path / "a.bvh")]) == 0
    assert "camera motion not taken out: the background has too few features" in capsys.readouterr().err
    assert main(["convert", str(project.folder), "--stabilize", "-o", str(tmp_path / "b.bvh")]) == 1
    assert "cannot take the camera's motion out: the background has too few features" in capsys.readouterr().err
    assert project_link.stabilize_choice(project) is None


def test_stabilize_keeps_the_labelled_subject_out_and_writes_homographies(clip, video, tmp_path, capsys):
    labels = write_labels(tmp_path / "labels.csv", clip)
    out = tmp_path / "camera.csv"
    assert main(["stabilize", str(video), "-o", str(out), "--labels", str(labels), "--model", "homography",
                 "--exclude", "0,0,20,20"]) == 0
    lines = out.read_text().splitlines()
    assert lines[0].startswith("frame,h11,h12,h13,h21,h22,h23,h31,h32,h33,inliers")
    last = np.array([float(v) for v in lines[-1].split(",")[1:10]]).reshape(3, 3)
    corners = np.array([[0.0, 0.0], [320.0, 180.0]])
    from tui_mocap.stabilize import apply_homography

    assert np.abs(apply_homography(last, corners) - apply_homography(clip.truth[-1], corners)).max() < 1.0
    assert main(["stabilize", str(video), "-o", str(out), "--model", "rotation"]) == 2
    assert "needs --fov" in capsys.readouterr().err


def test_painted_out_rectangles_reach_the_mask_and_the_cache_key(clip, video, tmp_path):
    from tui_mocap.stabilize.camera_motion import TrackingSettings
    from tui_mocap.stabilize.project_link import cache_key, project_subject

    project = make_project(tmp_path / "clip.mocap", video, clip)
    before = cache_key(project, TrackingSettings(), True)
    project.stabilization = replace(project.stabilization, exclude=((10.0, 20.0, 30.0, 40.0),))
    assert project_subject(project).rectangles == ((10.0, 20.0, 30.0, 40.0),)
    assert cache_key(project, TrackingSettings(), True) != before


def test_a_newer_estimator_does_not_reuse_an_older_estimators_cached_motion(clip, video, tmp_path, monkeypatch):
    from tui_mocap.stabilize import project_link
    from tui_mocap.stabilize.camera_motion import TrackingSettings

    project = make_project(tmp_path / "clip.mocap", video, clip)
    before = project_link.cache_key(project, TrackingSettings(), True)
    monkeypatch.setattr(project_link, "ESTIMATOR_VERSION", project_link.ESTIMATOR_VERSION + 1)
    assert project_link.cache_key(project, TrackingSettings(), True) != before


def test_a_pinhole_camera_follows_the_camera_with_the_rotation_model(clip, video, tmp_path):
    from tui_mocap.stabilize.project_link import (camera_motion_pending, project_subject, project_tracking_settings,
                                                  stabilized_points)

    project = make_project(tmp_path / "clip.mocap", video, clip)
    points = clip.points[ROWS]
    assert project_tracking_settings(project).model == "similarity"
    assert "(similarity)" in stabilized_points(project, points).notes[0] and not camera_motion_pending(project, points)
    project.settings = replace(project.settings, camera="pinhole", fov_degrees=60.0)
    chosen = project_tracking_settings(project)
    assert (chosen.model, chosen.fov_degrees) == ("rotation", 60.0)
    assert camera_motion_pending(project, points)  # the similarity in the cache does not answer for it
    steady = stabilized_points(project, points)
    assert steady.applied and "(rotation)" in steady.notes[0] and not camera_motion_pending(project, points)
    motion = project_camera_motion(project, project_subject(project))  # from the cache
    assert motion.model == "rotation"
    # Each transform is K R K^-1: a rotation once the lens is taken out.
    from tui_mocap.stabilize.camera_motion import intrinsics

    lens = intrinsics(*motion.size, 60.0)
    turns = np.linalg.inv(lens) @ motion.transforms @ lens
    turns /= np.cbrt(np.linalg.det(turns))[:, None, None]
    np.testing.assert_allclose(turns @ turns.transpose(0, 2, 1), np.tile(np.eye(3), (len(turns), 1, 1)), atol=1e-6)
