"""The mark-up's 3D check after an edit, on a long project, beside the whole-clip solve of the same run.

    python bench/bench_depth_check.py [--frames 1000] [--repeat 3] [--against CHECKOUT]

A project of the procedural horse (29 joints, 1 px noise, every point the user's) with
``--frames`` grabbed frames is written to a temporary folder (removed at the end) and marked
up in memory with the project's default settings (signs solved over the clip, the
least-squares refinement). After a whole-clip solve, each edit moves one point of the middle
frame and times, best of ``--repeat``:

- the instant redraw (``frame_pose``: this frame from its marks with the last solve's signs);
- the window solve the screen starts at once: a snapshot of the project, then
  ``solve_window`` (the edited frame +-30, the last solve's scale, spliced into it);
- the whole-clip solve it starts a moment later (``solve_clip``), the baseline: what the
  3D check ran after every edit before.

Then, for the answer: the share of the window's bone signs equal to the whole clip's on the
same frames, and the median difference of the bones' pixel lengths. ``--against`` a
checkout of another version of the package runs its own copy of this benchmark first, with
the same arguments, so that both sets of figures come from one run on the same machine.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup  # noqa: E402
from tui_mocap.markup_editor.depth_check import frame_pose, solve_clip, solve_window, window_rows  # noqa: E402
from tui_mocap.project import new_project  # noqa: E402
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse  # noqa: E402
from tui_mocap.video.source import SourceInfo  # noqa: E402
from tui_mocap.workflows import take_snapshot  # noqa: E402

IMAGE = (960, 540)


def horse_project(folder: Path, frames: int):
    """A project of ``frames`` small grey frames and a mark-up of the horse at 960x540."""
    view = orthographic_view(trotting_horse(frames=frames, turn_degrees=180.0), 2.0, IMAGE, HORSE_END_NAMES, length_unit=100.0)
    project = new_project(folder, SourceInfo(folder.parent / "clip", "images", *IMAGE, frames, 30.0))
    blank = np.full((IMAGE[1] // 10, IMAGE[0] // 10, 3), 90, np.uint8)
    for number in range(frames):
        project.add(number, blank)
    project.image_size = IMAGE
    markup = empty_markup(view.definition, frames)
    markup.points[:] = view.points + np.random.default_rng(0).normal(0, 1, view.points.shape)
    markup.visibility[:] = Visibility.VISIBLE
    markup.source[:] = PointSource.USER
    return project, markup


def best_of(repeat: int, function) -> tuple[float, float, object]:
    """The least wall-clock and CPU seconds of ``repeat`` calls, and the last call's answer.
    The CPU time is this process's: on cores other sessions share, it is what the call costs."""
    times, cpu, result = [], [], None
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = function()
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(times), min(cpu), result


def measure_against(checkout: Path, frames: int, repeat: int) -> None:
    """This benchmark as ``checkout`` has it, its package imported from there, printed as it
    prints."""
    script = checkout / "bench" / "bench_depth_check.py"
    if not script.is_file():
        raise SystemExit(f"{script}: no such file; --against takes a checkout of the repository")
    print(f"against {checkout.resolve()}:", flush=True)
    subprocess.run([sys.executable, str(script), "--frames", str(frames), "--repeat", str(repeat)], check=True,
                   env={**os.environ, "PYTHONPATH": str(checkout.resolve())})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--against", type=Path, help="another checkout, measured first with the same arguments")
    args = parser.parse_args()
    if args.against is not None:
        measure_against(args.against, args.frames, args.repeat)
        print(f"this checkout ({REPO}):")
    with tempfile.TemporaryDirectory(prefix="bench-depth-check-") as temp:
        project, markup = horse_project(Path(temp) / "horse.mocap", args.frames)
        joints = len(markup.skeleton.joints)
        edited = args.frames // 2
        whole_time, whole_cpu, whole = best_of(args.repeat, lambda: solve_clip(take_snapshot(project, markup)))
        last = whole.clip
        rng = np.random.default_rng(1)

        def edit_then_window():
            markup.points[edited, joints // 2] += rng.normal(0, 1, 2)  # the user moves a point
            return solve_window(take_snapshot(project, markup), edited, last)

        pose_time, _, _ = best_of(args.repeat * 10, lambda: frame_pose(markup, edited, last))
        window_time, window_cpu, window = best_of(args.repeat, edit_then_window)
        after_edit = solve_clip(take_snapshot(project, markup)).clip
    rows = window_rows(edited, args.frames)
    bones = markup.skeleton.parents >= 0
    agree = float(np.mean(window.clip.signs[rows][:, bones] == after_edit.signs[rows][:, bones]))
    lengths = np.median(np.abs(window.clip.pixel_lengths[bones] / after_edit.pixel_lengths[bones] - 1))
    print(f"3D check after an edit: {args.frames} frames x {joints} joints, the project's default settings "
          f"(best of {args.repeat})")
    print(f"  {'':<36} {'wall ms':>9} {'CPU ms':>9}")
    print(f"  {'whole-clip solve (baseline)':<36} {whole_time * 1e3:9.1f} {whole_cpu * 1e3:9.1f}")
    print(f"  {'instant redraw of the frame':<36} {pose_time * 1e3:9.2f}")
    print(f"  {'snapshot + ' + window.span + ' solve':<36} {window_time * 1e3:9.1f} {window_cpu * 1e3:9.1f}  "
          f"({window_cpu / whole_cpu:.3f}x the whole clip's CPU time; target ~100 ms)")
    print(f"  window's signs equal to the whole clip's on its frames: {agree:.1%} of {rows.stop - rows.start} x "
          f"{int(bones.sum())} bones; bone lengths {lengths:.1%} apart (median)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
