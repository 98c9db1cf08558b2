"""Commands import what they need: `--version` no reader, a BVH command no annotation package."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from conftest import REPO

RUN_AND_LIST_MODULES = """
import json, sys
from tui_mocap.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as stop:  # argparse's --version
    code = stop.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def modules_after(*argv: str) -> set[str]:
    result = subprocess.run([sys.executable, "-c", RUN_AND_LIST_MODULES, *argv], capture_output=True, text=True, cwd=REPO, check=True)
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["code"] == 0, result.stderr
    return set(report["modules"])


def test_version_imports_neither_numpy_nor_any_reader() -> None:
    modules = modules_after("--version")
    ours = {m for m in modules if m.startswith("tui_mocap")}
    # The parser, the exit codes and the --bandwidth option (the standard library only); no command's module.
    assert ours <= {"tui_mocap", "tui_mocap.cli", "tui_mocap.cli.parser", "tui_mocap.cli.output", "tui_mocap.errors",
                    "tui_mocap.wording", "tui_mocap.bandwidth_setting"}, ours
    assert not {"numpy", "textual", "tempfile"} & modules


def write_small_bvh(path: Path) -> Path:
    path.write_text("HIERARCHY\nROOT hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n"
                    "\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.04\n0 0 0\n1 2 3\n")
    return path


def test_bvh_commands_leave_out_the_annotation_package_and_textual(tmp_path: Path) -> None:
    bvh = write_small_bvh(tmp_path / "walk.bvh")
    for argv in (["validate", str(bvh)], ["info", str(bvh)], ["positions", str(bvh), "-o", str(tmp_path / "p.csv")]):
        modules = modules_after(*argv)
        assert not {m for m in modules if m.startswith(("tui_mocap.annotation", "tui_mocap.ui", "textual", "rich"))}, argv
        assert not {"tui_mocap.formats.amc", "tui_mocap.formats.dlc_motion", "tui_mocap.formats.htr"} & modules, argv
    assert "tempfile" not in modules_after("validate", str(bvh))  # reading writes nothing


def test_converting_still_writes_atomically(tmp_path: Path) -> None:
    bvh = write_small_bvh(tmp_path / "walk.bvh")
    modules = modules_after("convert", str(bvh), "-o", str(tmp_path / "copy.bvh"))
    assert "tempfile" in modules and (tmp_path / "copy.bvh").read_text().endswith("1.000000 2.000000 3.000000 0.000000 0.000000 0.000000\n")  # portable: rotations added
