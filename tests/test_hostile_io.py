"""Datasets, writers, messages and slow readers against hostile input: each case generated here.

- an entry of a folder that cannot be read (a loop of links, a fifo, a socket, a dangling
  link, an unreadable file, a folder named like a motion file) is that entry's error record, and the
  run goes on, in ``validate`` and ``convert`` of folders with two processes, and in ``info``;
- two outputs of one command naming one file are a usage error, and nothing is written;
- a failed atomic write names the file asked for, with no temporary name and no made-up
  position, and leaves nothing behind;
- numbers, lines and skeletons sized to hurt are refused or read in bounded time;
- a BVH cut short is told at its last character what was expected.
"""

from __future__ import annotations

import errno
import json
import os
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from dataset_fuzzing import HOSTILE, snapshot
from test_many_bones import chain_asf
from tui_mocap import save
from tui_mocap.atomic import atomic_write_bytes, atomic_write_files
from tui_mocap.cli import main
from tui_mocap.errors import BvhError, MotionFileError
from tui_mocap.formats.amc import parse_amc
from tui_mocap.formats.asf import parse_asf, read_asf_skeleton
from tui_mocap.formats.bva import parse_bva
from tui_mocap.formats.bvh import format_bvh, parse_bvh
from tui_mocap.formats.dlc_csv import format_dlc_csv, parse_dlc_csv
from tui_mocap.formats.htr import parse_htr
from tui_mocap.formats.text import MAX_LINE_CHARS, MAX_ROW_CHARS
from tui_mocap.motion_files import load
from tui_mocap.synthetic import trotting_horse

DATA = Path(__file__).parent / "data"


def run(capsys, *args: object) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------- entries of a dataset


def _named(kind: str, name: str) -> Callable[[Path], str]:
    """A maker of one of the fuzzer's hostile entries, named ``name``."""
    def make(folder: Path) -> str:
        HOSTILE[kind](folder, name)
        return name
    make.__name__ = kind.replace(" ", "_").replace("-", "_")
    return make


def _folder_named_like_a_file(folder: Path) -> str:
    (folder / "take.bvh").mkdir()
    (folder / "take.bvh" / "inside.bva").write_text("not a BVA at all\n")
    return "take.bvh/inside.bva"


HOSTILE_ENTRIES: list[Callable[[Path], str]] = [
    _named("loop", "loop.bvh"), _named("self-loop", "self.bvh"), _named("fifo", "pipe.htr"), _named("socket", "socket.bva"),
    _named("dangling", "gone.amc"), _named("unreadable", "secret.bvh"), _folder_named_like_a_file,
]
ENTRY_IDS = [maker.__name__.strip("_") for maker in HOSTILE_ENTRIES]


def hostile_folder(root: Path, maker: Callable[[Path], str]) -> tuple[Path, str]:
    """A folder of two good takes and one hostile entry; the entry's path below the folder."""
    folder = root / "takes"
    folder.mkdir()
    save(trotting_horse(frames=3), folder / "a_good.bvh")
    save(trotting_horse(frames=4), folder / "z_good.bvh")
    return folder, maker(folder)


@pytest.mark.parametrize("maker", HOSTILE_ENTRIES, ids=ENTRY_IDS)
@pytest.mark.parametrize("command", ["validate", "convert"])
def test_a_hostile_entry_is_its_own_error_record_and_the_run_goes_on(capsys, tmp_path, maker, command) -> None:
    folder, entry = hostile_folder(tmp_path, maker)
    before = snapshot(folder)
    extra = ["-o", tmp_path / "out"] if command == "convert" else []
    code, out, err = run(capsys, command, folder, *extra, "--jobs", "2", "--json")
    found = {Path(r["path"]).relative_to(folder).as_posix(): r for r in map(json.loads, out.splitlines())}
    assert code == 1 and "internal error" not in out + err and "Traceback" not in err
    assert found["a_good.bvh"]["status"] == found["z_good.bvh"]["status"] == "ok"
    record = found[entry]
    assert record["status"] == "error"
    assert record["message"].startswith(f"{folder / entry}: error: ") or record["message"].startswith(f"{folder / entry}:1:")
    assert ":0:0:" not in record["message"] and ".tmp" not in record["message"]
    assert snapshot(folder) == before


@pytest.mark.parametrize("maker", HOSTILE_ENTRIES[:-1], ids=ENTRY_IDS[:-1])
def test_info_of_a_hostile_entry_says_what_it_is(capsys, tmp_path, maker) -> None:
    folder, entry = hostile_folder(tmp_path, maker)
    code, out, err = run(capsys, "info", folder / entry)
    assert code == 1 and out == ""
    assert err.startswith(f"{folder / entry}: error: ") and "internal error" not in err and "no such file" not in err


# ---------------------------------------------------------------- outputs


@pytest.fixture
def acclaim_take(tmp_path) -> Path:
    """01_01.amc with its 01.asf, CMU style, in a folder of their own."""
    folder = tmp_path / "take"
    folder.mkdir()
    save(trotting_horse(frames=3), folder / "01.amc")
    (folder / "01.amc").rename(folder / "01_01.amc")
    (folder / "sub").mkdir()
    (folder / "link.amc").symlink_to("y.amc")
    return folder


SHARED_OUTPUTS = [
    ["-o", "y.amc", "--skeleton-out", "y.amc"],
    ["-o", "y.amc", "--skeleton-out", "sub/../y.amc"],
    ["-o", "y.amc", "--skeleton-out", "link.amc"],
    ["-o", "y.bvh", "--report", "y.bvh"],
    ["-o", "y.amc", "--report", "y.asf"],
    ["-o", "link.amc", "--report", "y.amc"],
]


@pytest.mark.parametrize("options", SHARED_OUTPUTS, ids=[" ".join(o) for o in SHARED_OUTPUTS])
def test_two_outputs_naming_one_file_are_a_usage_error_and_nothing_is_written(capsys, acclaim_take, monkeypatch, options) -> None:
    monkeypatch.chdir(acclaim_take)
    before = snapshot(acclaim_take)
    code, out, err = run(capsys, "convert", "01_01.amc", *options)
    assert code == 2 and out == ""
    assert err.startswith("tui-mocap convert: error: ") and "are the same file" in err
    assert snapshot(acclaim_take) == before


# ---------------------------------------------------------------- failed writes


def _disk_full(real_fdopen):
    """``os.fdopen`` whose streams fail to write as a full disk does (no file name in the error)."""
    class FullStream:
        def __init__(self, stream):
            self.stream = stream

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.stream.close()

        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        def __getattr__(self, name):
            return getattr(self.stream, name)

    return lambda *args, **kwargs: FullStream(real_fdopen(*args, **kwargs))


WRITING_COMMANDS = [
    ("convert", "out.bvh"), ("convert", "out.amc"), ("convert", "out.asf"), ("positions", "out.csv"),
]


@pytest.mark.parametrize("command, output", WRITING_COMMANDS, ids=[f"{c}-{o}" for c, o in WRITING_COMMANDS])
def test_a_full_disk_names_the_file_that_could_not_be_written(capsys, tmp_path, monkeypatch, command, output) -> None:
    source = tmp_path / "in.bvh"
    save(trotting_horse(frames=3), source)
    before = snapshot(tmp_path)
    monkeypatch.setattr("tui_mocap.atomic.os.fdopen", _disk_full(os.fdopen))
    code, out, err = run(capsys, command, source, "-o", tmp_path / output)
    first = tmp_path / (Path(output).with_suffix(".asf").name if output.endswith(".amc") else output)  # the pair's first file
    assert code == 1 and err.strip() == f"{first}: error: could not be written: No space left on device"
    assert snapshot(tmp_path) == before  # no temporary file left, nothing half written


@pytest.mark.parametrize("failing", ["os.replace", "os.chmod", "os.fsync"])
def test_an_atomic_write_error_names_the_target_not_its_temporary_file(tmp_path, monkeypatch, failing) -> None:
    target = tmp_path / "walk.bvh"
    target.write_bytes(b"old")

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(args[0]) if args and isinstance(args[0], str) else None)

    monkeypatch.setattr(f"tui_mocap.atomic.{failing}", refuse)
    with pytest.raises(PermissionError) as caught:
        atomic_write_bytes(target, b"new")
    assert caught.value.filename == str(target) and caught.value.strerror == "could not be written: Permission denied"
    assert target.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["walk.bvh"]


def test_a_pair_that_fails_on_its_second_file_names_that_file_and_puts_the_first_back(tmp_path, monkeypatch) -> None:
    first, second = tmp_path / "a.asf", tmp_path / "a.amc"
    first.write_bytes(b"old skeleton")
    real_replace = os.replace
    calls = []

    def second_fails(source, target):
        calls.append(target)
        if str(target).endswith(".amc"):
            raise OSError(errno.EIO, "Input/output error", source, None, target)
        real_replace(source, target)

    monkeypatch.setattr("tui_mocap.atomic.os.replace", second_fails)
    with pytest.raises(OSError) as caught:
        atomic_write_files([(first, b"new skeleton"), (second, b"motion")])
    assert caught.value.filename == str(second) and ".tmp" not in str(caught.value)
    assert first.read_bytes() == b"old skeleton" and sorted(p.name for p in tmp_path.iterdir()) == ["a.asf"]


@pytest.mark.parametrize("line, column, told", [(0, 0, "walk.bvh: error: "), (None, None, "walk.bvh: error: "),
                                                (4, 0, "walk.bvh:4: error: "), (4, 2, "walk.bvh:4:2: error: ")])
def test_an_error_prints_only_the_position_it_knows(line, column, told) -> None:
    assert str(MotionFileError("walk.bvh", line, column, "bad")) == told + "bad"


def test_an_os_error_without_a_file_names_the_command_not_a_fake_position(capsys, tmp_path, monkeypatch) -> None:
    source = tmp_path / "in.bvh"
    save(trotting_horse(frames=3), source)
    def failing_load(*args, **kwargs):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr("tui_mocap.cli.motion_commands.load", failing_load)
    code, _, err = run(capsys, "info", source)
    assert code == 1 and err.strip() == "tui-mocap info: error: Input/output error"


# ---------------------------------------------------------------- numbers, lines, skeletons


HORSE_BVH = format_bvh(trotting_horse(frames=3))


@pytest.mark.parametrize("digits", [4301, 5000, 20_000])
def test_a_channel_count_of_thousands_of_digits_is_located(digits) -> None:
    text = HORSE_BVH.replace("CHANNELS 3", "CHANNELS " + "9" * digits, 1)
    line_number = next(n for n, line in enumerate(text.split("\n"), 1) if "CHANNELS 9" in line)
    with pytest.raises(BvhError) as caught:
        parse_bvh(text, "many.bvh")
    error = caught.value
    assert (error.line, error.column) == (line_number, text.split("\n")[line_number - 1].index("9") + 1)
    assert "channel count" in error.message


def _with_long_line(text: str, after: str, length: int) -> str:
    """``text`` with a line of ``length`` characters of numbers inserted after the first line holding ``after``."""
    lines = text.split("\n")
    at = next(n for n, line in enumerate(lines) if after in line) + 1
    return "\n".join(lines[:at] + [("1.0 " * (length // 4 + 1))[:length]] + lines[at:])


LONG_LINES = [  # reader, text, after which line, the reader's cap
    ("htr", (DATA / "leg.htr").read_text(), "[Hips]", MAX_ROW_CHARS),
    ("htr", (DATA / "leg.htr").read_text(), "#SegmentName", MAX_ROW_CHARS),
    ("asf", chain_asf(3), ":bonedata", MAX_LINE_CHARS),
    ("bva", (DATA / "two_segments.bva").read_text(), "INCHES", MAX_ROW_CHARS),
    ("csv", format_dlc_csv(["nose", "tail"], np.ones((2, 2, 2)), np.ones((2, 2)), ["img0.png", "img1.png"]), "coords",
     MAX_LINE_CHARS),
]


@pytest.mark.parametrize("reader, text, after, cap", LONG_LINES, ids=[f"{r}-after-{a}" for r, _, a, _ in LONG_LINES])
def test_an_8_mib_line_is_refused_fast_and_in_little_memory(reader, text, after, cap) -> None:
    hostile = _with_long_line(text, after, 8 << 20)
    parse = {"htr": parse_htr, "asf": parse_asf, "bva": parse_bva, "csv": parse_dlc_csv}[reader]
    tracemalloc.start()
    with pytest.raises(MotionFileError) as caught:
        parse(hostile, f"long.{reader}")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert caught.value.column == cap + 1 and "8,388,608 characters" in caught.value.message
    # Refused before it is split: the text is 8 MiB, its tokens would be ~400 MB (the time
    # this takes is bench/bench_hostile_readers.py's to measure).
    assert peak < 64 << 20


def test_an_amc_row_of_8_mib_is_refused_before_it_is_split() -> None:
    motion = trotting_horse(frames=2)
    from tui_mocap.formats.acclaim import motion_to_acclaim
    from tui_mocap.formats.amc import format_amc

    skeleton, values = motion_to_acclaim(motion)
    text = format_amc(values, skeleton)
    lines = text.split("\n")
    at = next(n for n, line in enumerate(lines) if line.startswith("root"))
    lines[at] += " 1.0" * (2 << 20)
    text = "\n".join(lines)
    tracemalloc.start()
    with pytest.raises(MotionFileError) as caught:
        parse_amc(text, skeleton, "long.amc")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 64 << 20  # its 2 million tokens were never made
    assert (caught.value.line, caught.value.column) == (at + 1, MAX_ROW_CHARS + 1)


@pytest.mark.parametrize("suffix", [".amc", ".bvh"])
def test_a_5000_bone_asf_converts(tmp_path, suffix) -> None:
    """Its time (linear in the bones now) is bench/bench_hostile_readers.py's to measure."""
    asf = tmp_path / "many.asf"
    asf.write_text(chain_asf(5000))
    motion = load(asf)
    save(motion, tmp_path / f"out{suffix}")
    assert len(motion.skeleton.joints) == 5001
    if suffix == ".amc":
        assert len(read_asf_skeleton(tmp_path / "out.asf").bones) >= 5000


# ---------------------------------------------------------------- a BVH cut short


def _token_ends(text: str) -> list[int]:
    """Every offset just after a whitespace-separated token: where a file may be cut cleanly."""
    return [n + 1 for n in range(len(text)) if not text[n].isspace() and (n + 1 == len(text) or text[n + 1].isspace())]


def _last_character(text: str) -> tuple[int, int]:
    kept = text.rstrip()
    line = kept.count("\n") + 1
    return line, len(kept) - (kept.rfind("\n") + 1)


HIERARCHY = format_bvh(trotting_horse(frames=2)).split("MOTION")[0]
CUTS = _token_ends(HIERARCHY)


@pytest.mark.parametrize("cut", CUTS[1::7] + CUTS[-3:])
def test_a_bvh_cut_short_is_told_at_its_last_character_what_was_expected(cut) -> None:
    text = HIERARCHY[:cut] + "\n"
    with pytest.raises(BvhError) as caught:
        parse_bvh(text, "cut.bvh")
    error = caught.value
    assert (error.line, error.column) == _last_character(text), str(error)
    assert error.message.startswith("unexpected end of file, expected ") and error.expected


def test_a_truncated_bvh_is_told_at_its_end_on_the_command_line(capsys, tmp_path) -> None:
    cut = HIERARCHY[:HIERARCHY.index("End Site")]
    path = tmp_path / "cut.bvh"
    path.write_text(cut)
    line, column = _last_character(cut)
    code, out, _ = run(capsys, "validate", path)
    assert code == 1 and out.startswith(f"error    {path}:{line}:{column}: error: unexpected end of file, expected ")


# ---------------------------------------------------------------- seeded hostile folders


def test_seeded_hostile_folders_hold(tmp_path) -> None:
    from dataset_fuzzing import describe_dataset, run_dataset_cases
    from fuzzing import generated_seeds

    seeds = [seed for seed in generated_seeds() if seed.reader == "load"]
    outcomes = run_dataset_cases(seeds, 12, base_seed=3, scratch=tmp_path, timeout=60.0)
    assert [describe_dataset(o) for o in outcomes if o.result == "failed"] == []
    kinds = {entry.split(" ")[0] for o in outcomes for entry in o.entries}
    assert {"mutated", "loop", "fifo"} <= kinds and any("2" in o.command for o in outcomes)


# ---------------------------------------------------------------- one frame numbering


@pytest.mark.parametrize("start, end", [(0, 3), (4, 9), (7, 8)])
def test_extract_tells_frames_as_the_ui_numbers_them_and_names_the_files(capsys, tmp_path, start, end) -> None:
    from videos import write_video

    video = write_video(tmp_path / "clip.avi", count=10)
    code, out, _ = run(capsys, "extract", video, "-o", tmp_path / "p.mocap", "--start", start, "--end", end)
    files = sorted(p.name for p in (tmp_path / "p.mocap" / "frames").iterdir())
    assert code == 0 and files[0] == f"frame_{start:06d}.png" and files[-1] == f"frame_{end - 1:06d}.png"
    frames = f"Frame {start + 1}" if end - start == 1 else f"Frame {start + 1}-{end}"
    named = files[0] if len(files) == 1 else f"{files[0]} to {files[-1]}"
    assert f"frames {start + 1}-{end}" in out and out.rstrip().endswith(
        f"{frames} in {named} (files named by the 0-based source index)")


@pytest.mark.parametrize("start, stop, cuts", [(0, 3, [2]), (10, 40, [12, 30]), (5, 6, [])])
def test_stabilize_numbers_frames_and_cuts_as_the_ui_and_names_the_csv_rows(start, stop, cuts) -> None:
    from tui_mocap.cli.footage_commands import stabilized_summary

    told = stabilized_summary(stop - start, start, stop, "similarity", cuts)
    span = f"Frame {start + 1}" if stop - start == 1 else f"Frame {start + 1}-{stop}"
    assert told.startswith(f"{stop - start} frame") and f"({span}; CSV frame {start}-{stop - 1})" in told
    if cuts:
        assert told.endswith(f"(before Frame {', '.join(str(c + 1) for c in cuts)}; CSV frame {', '.join(map(str, cuts))})")


# ---------------------------------------------------------------- labels of an exported project


@pytest.mark.parametrize("step", [1, 3])
def test_labels_exported_from_a_project_convert_to_the_projects_clip(capsys, tmp_path, step) -> None:
    from test_workflows import marked_project
    from tui_mocap.annotation.skeleton_json import format_skeleton_json
    from tui_mocap.project import load_project

    folder = marked_project(tmp_path, count=6, step=step)
    project = load_project(folder, read_only=True)
    fps = project.source.fps
    (tmp_path / "SKELETON.json").write_text(format_skeleton_json(project.markup_view().skeleton))
    project.close()
    labels = tmp_path / "labels.csv"
    assert main(["export", str(folder), "--format", "dlc-csv", "-o", str(labels)]) == 0
    assert main(["convert", str(folder), "-o", str(tmp_path / "project.bvh")]) == 0
    common = ["convert", labels, "--skeleton", tmp_path / "SKELETON.json"]
    assert main([str(a) for a in [*common, "-o", tmp_path / "rate.bvh", "--fps", f"{fps:.17g}"]]) == 0
    capsys.readouterr()
    assert main([str(a) for a in [*common, "-o", tmp_path / "guess.bvh"]]) == 0
    told = capsys.readouterr().err
    clips = {name: load(tmp_path / f"{name}.bvh") for name in ("project", "rate", "guess")}
    assert clips["rate"].frame_count == clips["project"].frame_count == 6
    assert clips["rate"].frame_time == pytest.approx(clips["project"].frame_time, rel=1e-6)
    assert clips["rate"].frame_time == pytest.approx(step / fps, rel=1e-6)
    assert "do not say their video's frame rate" in told and "give --fps RATE" in told
    assert clips["guess"].frame_time == pytest.approx(step / 30.0, rel=1e-6)


def test_labels_not_named_by_project_frames_stay_one_frame_a_row(tmp_path) -> None:
    from tui_mocap.cli.reconstruction_commands import on_the_source_timeline

    motion = trotting_horse(frames=3)
    points = np.zeros((3, 2, 2))
    labels = tmp_path / "labels.csv"
    labels.write_text(format_dlc_csv(["a", "b"], points, np.ones((3, 2)), ["img0000.png", "img0010.png", "img0020.png"]))
    kept = on_the_source_timeline(motion, str(labels), 30.0, fps_given=False)
    assert kept is motion
