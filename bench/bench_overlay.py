"""The overlay's render rate: frames a second of ``render PROJECT --overlay``, against copying
the same frames to the same kind of file without drawing, measured in the same run.

    python bench/bench_overlay.py [--frames N] [--size WxH] [--repeat R]

The project is the procedural horse filmed by a hand-held camera (``tui_mocap.synthetic``),
every point marked, reconstructed with the camera's motion taken out (computed once, before
timing). Rows: the drawing alone (marks, reprojection, turned view, caption) per frame, and
each output file end to end (reading the grabbed frames, drawing, encoding); the baseline
reads the same frames and encodes them unchanged. Medians of R runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from statistics import median

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup  # noqa: E402
from tui_mocap.project import load_project, new_project  # noqa: E402
from tui_mocap.synthetic import trotting_horse  # noqa: E402
from tui_mocap.synthetic.handheld import handheld_clip  # noqa: E402
from tui_mocap.video.source import SourceInfo  # noqa: E402
from tui_mocap.workflows import reconstruct_project  # noqa: E402
from tui_mocap.workflows.overlay_check import OverlayPictures, overlay_check, read_rgb  # noqa: E402


def marked_clip_project(folder: Path, frames: int, size: tuple[int, int]) -> Path:
    """A project of a hand-held horse clip (a video source), every point marked by the user."""
    import cv2

    clip = handheld_clip(trotting_horse(frames=frames), size=size, seed=2)
    video = folder / "clip.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"FFV1"), 30.0, size)
    for frame in clip.frames:
        writer.write(frame)
    writer.release()
    project = new_project(folder / "clip.mocap", SourceInfo(video, "video", size[0], size[1], frames, 30.0))
    for row, frame in enumerate(clip.frames):
        project.add(row, frame)
    project.save()
    markup = empty_markup(clip.definition, frames)
    markup.points[:] = clip.points
    markup.visibility[:] = Visibility.VISIBLE
    markup.source[:] = PointSource.USER
    project.store_markup(markup)
    project.save()
    return project.folder


def copy_frames(frame_files: list[Path], output: Path, seconds: float) -> int:
    """The baseline: the same frames read and encoded as they are."""
    from tui_mocap.render.picture_files import _write_gif, _write_mp4

    images = (read_rgb(path) for path in frame_files)
    if output.suffix == ".gif":
        return _write_gif(output, images, seconds, len(frame_files))
    first = read_rgb(frame_files[0])
    return _write_mp4(output, images, seconds, (first.shape[1], first.shape[0]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    from tui_mocap.cli.overlay_commands import write_overlay

    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="tui-mocap-overlay-") as scratch:
        folder = marked_clip_project(Path(scratch), args.frames, size)
        project = load_project(folder)
        outcome = reconstruct_project(project)  # follows the camera once; the cache keeps it
        files = [project.folder / frame.file for frame in project.frames]
        check = overlay_check(outcome)
        print(f"{args.frames} frames at {size[0]}x{size[1]}, camera motion taken out: {outcome.steady.applied}, "
              f"reprojection error median {np.nanmedian(check.errors):.3f} px, max {np.nanmax(check.errors):.3f} px")
        images = [read_rgb(path) for path in files]
        pictures = OverlayPictures(check)
        runs: dict[str, list[float]] = {}

        def timed(name: str, action) -> None:
            start = time.perf_counter()
            action()
            runs.setdefault(name, []).append(time.perf_counter() - start)

        out = Path(scratch)
        for _ in range(args.repeat):
            timed("drawing only", lambda: [pictures.picture(row, image) for row, image in enumerate(images)])
            for suffix in (".mp4", ".gif"):
                timed(f"overlay {suffix}", lambda: write_overlay(outcome, files, out / f"o{suffix}", None, 1 / 30))
                timed(f"copy {suffix}", lambda: copy_frames(files, out / f"c{suffix}", 1 / 30))
            timed("overlay .png (12-frame sheet)", lambda: write_overlay(outcome, files, out / "o.png", None, 1 / 30))
        project.close()
    print(f"{'':34s} {'frames/s':>9s} {'ms/frame':>9s} {'vs copy':>8s}")
    for name, times in runs.items():
        frames = 12 if name.endswith("sheet)") else args.frames
        seconds = median(times)
        copy = runs.get(name.replace("overlay", "copy"))
        ratio = f"{seconds / median(copy):7.2f}x" if copy and name.startswith("overlay") else ""
        print(f"  {name:32s} {frames / seconds:9.1f} {1000 * seconds / frames:9.2f} {ratio:>8s}")
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
