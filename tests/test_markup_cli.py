"""The mark-up's command line: errors before any UI starts, and BVH from a marked project."""

from __future__ import annotations

from pathlib import Path

from markup_projects import horse_project, make_project

from tui_mocap import load
from tui_mocap.cli import main
from tui_mocap.markup_editor.session import MarkupSession


def test_markup_of_a_missing_project_is_a_located_error(tmp_path: Path, capsys) -> None:
    assert main(["markup", str(tmp_path / "none.mocap")]) == 1
    assert "project.json" in capsys.readouterr().err


def test_markup_of_a_project_without_frames_says_what_to_do(tmp_path: Path, capsys) -> None:
    import numpy as np

    project = make_project(tmp_path / "empty.mocap", [np.zeros((8, 8, 3), np.uint8)])
    project.remove([0])
    project.save()
    assert main(["markup", str(project.folder)]) == 2
    assert "grab some in the capture screen" in capsys.readouterr().err


def test_convert_writes_the_bvh_of_a_marked_project(tmp_path: Path) -> None:
    folder, truth = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for frame in range(3):
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    session.flush()  # saving is debounced: on disk within a second, or at once on flush
    assert main(["convert", str(folder), "-o", str(tmp_path / "out.bvh")]) == 0
    written, from_the_screen = load(tmp_path / "out.bvh"), load(session.write_bvh()[0])
    assert written.frame_count == 3 and written.skeleton.names == from_the_screen.skeleton.names
    # The file keeps points to 1/1000 pixel, the screen reconstructs from memory: the same motion.
    assert abs(written.values - from_the_screen.values).max() < 0.1
