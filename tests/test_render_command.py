"""``tui-mocap render``: PNG, GIF and MP4 files that other programs can open."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image

from tui_mocap.cli import main
from tui_mocap.render.picture_files import render_motion
from tui_mocap.synthetic import trotting_horse


def test_png_is_the_first_frame_of_the_range(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "horse.png"
    assert main(["render", "--demo", "-o", str(out), "--frames", "5:9", "--size", "160x120", "--view", "side"]) == 0
    image = np.asarray(Image.open(out).convert("RGB"))
    assert image.shape == (120, 160, 3)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 3  # background plus bones, joints and grid
    assert "1 frame, 160x120" in capsys.readouterr().out


def test_gif_keeps_the_clip_rate(tmp_path: Path) -> None:
    motion = trotting_horse(frames=12, fps=30.0)
    out = tmp_path / "horse.gif"
    assert render_motion(motion, out, size=(96, 64)) == 12
    with Image.open(out) as gif:
        assert gif.n_frames == 12
        assert gif.info["duration"] in (30, 40)  # 1/30 s in GIF's hundredths


def test_mp4_thins_a_120_fps_clip_to_60(tmp_path: Path) -> None:
    motion = trotting_horse(frames=20, fps=120.0)
    out = tmp_path / "horse.mp4"
    assert render_motion(motion, out, slice(0, 20), "top", (96, 64)) == 10
    video = cv2.VideoCapture(str(out))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == 10
    assert video.get(cv2.CAP_PROP_FPS) == pytest.approx(60.0)
    video.release()


@pytest.mark.parametrize("arguments", [["-o", "x.jpg"], ["-o", "x.png", "--size", "big"], ["-o", "x.png", "--frames", "9:2"], []])
def test_bad_arguments_are_usage_errors(arguments: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stopped:
        code = main(["render", "--demo", *arguments])
        raise SystemExit(code)
    assert stopped.value.code == 2
    assert not list(tmp_path.iterdir())


def test_a_broken_file_gives_a_located_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    broken = tmp_path / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT hip\n{\n  OFFSET 0 zero 0\n")
    assert main(["render", str(broken), "-o", str(tmp_path / "x.png")]) == 1
    assert capsys.readouterr().err.startswith(f"{broken}:4:")
