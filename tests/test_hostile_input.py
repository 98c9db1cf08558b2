"""Hostile input: every reader and loader refuses it with a located error, never a traceback or a hang.

One test per way a file was found to break a reader (see docs/formats.md, "Hostile input").
"""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import numpy as np
import pytest

from tui_mocap import Motion, load, save
from tui_mocap.annotation.skeleton_json import parse_skeleton_json, read_skeleton
from tui_mocap.bounded_input import MAX_INPUT_BYTES_VARIABLE, read_regular_file
from tui_mocap.cli import main
from tui_mocap.errors import (
    AmcError, BvaError, BvhError, HtrError, LabelsFileError, MotionFileError, SkeletonFileError, UnsupportedFormatError,
)
from tui_mocap.formats.amc import parse_amc
from tui_mocap.formats.asf import parse_asf
from tui_mocap.formats.bva import parse_bva
from tui_mocap.formats.bvh import format_bvh, parse_bvh
from tui_mocap.formats.dlc_csv import parse_dlc_csv, read_dlc_csv
from tui_mocap.formats.htr import parse_htr
from tui_mocap.render.picture_files import GIF_MAX_DELAY_MS, gif_delays
from tui_mocap.synthetic import trotting_horse
from tui_mocap.video.source import SourceError, open_source

DATA = Path(__file__).parent / "data"

BVH = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 10 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tEnd Site
\t{
\t\tOFFSET 0 3 0
\t}
}
MOTION
Frames: 2
Frame Time: 0.5
1 2 3 0 0 0
4 5 6 90 0 0
"""

ASF = """:version 1.10
:name tiny
:units
  mass 1.0
  length 1.0
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name femur
    direction 0 -1 0
    length 10
    axis 0 0 0 XYZ
    dof rx
  end
:hierarchy
  begin
    root femur
  end
"""

AMC = """:FULLY-SPECIFIED
:DEGREES
1
root 0 0 0 0 0 0
femur 10
2
root 1 0 0 0 0 0
femur 20
"""

CSV = """scorer,me,me,me,me
bodyparts,a,a,b,b
coords,x,y,x,y
img0.png,1,2,3,4
"""

SKELETON = {"joints": [{"name": "a", "parent": None}, {"name": "b", "parent": "a", "length": 1.0}]}


def refused(function, *args, error: type[MotionFileError] = MotionFileError) -> MotionFileError:
    with pytest.raises(error) as caught:
        function(*args)
    return caught.value


# ---------------------------------------------------------------- numbers


@pytest.mark.parametrize("frames", ["²", "٣", "9" * 5000, "-1", "1e3"])
def test_bvh_frame_count_takes_ascii_digits_only(frames):
    error = refused(parse_bvh, BVH.replace("Frames: 2", f"Frames: {frames}"), "x.bvh", error=BvhError)
    assert (error.line, error.column) == (12, 9) and "expected a frame count" in error.message


def test_bvh_channel_count_of_unicode_or_5000_digits_is_located():
    for count in ("⁶", "6" * 5000):
        error = refused(parse_bvh, BVH.replace("CHANNELS 6", f"CHANNELS {count}"), error=BvhError)
        assert (error.line, error.column) == (5, 11)


@pytest.mark.parametrize("text", ["1e-320", "inf", "1e308", "0", "1e5"])
def test_bvh_absurd_frame_time_is_an_error_not_infinite_fps(text):
    error = refused(parse_bvh, BVH.replace("Frame Time: 0.5", f"Frame Time: {text}"), error=BvhError)
    assert (error.line, error.column) == (13, 13) and "frame time" in error.message


def test_bvh_1e308_value_is_refused_where_it_is():
    error = refused(parse_bvh, BVH.replace("4 5 6 90", "4 5 1e308 90"), error=BvhError)
    assert (error.line, error.column) == (15, 5) and "beyond" in error.message
    error = refused(parse_bvh, BVH.replace("OFFSET 0 3 0", "OFFSET 0 1e308 0"), error=BvhError)
    assert (error.line, error.column) == (8, 12)


def test_bvh_unicode_digit_in_the_motion_is_located():
    error = refused(parse_bvh, BVH.replace("4 5 6 90", "4 ٥ 6 90"), error=BvhError)
    assert (error.line, error.column) == (15, 3)


def test_bvh_without_channels_cannot_declare_more_frames_than_lines():
    text = BVH.replace("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", "CHANNELS 0")
    text = text.split("Frames:")[0] + "Frames: 1000000000000\nFrame Time: 0.5\n\n"
    assert "declared but only" in refused(parse_bvh, text, error=BvhError).message


def test_amc_frame_number_of_2_to_the_64_is_an_error():
    skeleton = parse_asf(ASF)
    for number in (str(2**64), "²"):
        error = refused(parse_amc, AMC.replace("\n2\n", f"\n{number}\n"), skeleton, "x.amc", error=AmcError)
        assert (error.line, error.column) == (6, 1), error


def test_amc_and_asf_refuse_1e308():
    assert refused(parse_amc, AMC.replace("femur 20", "femur 1e308"), parse_asf(ASF), error=AmcError).line == 8
    assert refused(parse_asf, ASF.replace("length 10", "length 1e308")).line == 17
    assert parse_asf(ASF.replace("id 1", "id " + "7" * 5000)).bones[0].bone_id is None  # an id is optional


def test_htr_arabic_indic_digit_in_a_row_is_located():
    text = (DATA / "leg.htr").read_text()
    assert "2\t10.0\t0.0" in text
    error = refused(parse_htr, text.replace("2\t10.0\t0.0", "2\t1٠.0\t0.0"), error=HtrError)
    assert error.line == 28 and error.column > 1, error
    for field, value in (("NumFrames 2", "NumFrames ²"), ("NumSegments 3", "NumSegments " + "3" * 5000)):
        assert refused(parse_htr, text.replace(field, value), error=HtrError).message.startswith("expected a whole number")


def test_htr_frame_rate_of_1e_320_gives_no_infinite_frame_time():
    text = (DATA / "leg.htr").read_text()
    error = refused(parse_htr, text.replace("DataFrameRate 60", "DataFrameRate 1e-320"), error=HtrError)
    assert "frame rate" in error.message and error.line == 8


def test_bva_frames_and_frame_time():
    text = (DATA / "two_segments.bva").read_text()
    frames_line = next(line for line in text.splitlines() if line.startswith("Frames:"))
    assert "expected a frame count" in refused(parse_bva, text.replace(frames_line, "Frames: ²", 1), error=BvaError).message
    time_line = next(line for line in text.splitlines() if "Time:" in line)
    assert "frame time" in refused(parse_bva, text.replace(time_line, "Frame Time: 1e-320", 1), error=BvaError).message


# ---------------------------------------------------------------- SKELETON.json and CSV


def test_skeleton_json_nested_3000_deep_is_a_located_error():
    text = '{"joints": ' + "[" * 3000 + "]" * 3000 + "}"
    error = refused(parse_skeleton_json, text, "SKELETON.json", error=SkeletonFileError)
    assert (error.line, error.column) > (0, 0) and "nested" in error.message


@pytest.mark.parametrize("length", ["1" * 400, "1e308", "1e999", "NaN", "Infinity", "-1", "0"])
def test_skeleton_json_absurd_length_is_refused(length):
    text = json.dumps(SKELETON).replace("1.0", length)
    error = refused(parse_skeleton_json, text, error=SkeletonFileError)
    assert error.line == 1 and error.column > 1 and "length" in str(error) or "number" in str(error), error


def test_skeleton_json_number_of_5000_digits_is_refused():
    text = json.dumps(SKELETON)[:-1] + ', "name": ' + "7" * 5000 + "}"
    assert "digits" in refused(parse_skeleton_json, text, error=SkeletonFileError).message


@pytest.mark.parametrize("cell", ["1e308", "-1e308", "inf", "nan", "٣", "1_0"])
def test_csv_absurd_coordinate_is_refused_before_reconstruction(cell):
    error = refused(parse_dlc_csv, CSV.replace("img0.png,1,2", f"img0.png,{cell},2"), "labels.csv", error=LabelsFileError)
    assert (error.line, error.column) == (4, 10)


def test_csv_cell_of_200_kib_is_a_located_error():
    text = CSV.replace("img0.png,1,2,3,4", "img0.png,1,2,3," + '"' + "4" * 200 * 1024 + '"')
    error = refused(parse_dlc_csv, text, "labels.csv", error=LabelsFileError)
    assert (error.line, error.column) == (4, 16) and "KiB" in error.message


def test_csv_header_of_100_000_columns_over_short_rows_is_refused_not_allocated():
    pairs = 50_000
    header = "scorer" + ",me" * 2 * pairs + "\nbodyparts" + "".join(f",p{n},p{n}" for n in range(pairs)) + "\ncoords" + ",x,y" * pairs + "\n"
    error = refused(parse_dlc_csv, header + "img.png\n" * 2000, error=LabelsFileError)
    assert error.line == 3 and "far shorter" in error.message


def test_convert_of_labels_with_1e308_coordinate_exits_1(tmp_path):
    (tmp_path / "SKELETON.json").write_text(json.dumps(SKELETON))
    (tmp_path / "labels.csv").write_text(CSV.replace("3,4", "3,1e308"))
    assert main(["convert", str(tmp_path / "labels.csv"), "--skeleton", str(tmp_path / "SKELETON.json"), "-o", str(tmp_path / "out.bvh")]) == 1
    assert not (tmp_path / "out.bvh").exists()


# ---------------------------------------------------------------- special files


def finishes(function, *args, timeout: float = 20.0) -> BaseException | None:
    """Run ``function`` in a thread; the exception it raised, or fail if it is still blocked."""
    outcome: list[BaseException | None] = []

    def run() -> None:
        try:
            function(*args)
            outcome.append(None)
        except BaseException as error:  # noqa: BLE001 - handed back to the test
            outcome.append(error)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        for path in args:  # let a reader blocked on a fifo go, so nothing lingers after the test
            if isinstance(path, Path) and path.exists() and stat.S_ISFIFO(os.stat(path).st_mode):
                os.close(os.open(path, os.O_WRONLY | os.O_NONBLOCK))
        pytest.fail(f"{function.__name__} blocked on {args}")
    return outcome[0]


needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes need os.mkfifo (POSIX)")


@needs_fifo
@pytest.mark.parametrize("suffix", [".bvh", ".asf", ".amc", ".bva", ".ask", ".htr"])
def test_every_reader_refuses_a_fifo_without_blocking(tmp_path, suffix):
    fifo = tmp_path / f"take{suffix}"
    os.mkfifo(fifo)
    if suffix == ".amc":
        (tmp_path / "take.asf").write_text(ASF)
    error = finishes(load, fifo)
    assert isinstance(error, MotionFileError) and "named pipe" in error.message, error


@needs_fifo
def test_loaders_and_sources_refuse_a_fifo_without_blocking(tmp_path):
    fifo = tmp_path / "SKELETON.json"
    os.mkfifo(fifo)
    assert isinstance(finishes(read_skeleton, fifo), SkeletonFileError)
    assert isinstance(finishes(read_dlc_csv, fifo), LabelsFileError)
    video = tmp_path / "clip.mp4"
    os.mkfifo(video)
    error = finishes(open_source, video)
    assert isinstance(error, SourceError) and "named pipe" in error.message
    asf_fifo = tmp_path / "walk.asf"
    os.mkfifo(asf_fifo)
    (tmp_path / "walk.amc").write_text(AMC)
    assert isinstance(finishes(load, tmp_path / "walk.amc"), MotionFileError)  # the .asf beside it is the fifo
    error = finishes(load_with_skeleton, tmp_path / "walk.amc", asf_fifo)
    assert isinstance(error, MotionFileError) and "named pipe" in error.message


def load_with_skeleton(path: Path, skeleton: Path) -> Motion:
    return load(path, skeleton=skeleton)


@needs_fifo
def test_extract_and_annotate_refuse_a_fifo(tmp_path, capsys):
    fifo = tmp_path / "clip.mp4"
    os.mkfifo(fifo)
    assert finishes(main, ["extract", str(fifo), "-o", str(tmp_path / "p.mocap")]) is None
    assert finishes(main, ["annotate", str(fifo), "-o", str(tmp_path / "q.mocap")]) is None
    err = capsys.readouterr().err
    assert err.count(f"{fifo}: error: is a named pipe (fifo)") == 2


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero here")
def test_dev_zero_is_refused_not_read_until_memory_runs_out():
    error = refused(read_regular_file, "/dev/zero")
    assert "character device" in error.message
    assert main(["info", "/dev/zero"]) == 1  # unknown type: refused before any read
    assert "character device" in refused(read_skeleton, Path("/dev/zero")).message


def test_size_cap_is_checked_before_reading(tmp_path, monkeypatch):
    path = tmp_path / "walk.bvh"
    path.write_text(BVH)
    monkeypatch.setenv(MAX_INPUT_BYTES_VARIABLE, "100")
    error = refused(load, path, error=BvhError)
    assert "over the 100 bytes limit" in error.message and MAX_INPUT_BYTES_VARIABLE in error.message
    monkeypatch.delenv(MAX_INPUT_BYTES_VARIABLE)
    assert load(path).frame_count == 2


def test_a_folder_gets_a_clear_message(tmp_path):
    folder = tmp_path / "walk.bvh"
    folder.mkdir()
    assert "folder" in refused(load, folder, error=UnsupportedFormatError).message
    assert "folder" in refused(read_skeleton, folder).message
    assert "folder" in refused(read_dlc_csv, folder).message


# ---------------------------------------------------------------- never written back


def test_info_never_prints_infinite_fps(tmp_path, capsys):
    path = tmp_path / "tiny.bvh"
    path.write_text(BVH.replace("Frame Time: 0.5", "Frame Time: 1e-320"))
    assert main(["info", "--json", str(path)]) == 1
    out, err = capsys.readouterr()
    assert "Infinity" not in out and err.startswith(f"{path}:13:13: error: expected a positive frame time")
    assert main(["play", str(path)]) == 1  # refused before the player starts
    assert capsys.readouterr().err.startswith(f"{path}:13:13: error:")


def test_save_never_writes_inf(tmp_path):
    motion = parse_bvh(BVH)
    infinite, beyond = motion.values.copy(), motion.values.copy()
    infinite[1, 2] = np.inf
    beyond[1, 2] = 2e12  # finite, but past what the readers take: the file would not read back
    for broken in (Motion(motion.skeleton, motion.values, float("inf")), Motion(motion.skeleton, infinite),
                   Motion(motion.skeleton, beyond)):
        for suffix in (".bvh", ".asf", ".amc"):
            error = refused(save, broken, tmp_path / f"out{suffix}")
            assert "cannot write" in error.message
            assert not list(tmp_path.iterdir())


def test_amc_from_a_zero_frame_bvh_is_refused_up_front(tmp_path, capsys):
    source = tmp_path / "empty.bvh"
    source.write_text(BVH.split("Frames:")[0] + "Frames: 0\nFrame Time: 0.5\n")
    assert main(["convert", str(source), "-o", str(tmp_path / "empty.amc")]) == 1
    assert "no frames" in capsys.readouterr().err
    assert not (tmp_path / "empty.amc").exists() and not (tmp_path / "empty.asf").exists()


def test_largest_frame_time_round_trips_and_renders(tmp_path):
    motion = trotting_horse(frames=3)
    motion.frame_time = 3600.0
    text = format_bvh(motion)
    assert "Frame Time: 3600" in text and parse_bvh(text).frame_time == 3600.0
    assert gif_delays(2, 3600.0) == [GIF_MAX_DELAY_MS] * 2
    path = tmp_path / "slow.bvh"
    path.write_text(text)
    assert main(["render", str(path), "-o", str(tmp_path / "slow.gif"), "--size", "32x32"]) == 0
    assert main(["render", str(path), "-o", str(tmp_path / "slow.mp4"), "--size", "32x32"]) == 0


def test_cli_prints_path_line_column(tmp_path, capsys):
    path = tmp_path / "walk.bvh"
    path.write_text(BVH.replace("Frames: 2", "Frames: ²"))
    assert main(["validate", str(path)]) == 1
    assert f"{path}:12:9: error: expected a frame count, found '²'" in capsys.readouterr().out
    assert main(["convert", str(path), "-o", str(tmp_path / "out.bvh")]) == 1
    assert capsys.readouterr().err.startswith(f"{path}:12:9: error:")


SCALE_REFUSED = "--scale: expected a number of pixels per length unit above 0 and at most 1e+12"  # the settings' table


@pytest.mark.parametrize("option, told", [(["--scale", "1e308"], SCALE_REFUSED), (["--scale", "inf"], SCALE_REFUSED),
                                          (["--fps", "1e-320"], "must be positive"), (["--fps", "inf"], "must be positive"),
                                          (["--fps", "nan"], "must be positive")])
def test_convert_of_labels_refuses_absurd_options_before_reconstruction(tmp_path, capsys, option, told):
    (tmp_path / "SKELETON.json").write_text(json.dumps(SKELETON))
    (tmp_path / "labels.csv").write_text(CSV)
    out = tmp_path / "out.bvh"
    assert main(["convert", str(tmp_path / "labels.csv"), "--skeleton", str(tmp_path / "SKELETON.json"), "-o", str(out)] + option) == 2
    assert told in capsys.readouterr().err and not out.exists()


@needs_fifo
def test_image_folder_skips_a_fifo_named_like_an_image_and_says_so(tmp_path):
    import cv2

    cv2.imwrite(str(tmp_path / "img1.png"), np.zeros((8, 8, 3), np.uint8))
    os.mkfifo(tmp_path / "img2.png")
    source = finishes_with_result(open_source, tmp_path)
    assert source.info.frame_count == 1
    assert any("img2.png" in warning and "named pipe" in warning for warning in source.warnings)


def finishes_with_result(function, *args, timeout: float = 20.0):
    result: list = []
    error = finishes(lambda: result.append(function(*args)), timeout=timeout)
    assert error is None, error
    return result[0]


def test_recent_files_list_nested_deep_or_a_fifo_reads_as_empty(tmp_path):
    from tui_mocap.recent import load_recent

    store = tmp_path / "recent.json"
    store.write_text('{"files": ' + "[" * 3000 + "]" * 3000 + "}")
    assert load_recent(store) == []
    if hasattr(os, "mkfifo"):
        fifo = tmp_path / "fifo.json"
        os.mkfifo(fifo)
        assert finishes_with_result(load_recent, fifo) == []


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="no /proc here")
def test_a_file_that_reports_no_size_is_read_to_its_end_under_the_cap(monkeypatch):
    assert b"Name:" in read_regular_file("/proc/self/status")  # st_size is 0 for /proc files
    monkeypatch.setenv(MAX_INPUT_BYTES_VARIABLE, "16")
    assert "over the 16 bytes limit" in refused(read_regular_file, "/proc/self/status").message
