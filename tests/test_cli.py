"""The command line: outputs, exit codes and located errors."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, corpus_file
from tui_mocap import load, positions, save
from tui_mocap.cli import main
from tui_mocap.synthetic import trotting_horse


@pytest.fixture
def horse_file(tmp_path):
    path = tmp_path / "horse.bvh"
    save(trotting_horse(frames=12), path)
    return path


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_info_json_has_the_documented_keys(capsys, horse_file) -> None:
    code, out, _ = run(capsys, "info", str(horse_file), "--json")
    assert code == 0
    info = json.loads(out)
    assert {"format", "frames", "frame_time", "joints", "end_sites", "warnings"} <= set(info)
    assert info["format"] == "bvh" and info["frames"] == 12
    assert info["joints"][0] == {"name": "pelvis", "parent": None, "offset": [0.0, 140.0, 0.0],
                                 "channels": ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]}
    assert info["joints"][1]["parent"] == "pelvis"
    assert info["end_sites"][0]["parent"] == "poll"


def test_info_text_lists_joints_and_timing(capsys, horse_file) -> None:
    code, out, _ = run(capsys, "info", str(horse_file))
    assert code == 0
    assert "frames      12" in out and "30 fps" in out and "23 (72 channels, 6 End Sites)" in out
    assert "    spine  offset (45 4 0)" in out


def test_info_demo(capsys) -> None:
    code, out, _ = run(capsys, "info", "--demo")
    assert code == 0 and "procedural horse" in out


def test_positions_json_and_csv_agree_with_fk(capsys, horse_file) -> None:
    expected = positions(load(horse_file))
    code, out, _ = run(capsys, "positions", str(horse_file), "--frames", "2:5")
    assert code == 0
    data = json.loads(out)
    assert data["joints"][0] == "pelvis" and data["joints"][-1].endswith("_End")
    np.testing.assert_allclose(data["frames"], expected[2:5], atol=1e-6)
    code, out, _ = run(capsys, "positions", str(horse_file), "--format", "csv")
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0][:4] == ["frame", "pelvis.x", "pelvis.y", "pelvis.z"]
    assert len(rows) == 13 and rows[1][0] == "0"
    np.testing.assert_allclose(np.array(rows[5][1:], float).reshape(-1, 3), expected[4], atol=1e-6)


def test_positions_to_a_file(capsys, horse_file, tmp_path) -> None:
    out = tmp_path / "p.json"
    assert run(capsys, "positions", str(horse_file), "-o", str(out))[0] == 0
    assert len(json.loads(out.read_text())["frames"]) == 12


def test_convert_rotation_order_keeps_positions(capsys, horse_file, tmp_path) -> None:
    out = tmp_path / "xyz.bvh"
    code, _, _ = run(capsys, "convert", str(horse_file), "-o", str(out), "--rotation-order", "XYZ")
    assert code == 0
    converted = load(out)
    assert converted.skeleton.joints[1].channels == ("Xrotation", "Yrotation", "Zrotation")
    original = load(horse_file)
    assert np.abs(positions(converted) - positions(original)).max() < 1e-6 * original.skeleton.size()


def test_convert_corpus_file_keeps_positions(capsys, tmp_path) -> None:
    source = corpus_file("bvh/human/mixamo/Walk-In-Circle.bvh")
    out = tmp_path / "zxy.bvh"
    assert run(capsys, "convert", str(source), "-o", str(out), "--rotation-order", "ZXY")[0] == 0
    original = load(source)
    assert np.abs(positions(load(out)) - positions(original)).max() < 1e-6 * original.skeleton.size()


def test_validate_reports_each_file(capsys, horse_file, tmp_path) -> None:
    bad = tmp_path / "bad.bvh"
    bad.write_text(horse_file.read_text().replace("CHANNELS 3", "CHANNELS 4", 1))
    code, out, _ = run(capsys, "validate", str(horse_file), str(bad))
    assert code == 1
    lines = out.splitlines()
    assert lines[0].startswith("ok ") and "12 frames" in lines[0]
    assert lines[1].startswith("error ") and f"{bad}:" in lines[1]
    assert run(capsys, "validate", str(horse_file))[0] == 0


def test_invalid_input_prints_a_located_error_and_exits_1(capsys, tmp_path) -> None:
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT a\n{\n OFFSET 0 0 zero\n}\nMOTION\nFrames: 0\nFrame Time: 1\n")
    code, out, err = run(capsys, "info", str(bad))
    assert code == 1 and out == ""
    assert err.strip() == f"{bad}:4:13: error: a malformed number, expected an OFFSET value, found 'zero'"


@pytest.mark.parametrize("args", [["info", "missing.bvh"], ["positions", "nope.xyz"], ["info", "."]])
def test_missing_or_unknown_files_exit_1(capsys, args) -> None:
    code, _, err = run(capsys, *args)
    assert code == 1 and ": error: " in err


@pytest.mark.parametrize("args", [[], ["bogus"], ["info"], ["positions", "x.bvh", "--frames", "3"], ["convert", "x.bvh"]])
def test_usage_errors_exit_2(capsys, args, horse_file) -> None:
    args = [str(horse_file) if a == "x.bvh" else a for a in args]
    with pytest.raises(SystemExit) as caught:
        if main(args) == 2:
            raise SystemExit(2)
    assert caught.value.code == 2


def test_console_entry_point_runs_as_module(horse_file) -> None:
    result = subprocess.run([sys.executable, "-m", "tui_mocap", "info", str(horse_file), "--json"],
                            capture_output=True, text=True, cwd=REPO)
    assert result.returncode == 0 and json.loads(result.stdout)["frames"] == 12


@pytest.mark.parametrize("args, says", [
    (["convert", "x.bvh", "-o", "out.bvh", "--rotation-order", "ABC"], "X, Y and Z once each"),
    (["convert", "x.bvh", "-o", "out.bvh", "--precision", "-3"], "--precision"),
    (["positions", "x.bvh", "--frames", "20:30"], "12 frames"),
    (["render", "x.bvh", "-o", "out.png", "--frames", "12:"], "12 frames"),
])
def test_nonsense_options_are_usage_errors_not_internal_ones(capsys, args, says, horse_file, tmp_path) -> None:
    args = [str(horse_file) if a == "x.bvh" else str(tmp_path / a) if a.startswith("out.") else a for a in args]
    try:
        code = main(args)
    except SystemExit as exit:  # argparse's own checks
        code = exit.code
    _, err = capsys.readouterr()
    assert code == 2 and says in err and "internal error" not in err
    assert not any(p.name.startswith("out.") for p in tmp_path.iterdir())


def test_folders_are_called_folders(capsys, horse_file, tmp_path) -> None:
    folder = tmp_path / "takes"
    folder.mkdir()
    code, out, _ = run(capsys, "validate", str(folder), str(horse_file))
    assert code == 1
    # validate reads folders now: an empty one is an error that says what was looked for
    assert out.splitlines()[0].startswith(f"error    {folder}: error: is a folder with no motion files in it (looked for .amc, ")
    assert out.splitlines()[1].startswith("ok ")
    target = tmp_path / "out.bvh"
    target.mkdir()
    code, _, err = run(capsys, "convert", str(horse_file), "-o", str(target))
    assert code == 1 and err.strip() == f"{target}: error: is a folder, not a file to write"


@pytest.mark.parametrize("command, name", [("positions", "out.json"), ("render", "out.png"), ("render", "out.gif")])
def test_an_output_that_is_a_folder_is_refused_before_any_work(capsys, horse_file, tmp_path, command, name) -> None:
    target = tmp_path / name
    target.mkdir()
    code, _, err = run(capsys, command, str(horse_file), "-o", str(target))
    assert code == 1 and err.strip() == f"{target}: error: is a folder, not a file to write"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([horse_file.name, name])


def test_validate_counts_in_words(capsys, tmp_path) -> None:
    one = tmp_path / "pose.bvh"
    save(trotting_horse(frames=1), one)
    code, out, _ = run(capsys, "validate", str(one))
    assert code == 0 and out.strip() == f"ok       {one}: 1 frame, 23 joints"


def test_info_shows_ntsc_rates_as_they_are(capsys, tmp_path) -> None:
    take = tmp_path / "ntsc.bvh"
    save(trotting_horse(frames=3), take)
    take.write_text(take.read_text().replace("Frame Time: 0.03333333", "Frame Time: 0.0333667"))
    code, out, _ = run(capsys, "info", str(take))
    assert code == 0 and "(29.97 fps)" in out
