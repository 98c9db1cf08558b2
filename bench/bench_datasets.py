"""Dataset runs: ``validate``/``convert`` over N copies of the corpus, 1 vs 2 processes, against a plain loop.

    python bench/bench_datasets.py [--copies 4] [--repeat 5] [--jobs 2]
    python bench/bench_datasets.py --labels [--frames 300] [--repeat 3] [--jobs 2]

The corpus's motion folders (asfamc, bvh, peers) are copied N times into a temporary folder
(removed at the end; nothing is written into the repository). Each round times, taking turns:

- the plain loop: ``load(path)`` for every file the run finds, in this process (the floor:
  no records, no processes, no interpreter start);
- ``tui-mocap validate COPIES --jobs 1`` and ``--jobs J``, as a user runs them (a fresh
  interpreter each time, output to /dev/null);
- ``tui-mocap convert COPIES -o OUT --format bvh --jobs 1`` and ``--jobs J``;
- the control: a pure-Python loop of about 1 CPU second in one process, and split over J
  processes. Its ratio is what the machine gives J processes at the time (1/J on free cores;
  near 1 while other sessions keep the cores busy).

``--labels`` times a folder of eight DeepLabCut CSVs instead: LAFAN1 and CMU takes (17
points) projected to 2D from two sides (1280x720, 1 px noise), written by code with their
skeleton.json beside them, converted with ``tui-mocap convert LABELS -o OUT --smoothing 3
--jobs 1`` and ``--jobs J``, taking turns with the same control.

It prints the median seconds, files per second, the time against the plain loop, and the CPU
seconds spent (this process and its children: the work, whatever else shares the cores), then
the J-process time as a fraction of the 1-process time; exits 1 if validate's fraction is above
``--target`` (default 0.6). On a shared machine the load average is printed too: with other
work on the cores, J processes cannot gain much.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from tui_mocap import load  # noqa: E402
from tui_mocap.datasets import find_motion_files  # noqa: E402
from tui_mocap.motion_files import motion_extensions  # noqa: E402

CORPUS = REPO.parent / "shared" / "corpus"
MOTION_FOLDERS = ("asfamc", "bvh", "peers")


def copy_corpus(into: Path, copies: int) -> Path:
    root = into / "dataset"
    for n in range(copies):
        for folder in MOTION_FOLDERS:
            shutil.copytree(CORPUS / folder, root / f"copy{n}" / folder)
    return root


def cpu_seconds() -> float:
    """User + system time of this process and of the finished children (the CLI runs and
    their workers): the work done, whatever else shares the cores."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def autogroup_note() -> str:
    """Linux's autogroup shares the cores between sessions, not processes: while other
    sessions are busy, the J processes of this one get no more CPU time than one would."""
    try:
        enabled = Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1"
    except OSError:
        return ""
    return "; the kernel shares the cores between sessions (autogroup), so with other sessions busy J processes gain little" if enabled else ""


SPIN = "import sys\nn = int(sys.argv[1])\nwhile n: n -= 1"


def spin(processes: int, total: int) -> None:
    """The control: ``total`` steps of a pure-Python loop shared by ``processes`` processes.
    Its 2-process / 1-process ratio is the most that the machine gives two processes now."""
    running = [subprocess.Popen([sys.executable, "-c", SPIN, str(total // processes)]) for _ in range(processes)]
    for process in running:
        process.wait()


def tui_mocap(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "tui_mocap", *args], cwd=REPO, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, check=False)


def calibrate_spin(seconds: float = 1.0) -> int:
    """Steps of the control loop that take about ``seconds`` of CPU time in one process."""
    steps = 2_000_000
    start = cpu_seconds()
    spin(1, steps)
    return int(steps * seconds / max(cpu_seconds() - start, 1e-3))


def timed_rounds(actions: dict[str, Callable[[], None]], repeat: int) -> tuple[dict[str, float], dict[str, float]]:
    """Median wall and CPU seconds of each action over ``repeat`` rounds, after one warm-up
    run each; a different action goes first each round."""
    names = list(actions)
    for action in actions.values():
        action()  # warm the file cache
    times: dict[str, list[float]] = {name: [] for name in names}
    cpu: dict[str, list[float]] = {name: [] for name in names}
    for round_ in range(repeat):
        for slot in range(len(names)):
            name = names[(slot + round_) % len(names)]
            cpu_start = cpu_seconds()
            start = time.perf_counter()
            actions[name]()
            times[name].append(time.perf_counter() - start)
            cpu[name].append(cpu_seconds() - cpu_start)
    return ({name: statistics.median(t) for name, t in times.items()},
            {name: statistics.median(t) for name, t in cpu.items()})


# (file in the corpus, the 17 points marked): the LAFAN1 and CMU takes of bench_depth.py
LABEL_CLIPS = (("bvh/human/lafan1/Lafan1_example.bvh", "LAFAN"), ("bvh/human/lafan1/ground2_subject2.bvh", "LAFAN"),
               ("bvh/human/cmu/01_01.bvh", "CMU"), ("bvh/human/cmu/01_03.bvh", "CMU"))
LABEL_AZIMUTHS = (30.0, 120.0)


def write_label_files(into: Path, frames: int) -> list[Path]:
    """Eight DeepLabCut CSVs, one folder per take with its skeleton.json: each take's first
    ``frames`` frames at 30 fps seen from two sides."""
    sys.path.insert(0, str(REPO / "bench"))
    import numpy as np

    import bench_depth
    from tui_mocap.annotation.skeleton_json import write_skeleton
    from tui_mocap.formats.dlc_csv import format_dlc_csv
    from tui_mocap.reconstruction.camera_model import CameraModel
    from tui_mocap.synthetic.camera_view import camera_view, marked_definition

    written = []
    noise = np.random.default_rng(0)
    for name, points in LABEL_CLIPS:
        motion = load(CORPUS / name)
        step = max(int(round(1 / (30 * motion.frame_time))), 1)
        definition, world = marked_definition(motion, getattr(bench_depth, points), bench_depth.HUMAN_BENDS)
        world = world[: frames * step : step]
        folder = into / Path(name).stem
        folder.mkdir(parents=True)
        write_skeleton(definition, folder / "skeleton.json")
        for azimuth in LABEL_AZIMUTHS:
            view = camera_view(definition, world, azimuth, 0.0, CameraModel())
            seen = view.points + noise.normal(0, 1.0, view.points.shape)
            path = folder / f"{Path(name).stem}_{azimuth:g}.csv"
            path.write_text(format_dlc_csv(list(definition.names), seen, np.ones(seen.shape[:2]),
                                           [str(i) for i in range(len(seen))]))
            written.append(path)
    return written


def labels_main(args: argparse.Namespace) -> int:
    missing = [name for name, _ in LABEL_CLIPS if not (CORPUS / name).is_file()]
    if missing:
        print(f"corpus takes {', '.join(missing)} not found under {CORPUS}", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="bench-labels-") as temp:
        files = write_label_files(Path(temp) / "labels", args.frames)
        out = Path(temp) / "out"
        frames = sum(len(f.read_text().splitlines()) - 3 for f in files)
        print(f"{len(files)} label files, {frames} frames in all, 17 points; {os.cpu_count()} cores; "
              f"{args.repeat} rounds, medians; load average {os.getloadavg()[0]:.1f} at the start")

        def convert(jobs: int) -> Callable[[], None]:
            def run() -> None:
                shutil.rmtree(out, ignore_errors=True)
                tui_mocap("convert", str(Path(temp) / "labels"), "-o", str(out), "--smoothing", "3", "--jobs", str(jobs))
                if len(list(out.rglob("*.bvh"))) != len(files):
                    raise SystemExit(f"convert --jobs {jobs} did not write every file")
            return run

        J = str(args.jobs)
        steps = calibrate_spin()
        names = ["control: CPU loop, 1 process", f"control: CPU loop, {J} processes", "convert labels --jobs 1",
                 f"convert labels --jobs {J}"]
        actions = dict(zip(names, (lambda: spin(1, steps), lambda: spin(args.jobs, steps), convert(1), convert(args.jobs))))
        median, median_cpu = timed_rounds(actions, args.repeat)
    print(f"load average {os.getloadavg()[0]:.1f} at the end{autogroup_note()}")
    width = max(map(len, names))
    print(f"{'run':<{width}}  {'seconds':>8}  {'files/s':>8}  {'CPU s':>6}")
    for name in names:
        pace = "-" if name.startswith("control") else f"{len(files) / median[name]:.2f}"
        print(f"{name:<{width}}  {median[name]:8.2f}  {pace:>8}  {median_cpu[name]:6.2f}")
    control = median[names[1]] / median[names[0]]
    fraction = median[names[3]] / median[names[2]]
    print(f"control: a CPU loop split over {J} processes takes {control:.2f}x the time of 1 process "
          f"({1 / args.jobs:.2f} on free cores)")
    print(f"convert labels: --jobs {J} takes {fraction:.2f}x the time of --jobs 1; {fraction / control:.2f}x the control's ratio")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=4)
    parser.add_argument("--repeat", type=int, default=None, help="rounds (default 5; 3 with --labels)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--target", type=float, default=0.6, help="largest acceptable J-process / 1-process time")
    parser.add_argument("--labels", action="store_true", help="time a folder of 8 DeepLabCut CSVs instead of the corpus")
    parser.add_argument("--frames", type=int, default=300, help="--labels: frames per label file (at 30 fps)")
    args = parser.parse_args()
    if args.labels:
        args.repeat = args.repeat or 3
        return labels_main(args)
    args.repeat = args.repeat or 5
    if not all((CORPUS / f).is_dir() for f in MOTION_FOLDERS):
        print(f"corpus folders {', '.join(MOTION_FOLDERS)} not found under {CORPUS}", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="bench-datasets-") as temp:
        data = copy_corpus(Path(temp), args.copies)
        out = Path(temp) / "out"
        tasks = find_motion_files([data], motion_extensions(standalone=True))
        size = sum(t.source.stat().st_size for t in tasks)
        print(f"{len(tasks)} files ({size / 1e6:.1f} MB) in {args.copies} copies of the corpus; "
              f"{os.cpu_count()} cores; {args.repeat} rounds, medians; load average {os.getloadavg()[0]:.1f} at the start")

        def plain_loop() -> None:
            for task in tasks:
                load(task.source)

        def convert(jobs: int):
            def run() -> None:
                shutil.rmtree(out, ignore_errors=True)
                tui_mocap("convert", str(data), "-o", str(out), "--format", "bvh", "--jobs", str(jobs))
            return run

        J = str(args.jobs)
        steps = calibrate_spin()
        actions = {
            "plain loop, load() per file (baseline)": plain_loop,
            "control: CPU loop, 1 process": lambda: spin(1, steps),
            f"control: CPU loop, {J} processes": lambda: spin(args.jobs, steps),
            "validate --jobs 1": lambda: tui_mocap("validate", str(data), "--jobs", "1"),
            f"validate --jobs {J}": lambda: tui_mocap("validate", str(data), "--jobs", J),
            "convert --format bvh --jobs 1": convert(1),
            f"convert --format bvh --jobs {J}": convert(args.jobs),
        }
        names = list(actions)
        median, median_cpu = timed_rounds(actions, args.repeat)
    print(f"load average {os.getloadavg()[0]:.1f} at the end{autogroup_note()}")
    width = max(map(len, names))
    print(f"{'run':<{width}}  {'seconds':>8}  {'files/s':>8}  {'/ loop':>6}  {'CPU s':>6}")
    for name in names:
        per_file = ("-", "-") if name.startswith("control") else (
            f"{len(tasks) / median[name]:.1f}", f"{median[name] / median[names[0]]:.2f}")
        print(f"{name:<{width}}  {median[name]:8.2f}  {per_file[0]:>8}  {per_file[1]:>6}  {median_cpu[name]:6.2f}")
    control = median[f"control: CPU loop, {J} processes"] / median["control: CPU loop, 1 process"]
    print(f"control: a CPU loop split over {J} processes takes {control:.2f}x the time of 1 process "
          f"(the best any run can do on this machine now; {1 / args.jobs:.2f} on free cores)")
    fractions = {what: median[f"{what} --jobs {J}"] / median[f"{what} --jobs 1"]
                 for what in ("validate", "convert --format bvh")}
    for what, fraction in fractions.items():
        print(f"{what}: --jobs {J} takes {fraction:.2f}x the time of --jobs 1 (target <= {args.target}); "
              f"{fraction / control:.2f}x the control's ratio")
    return 0 if fractions["validate"] <= args.target else 1


if __name__ == "__main__":
    raise SystemExit(main())
