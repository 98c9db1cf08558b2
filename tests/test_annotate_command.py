from pathlib import Path

import pytest
from videos import write_video

import tui_mocap.ui.annotate as annotate_ui
from tui_mocap.cli import main
from tui_mocap.project import load_project


@pytest.fixture
def opened(monkeypatch) -> list:
    """Stand in for the terminal UI: record what annotate would open."""
    calls = []

    def fake_run(source, project) -> int:
        calls.append((source.info.path, project.folder, list(project.indices)))
        project.save()
        source.close()
        return 0

    monkeypatch.setattr(annotate_ui, "run_capture", fake_run)
    return calls


def test_annotate_a_video_makes_name_mocap_in_the_working_folder(tmp_path: Path, monkeypatch, opened) -> None:
    video = write_video(tmp_path / "trot.avi", count=8)
    monkeypatch.chdir(tmp_path)
    assert main(["annotate", str(video)]) == 0
    assert opened == [(video, tmp_path / "trot.mocap", [])]
    assert load_project(tmp_path / "trot.mocap").source.frame_count == 8


def test_annotate_resumes_a_project_folder(tmp_path: Path, opened) -> None:
    video = write_video(tmp_path / "trot.avi", count=8)
    assert main(["extract", str(video), "-o", str(tmp_path / "p.mocap"), "--step", "4"]) == 0
    assert main(["annotate", str(tmp_path / "p.mocap")]) == 0
    assert opened[-1] == (video.resolve(), tmp_path / "p.mocap", [0, 4])


@pytest.mark.parametrize(
    ("arguments", "code", "message"),
    [
        (lambda d: [str(d / "gone.mp4")], 1, "gone.mp4:0:0: error: no such file"),
        (lambda d: [str(d / "p.mocap"), "-o", str(d / "q.mocap")], 2, "already a project folder"),
        (lambda d: [str(d / "trot.avi"), "-o", str(d / "busy")], 1, "holds no project.json"),
    ],
)
def test_annotate_errors(tmp_path: Path, capsys, opened, arguments, code, message) -> None:
    video = write_video(tmp_path / "trot.avi", count=8)
    assert main(["extract", str(video), "-o", str(tmp_path / "p.mocap"), "--count", "2"]) == 0
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("someone's files")
    assert main(["annotate", *arguments(tmp_path)]) == code
    assert message in capsys.readouterr().err
    assert opened == []


def test_annotate_a_project_whose_source_moved_opens_its_saved_frames(tmp_path: Path, capsys, opened) -> None:
    video = write_video(tmp_path / "trot.avi", count=8)
    assert main(["extract", str(video), "-o", str(tmp_path / "p.mocap"), "--count", "2"]) == 0
    video.unlink()
    assert main(["annotate", str(tmp_path / "p.mocap")]) == 0
    assert opened[-1][2] == [0, 7]


def test_annotate_an_empty_project_whose_source_moved_says_so(tmp_path: Path, capsys, opened) -> None:
    video = write_video(tmp_path / "trot.avi", count=8)
    assert main(["extract", str(video), "-o", str(tmp_path / "p.mocap"), "--count", "2"]) == 0
    project = load_project(tmp_path / "p.mocap")
    project.remove(project.indices)
    project.save()
    video.unlink()
    assert main(["annotate", str(tmp_path / "p.mocap")]) == 1
    error = capsys.readouterr().err
    assert "project.json: error: cannot open the project's source" in error and "trot.avi" in error
