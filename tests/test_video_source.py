import random
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import corpus_file
from videos import digest, sequential_digests, synthetic_frame, write_video

from tui_mocap.project import new_project
from tui_mocap.video.extract import grab_into
from tui_mocap.video.source import ImageFolderSource, SourceError, VideoFileSource, open_source


@pytest.mark.parametrize(("fourcc", "suffix"), [("mp4v", ".mp4"), ("MJPG", ".avi")])
def test_random_access_equals_sequential_decoding(tmp_path: Path, fourcc: str, suffix: str) -> None:
    path = write_video(tmp_path / f"clip{suffix}", count=45, fourcc=fourcc)
    reference = sequential_digests(path)
    with open_source(path) as source:
        assert source.info.frame_count == 45 == len(reference)
        order = list(range(45))
        random.Random(1).shuffle(order)
        for index in order + [0, 1, 2, 44, 43, 10, 11, 30]:
            assert digest(source.read(index)) == reference[index], f"frame {index}"
        assert [digest(frame) for _, frame in source.frames(5, 12)] == reference[5:12]


def test_random_access_and_saved_frames_are_exact_on_h264_footage(tmp_path: Path) -> None:
    path = corpus_file("video/muybridge_race_horse_gallop.mp4")
    capture = cv2.VideoCapture(str(path))
    fourcc = int(capture.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little").decode().lower()
    capture.release()
    if fourcc not in ("h264", "avc1"):
        pytest.skip(f"corpus video is {fourcc}, not H.264")
    reference = sequential_digests(path)
    with open_source(path) as source:
        assert source.info.frame_count == len(reference) == 540
        for index in random.Random(3).sample(range(len(reference)), 12) + [539, 0, 1, 100, 101, 99]:
            assert digest(source.read(index)) == reference[index], f"frame {index}"
        # Both ways frames reach a project: a range (sequential) and a single grab (seek).
        project = new_project(tmp_path / "horse.mocap", source.info)
        grab_into(project, source, [7, 60, 120])
        project.add(401, source.read(401))
        for frame in project.frames:
            assert digest(cv2.imread(str(project.folder / frame.file))) == reference[frame.index], frame.file


def test_video_info(tmp_path: Path) -> None:
    path = write_video(tmp_path / "clip.avi", count=12, fps=12.5)
    with open_source(path) as source:
        info = source.info
    assert (info.kind, info.width, info.height, info.frame_count, info.fps, info.codec) == ("video", 96, 64, 12, 12.5, "MJPG")
    assert info.time_of(5) == pytest.approx(0.4)
    assert source.warnings == []


def test_truncated_video_loads_what_decodes_and_says_where_it_stopped(tmp_path: Path) -> None:
    whole = write_video(tmp_path / "whole.avi", count=30)
    cut = tmp_path / "cut.avi"
    data = whole.read_bytes()
    cut.write_bytes(data[: len(data) * 6 // 10])
    decodable = len(sequential_digests(cut))
    assert 0 < decodable < 30
    with open_source(cut) as source:
        assert source.info.frame_count == decodable
        assert f"after frame {decodable} of the 30" in source.warnings[0]
        assert source.info.codec == "MJPG"
        source.read(decodable - 1)
        with pytest.raises(IndexError):
            source.read(decodable)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: d / "missing.mp4", "no such file"),
        (lambda d: _write(d / "notes.mp4", b"this is not a video"), "not a video"),
        (lambda d: _empty_video(d / "empty.avi"), "no frames"),
        (lambda d: _write(d / "zero.mp4", b""), "the file is empty (0 bytes)"),
        (lambda d: _write(d / "picture.png", b"x"), "not a video"),
    ],
)
def test_bad_input_is_a_located_error(tmp_path: Path, make, message: str) -> None:
    path = make(tmp_path)
    with pytest.raises(SourceError) as caught:
        open_source(path)
    assert message in str(caught.value)
    assert str(caught.value).startswith(f"{path}: error: ")


def _write(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def _empty_video(path: Path) -> Path:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (32, 32))
    writer.release()
    return path


def test_image_folder_natural_order_and_unreadable_images_skipped(tmp_path: Path) -> None:
    folder = tmp_path / "shots"
    folder.mkdir()
    for number in (10, 2, 1):
        cv2.imwrite(str(folder / f"img{number}.png"), synthetic_frame(number))
    good = (folder / "img3.png")
    cv2.imwrite(str(good), synthetic_frame(3))
    good_bytes = good.read_bytes()
    (folder / "img4.png").write_bytes(good_bytes[: len(good_bytes) // 2])  # truncated
    (folder / "img5.jpg").write_bytes(b"not a jpeg")
    (folder / "notes.txt").write_text("ignored: not an image suffix")
    with open_source(folder) as source:
        assert isinstance(source, ImageFolderSource)
        names = [source.frame_name(i) for i in range(source.info.frame_count)]
        assert names == ["img1.png", "img2.png", "img3.png", "img10.png"]
        assert sorted(source.warnings) == ["img4.png: not a readable image, skipped", "img5.jpg: not a readable image, skipped"]
        assert np.array_equal(source.read(3), synthetic_frame(10))
        assert (source.info.width, source.info.height, source.info.kind) == (96, 64, "images")


def test_image_folder_without_images(tmp_path: Path) -> None:
    with pytest.raises(SourceError, match="no readable images"):
        open_source(tmp_path)


def test_corpus_image_folder() -> None:
    folder = corpus_file("video/dlc_openfield_labeled_m4s1")
    with open_source(folder) as source:
        assert source.info.frame_count >= 1
        assert source.read(0).shape[:2] == (source.info.height, source.info.width)


def test_sequential_read_after_seek_is_still_exact(tmp_path: Path) -> None:
    path = write_video(tmp_path / "clip.mp4", count=30, fourcc="mp4v")
    reference = sequential_digests(path)
    with VideoFileSource(path) as source:
        source.read(25)
        assert [digest(f) for _, f in source.frames(3, 8)] == reference[3:8]


@pytest.mark.parametrize(("fourcc", "suffix"), [("mp4v", ".mp4"), ("MJPG", ".avi")])
def test_a_video_of_one_frame_opens_and_reads_again(tmp_path: Path, fourcc: str, suffix: str) -> None:
    # OpenCV cannot seek back to the start of a one-frame file: reading it twice must still work.
    path = write_video(tmp_path / f"still{suffix}", count=1, fourcc=fourcc)
    reference = sequential_digests(path)
    with open_source(path) as source:
        assert source.info.frame_count == 1
        assert source.info.codec.lower() in (fourcc.lower(), "fmp4")
        assert digest(source.read(0)) == digest(source.read(0)) == reference[0]
        assert [digest(f) for _, f in source.frames()] == reference


def test_opencv_prints_nothing_over_the_terminal(tmp_path: Path, capfd) -> None:
    # OpenCV's own log lines would land on top of the capture screen; our messages say it.
    folder = tmp_path / "shots"
    folder.mkdir()
    cv2.imwrite(str(folder / "img1.png"), synthetic_frame(1))
    (folder / "img2.png").write_bytes(b"\x89PNG\r\n\x1a\n broken")
    with open_source(folder) as source:
        assert source.info.frame_count == 1
    assert cv2.imread(str(tmp_path / "missing.png")) is None
    assert capfd.readouterr().err == ""
