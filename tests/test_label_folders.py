"""Folders of 2D labels in ``convert``: every DeepLabCut CSV found, reconstructed with the
options of ``convert labels.csv``, written under OUT_DIR with the same layout; a bad file
among good ones, the skeleton.json beside a folder's labels, the --json records, Dask."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tui_mocap.annotation.skeleton_json import write_skeleton
from tui_mocap.cli import main
from tui_mocap.datasets.labels import is_dlc_labels, job_skeleton, labels_skeleton
from tui_mocap.errors import MotionFileError
from tui_mocap.formats.dlc_csv import format_dlc_csv
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

FRAMES = 24


def horse_labels(frames: int = FRAMES, turn: float = 0.0):
    """The procedural horse seen from the side: its DeepLabCut CSV text and its skeleton."""
    view = orthographic_view(trotting_horse(frames=frames, turn_degrees=turn), 2.0, end_names=HORSE_END_NAMES,
                             length_unit=100.0)
    text = format_dlc_csv(list(view.definition.names), view.points, np.ones(view.points.shape[:2]),
                          [str(i) for i in range(frames)])
    return text, view.definition


def broken(text: str) -> str:
    """The labels with the first body part's x on the data row of frame 5 not a number
    (file line 9, column 3)."""
    return text.replace("\n5,", "\n5,abc", 1)


def run(capsys, *args: object) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def records(out: str) -> dict[str, dict]:
    by_name = {}
    for line in out.splitlines():
        record = json.loads(line)
        by_name[Path(record["path"]).name] = record
    return by_name


@pytest.fixture
def labels_folders(tmp_path: Path) -> Path:
    """videos/walk/rex.csv (good) and videos/trot/bad.csv (a cell that is not a number), each
    folder with its skeleton.json; a notes.csv that is not labels."""
    text, definition = horse_labels()
    root = tmp_path / "videos"
    for folder, name, content in (("walk", "rex.csv", text), ("trot", "bad.csv", broken(text))):
        (root / folder).mkdir(parents=True)
        (root / folder / name).write_text(content)
        write_skeleton(definition, root / folder / "skeleton.json")
    (root / "walk" / "notes.csv").write_text("subject,weight\nrex,31\n")
    return root


def test_a_folder_of_labels_is_converted_with_a_bad_file_isolated(capsys, labels_folders: Path, tmp_path: Path) -> None:
    out = tmp_path / "bvh"
    code, lines, err = run(capsys, "convert", labels_folders, "-o", out, "--jobs", "1", "--smoothing", "3")
    assert code == 1  # a file failed, the run went on
    assert (out / "walk" / "rex.bvh").is_file() and not (out / "trot" / "bad.bvh").exists()
    assert not (out / "walk" / "notes.bvh").exists()  # a CSV that is not DeepLabCut labels is not read
    assert f"error    {labels_folders / 'trot' / 'bad.csv'}:9:3: error: expected a number" in lines
    assert f"-> {out / 'walk' / 'rex.bvh'}: {FRAMES} frames" in lines
    assert "2 files in" in err and "1 failed" in err  # the dataset's summary table
    alone = tmp_path / "alone.bvh"
    assert run(capsys, "convert", labels_folders / "walk" / "rex.csv", "-o", alone, "--skeleton",
               labels_folders / "walk" / "skeleton.json", "--smoothing", "3")[0] == 0
    # the same options give the same motion as convert of the one file
    assert (out / "walk" / "rex.bvh").read_bytes() == alone.read_bytes()


def test_the_json_records_say_what_became_of_each_labels_file(capsys, labels_folders: Path, tmp_path: Path) -> None:
    out = tmp_path / "bvh"
    code, lines, _ = run(capsys, "convert", labels_folders, "-o", out, "--json", "--jobs", "2")
    found = records(lines)
    assert code == 1 and set(found) == {"rex.csv", "bad.csv"}
    good, bad = found["rex.csv"], found["bad.csv"]
    assert good["status"] in ("ok", "warning") and good["frames"] == FRAMES and good["output"] == str(out / "walk" / "rex.bvh")
    assert bad["status"] == "error" and bad["frames"] is None
    assert bad["message"].startswith(f"{labels_folders / 'trot' / 'bad.csv'}:9:3: error: expected a number")


def test_skeleton_given_wins_over_the_folders_skeleton_json(capsys, labels_folders: Path, tmp_path: Path) -> None:
    """--skeleton applies to every labels file; without it each folder's skeleton.json does,
    and a folder with none says so for each of its files."""
    (labels_folders / "trot" / "bad.csv").write_text(horse_labels()[0])
    (labels_folders / "trot" / "skeleton.json").write_text("{ not json")
    code, lines, _ = run(capsys, "convert", labels_folders, "-o", tmp_path / "a", "--json", "--jobs", "1", "--no-refine")
    found = records(lines)
    assert code == 1 and found["rex.csv"]["status"] != "error"
    assert found["bad.csv"]["message"].startswith(str(labels_folders / "trot" / "skeleton.json"))  # the broken one was read
    given = labels_folders / "walk" / "skeleton.json"
    code, lines, _ = run(capsys, "convert", labels_folders, "-o", tmp_path / "b", "--json", "--skeleton", given,
                         "--no-refine", "--jobs", "1")
    assert code == 0 and all(r["status"] != "error" for r in records(lines).values())
    (labels_folders / "trot" / "skeleton.json").unlink()
    code, lines, _ = run(capsys, "convert", labels_folders, "-o", tmp_path / "c", "--json", "--jobs", "1")
    message = records(lines)["bad.csv"]["message"]
    assert code == 1 and "give --skeleton SKELETON.json, or put a skeleton.json in" in message


def test_labels_named_directly_and_motion_files_run_together(capsys, labels_folders: Path, tmp_path: Path) -> None:
    from tui_mocap import save

    motion = tmp_path / "takes" / "horse.bvh"
    motion.parent.mkdir()
    save(trotting_horse(frames=5), motion)
    code, lines, _ = run(capsys, "convert", labels_folders / "walk" / "rex.csv", motion.parent, "-o", tmp_path / "out",
                         "--json", "--no-refine", "--jobs", "1")
    found = records(lines)
    assert code == 0 and set(found) == {"rex.csv", "horse.bvh"}  # the labels file found its folder's skeleton.json
    assert (tmp_path / "out" / "rex.bvh").is_file() and (tmp_path / "out" / "horse.bvh").is_file()


def test_which_skeleton_each_file_takes(tmp_path: Path) -> None:
    (tmp_path / "skeleton.json").write_text("{}")
    labels = tmp_path / "rex.csv"
    assert labels_skeleton(labels, None) == str(tmp_path / "skeleton.json")
    assert labels_skeleton(labels, "given.json") == "given.json"
    assert job_skeleton(tmp_path / "walk.bvh", "given.json", {".amc"}) is None
    with pytest.raises(MotionFileError, match="needs? a skeleton"):
        labels_skeleton(tmp_path / "elsewhere" / "rex.csv", None)


def test_labels_are_told_from_other_csv_files(tmp_path: Path) -> None:
    quoted = tmp_path / "quoted.csv"
    quoted.write_bytes(b'\xef\xbb\xbf"scorer","dlc"\r\n')  # a byte-order mark and quotes, as spreadsheets write
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    assert is_dlc_labels(quoted) and not is_dlc_labels(empty)


def test_a_dask_cluster_converts_the_same_labels(capsys, labels_folders: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed", reason="Dask distributed is not installed (pip install 'tui-mocap[dask]')")
    code, local, _ = run(capsys, "convert", labels_folders, "-o", tmp_path / "local", "--json", "--jobs", "1")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        code_dask, remote, _ = run(capsys, "convert", labels_folders, "-o", tmp_path / "dask", "--json",
                                   "--scheduler", cluster.scheduler_address)
    assert code == code_dask == 1
    strip = lambda out: {name: (r["status"], r["frames"]) for name, r in records(out).items()}
    assert strip(local) == strip(remote)
    assert (tmp_path / "dask" / "walk" / "rex.bvh").read_bytes() == (tmp_path / "local" / "walk" / "rex.bvh").read_bytes()
