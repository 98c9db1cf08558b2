import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from videos import digest, sequential_digests, write_video

from tui_mocap.cli import main
from tui_mocap.project import ProjectError, default_project_folder, load_project, new_project, open_or_create
from tui_mocap.video.extract import RangeRequest, choose_frames, grab_into
from tui_mocap.video.halfblock import fit_cells, key_colours, to_cells
from tui_mocap.video.selection import kmeans_pick, thumbnail
from tui_mocap.video.source import open_source


def test_half_blocks_put_top_pixel_in_foreground_and_bottom_in_background() -> None:
    image = np.zeros((4, 2, 3), np.uint8)
    image[0:2] = (0, 0, 255)  # red on the top half (BGR)
    image[2:4] = (255, 0, 0)  # blue below
    cells = to_cells(image, 2, 1)
    assert (cells.rows, cells.cols) == (1, 2)
    assert key_colours(int(cells.keys[0, 0])) == ((255, 0, 0), (0, 0, 255))
    assert cells.runs(0) == [(int(cells.keys[0, 0]), 2)]


def test_half_block_size_fits_and_keeps_aspect() -> None:
    for width, height, cols, rows in [(960, 540, 160, 50), (640, 480, 80, 40), (100, 1000, 250, 70)]:
        fit_cols, fit_rows = fit_cells(width, height, cols, rows)
        assert fit_cols <= cols and fit_rows <= rows
        assert fit_cols / (2 * fit_rows) == pytest.approx(width / height, rel=0.1)


def test_kmeans_picks_one_frame_from_each_distinct_scene() -> None:
    scenes = [np.full((36, 64, 3), value, np.uint8) for value in (10, 120, 240)]
    indices, pictures = [], []
    for index in range(30):
        frame = scenes[index // 10].copy()
        frame[0, index % 64] = 200  # a little noise inside each scene
        indices.append(index)
        pictures.append(thumbnail(frame))
    picked = kmeans_pick(indices, np.array(pictures), 3)
    assert sorted(i // 10 for i in picked) == [0, 1, 2]
    assert picked == sorted(picked)


def test_project_round_trip_keeps_unknown_keys_and_source_order(tmp_path: Path) -> None:
    video = write_video(tmp_path / "clip.avi", count=20)
    with open_source(video) as source:
        project = new_project(tmp_path / "clip.mocap", source.info)
        for index in (9, 2, 5):
            assert project.add(index, source.read(index))
        assert not project.add(5, source.read(5))
    project.mark_in, project.mark_out = 2, 9
    project.save()
    data = json.loads((project.folder / "project.json").read_text())
    assert data["version"] == 2 and [f["index"] for f in data["frames"]] == [2, 5, 9]
    assert data["frames"][1] == {"index": 5, "time": 0.5, "file": "frames/frame_000005.png"}
    data["plugin"] = {"skeleton": "horse", "joints": {"5": [[1, 2]]}}
    data["frames"][0]["note"] = "kept"
    (project.folder / "project.json").write_text(json.dumps(data))
    again = load_project(project.folder)
    again.save()
    saved = json.loads((project.folder / "project.json").read_text())
    assert saved["plugin"] == data["plugin"] and saved["frames"][0]["note"] == "kept"
    assert (again.mark_in, again.mark_out, again.indices) == (2, 9, [2, 5, 9])
    assert not list(project.folder.rglob("*.tmp"))


def test_removal_keeps_the_images_and_undo_restores_them(tmp_path: Path) -> None:
    video = write_video(tmp_path / "clip.avi", count=10)
    with open_source(video) as source:
        project = new_project(tmp_path / "p.mocap", source.info)
        for index in (1, 4, 7):
            project.add(index, source.read(index))
    project.remove([4])
    assert project.indices == [1, 7]
    assert (project.folder / "removed/frame_000004.png").exists()
    project.remove([1, 7])
    project.save()
    reloaded = load_project(project.folder)
    assert reloaded.indices == [] and len(reloaded.removed) == 2
    reloaded.undo_remove()
    assert reloaded.indices == [1, 7]
    reloaded.undo_remove()
    assert reloaded.indices == [1, 4, 7]
    assert sorted(p.name for p in (project.folder / "frames").iterdir()) == [
        "frame_000001.png", "frame_000004.png", "frame_000007.png"]
    assert reloaded.undo_remove() == []


def test_malformed_project_json_is_located(tmp_path: Path) -> None:
    folder = tmp_path / "bad.mocap"
    folder.mkdir()
    (folder / "project.json").write_text('{\n  "format": "tui-mocap project",\n  "version": 1,,\n}')
    with pytest.raises(ProjectError) as caught:
        load_project(folder)
    assert str(caught.value).startswith(f"{folder / 'project.json'}:3:")


def test_project_of_another_source_is_refused(tmp_path: Path) -> None:
    one = write_video(tmp_path / "one.avi", count=5)
    two = write_video(tmp_path / "two.avi", count=5)
    with open_source(one) as source:
        new_project(tmp_path / "p.mocap", source.info).save()
    with open_source(two) as source, pytest.raises(ProjectError, match="made from"):
        open_or_create(tmp_path / "p.mocap", source.info)


def test_default_project_folder_is_named_after_the_source_even_for_dot(tmp_path: Path, monkeypatch) -> None:
    shots = tmp_path / "shots"
    shots.mkdir()
    monkeypatch.chdir(shots)
    assert default_project_folder(Path(".")) == shots / "shots.mocap"
    assert default_project_folder(Path("..")) == shots / f"{tmp_path.name}.mocap"
    assert default_project_folder(Path("../shots/")) == shots / "shots.mocap"
    (tmp_path / "day.2").mkdir()
    assert default_project_folder(tmp_path / "day.2") == shots / "day.2.mocap"


@pytest.mark.parametrize(("fourcc", "suffix"), [("mp4v", ".mp4"), ("MJPG", ".avi")])
def test_extract_saves_frame_n_as_the_nth_decoded_frame(tmp_path: Path, fourcc: str, suffix: str, capsys) -> None:
    video = write_video(tmp_path / f"clip{suffix}", count=40, fourcc=fourcc)
    out = tmp_path / "clip.mocap"
    assert main(["extract", str(video), "-o", str(out), "--start", "5", "--end", "31", "--step", "7"]) == 0
    reference = sequential_digests(video)
    data = json.loads((out / "project.json").read_text())
    assert [f["index"] for f in data["frames"]] == [5, 12, 19, 26]
    for entry in data["frames"]:
        saved = cv2.imread(str(out / entry["file"]))
        assert digest(saved) == reference[entry["index"]]
    captured = capsys.readouterr()
    assert "4/4 frames" in captured.err
    assert "added 4 frames" in captured.out


def test_extract_count_methods_and_merging(tmp_path: Path) -> None:
    video = write_video(tmp_path / "clip.avi", count=30)
    out = tmp_path / "clip.mocap"
    assert main(["extract", str(video), "-o", str(out), "--count", "4"]) == 0
    assert load_project(out).indices == [0, 10, 19, 29]
    assert main(["extract", str(video), "-o", str(out), "--count", "5", "--method", "kmeans"]) == 0
    indices = load_project(out).indices
    assert len(indices) > 4 and indices == sorted(set(indices))


def test_choose_frames_kmeans_returns_requested_count(tmp_path: Path) -> None:
    video = write_video(tmp_path / "clip.avi", count=30)
    with open_source(video) as source:
        picked = choose_frames(source, RangeRequest(0, 30, "kmeans", 6))
        assert len(picked) == 6 and picked == sorted(picked)
        project = new_project(tmp_path / "p.mocap", source.info)
        assert grab_into(project, source, picked) == picked


@pytest.mark.parametrize(
    ("arguments", "code", "message"),
    [
        (["--step", "0"], 2, "must be at least 1"),
        (["--step", "2", "--count", "3"], 2, "not allowed with"),
        (["--method", "kmeans"], 2, "give --count N too"),
        (["--start", "5", "--end", "2"], 2, "empty range: --end 2 must be greater than --start 5"),
        (["--start", "10"], 2, "--start 10 is past the end: the source has 10 frames (--start counts from 0: 0-9)"),
        (["--start", "3", "--end", "3"], 2, "empty range"),
    ],
)
def test_extract_usage_errors(tmp_path: Path, capsys, arguments, code, message) -> None:
    video = write_video(tmp_path / "clip.avi", count=10)
    try:
        result = main(["extract", str(video), "-o", str(tmp_path / "x.mocap"), *arguments])
    except SystemExit as exit_:  # argparse's own checks exit directly
        result = exit_.code
    assert result == code
    assert message in capsys.readouterr().err


def test_extract_bad_input_exit_1(tmp_path: Path, capsys) -> None:
    (tmp_path / "fake.mp4").write_text("hello")
    assert main(["extract", str(tmp_path / "fake.mp4"), "-o", str(tmp_path / "x.mocap")]) == 1
    assert capsys.readouterr().err.startswith(f"{tmp_path / 'fake.mp4'}: error: not a video")
    assert not (tmp_path / "x.mocap").exists()


def test_fetcher_serves_the_newest_request_and_caches() -> None:
    import threading

    from tui_mocap.video.fetcher import PictureFetcher, PictureRequest

    delivered, loads, gate = [], [], threading.Event()

    def load(key):
        def read():
            loads.append(key)
            if key == "slow":
                gate.wait(2)
            return np.full((8, 8, 3), 100, np.uint8)
        return read

    fetcher = PictureFetcher(lambda request, cells, error: delivered.append((request.key, cells is not None, error)))
    try:
        fetcher.request(PictureRequest("slow", load("slow"), 4, 2))
        while not loads:
            pass
        for key in ("skipped", "also skipped", "newest"):
            fetcher.request(PictureRequest(key, load(key), 4, 2))
        gate.set()
        assert fetcher.wait_idle(2)
        assert [key for key, _, _ in delivered] == ["slow", "newest"]
        fetcher.request(PictureRequest("newest", load("newest"), 4, 2))
        assert fetcher.wait_idle(2)
        assert loads == ["slow", "newest"]  # the second time came from the cache

        def broken():
            raise OSError("frame 9 does not decode")

        fetcher.request(PictureRequest("broken", broken, 4, 2))
        assert fetcher.wait_idle(2)
        assert delivered[-1] == ("broken", False, "frame 9 does not decode")
    finally:
        fetcher.close()


@pytest.mark.parametrize(
    ("version", "message"),
    [("3", "$.version: project version 3 is newer than this tui-mocap reads (2)"),
     ('"1"', '$.version: expected a whole number, found a string "1"'),
     ("null", "$.version: expected a whole number, found null")],
)
def test_project_version_problems_are_told_apart(tmp_path: Path, version: str, message: str) -> None:
    folder = tmp_path / "p.mocap"
    folder.mkdir()
    (folder / "project.json").write_text(f'{{"format": "tui-mocap project", "version": {version}}}')
    with pytest.raises(ProjectError) as caught:
        load_project(folder)
    assert message in str(caught.value)


def test_a_changed_source_is_noticed(tmp_path: Path, capsys) -> None:
    from tui_mocap.project import source_changes

    folder = tmp_path / "shots"
    folder.mkdir()
    for number in (1, 2, 3):
        cv2.imwrite(str(folder / f"img{number}.png"), np.full((8, 8, 3), number * 40, np.uint8))
    out = tmp_path / "shots.mocap"
    assert main(["extract", str(folder), "-o", str(out)]) == 0
    with open_source(folder) as source:
        assert source_changes(load_project(out), source) == []
    # An image that did not read before reads now: every later image moves up one index.
    cv2.imwrite(str(folder / "img0.png"), np.zeros((8, 8, 3), np.uint8))
    with open_source(folder) as source:
        changes = source_changes(load_project(out), source)
    assert changes == ["the folder's images changed since frames were grabbed: Frame 1/4 was img1.png and is now img0.png "
                       "(3 grabbed frames differ); grab again into a new project"]
    capsys.readouterr()
    assert main(["extract", str(folder), "-o", str(out), "--count", "1"]) == 0
    assert "warning: the folder's images changed" in capsys.readouterr().err
    # A video replaced by another of the same name.
    video = write_video(tmp_path / "clip.avi", count=12)
    with open_source(video) as source:
        project = new_project(tmp_path / "clip.mocap", source.info)
    write_video(video, count=9)
    with open_source(video) as source:
        assert source_changes(project, source) == [
            "the video differs from the one frames were grabbed from (12 frames 96x64 then, 9 frames 96x64 now)"]
