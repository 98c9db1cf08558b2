"""Dataset runs: ``validate``/``convert`` over N copies of the corpus, 1 vs 2 processes, against a plain loop.

    python bench/bench_datasets.py [--copies 4] [--repeat 5] [--jobs 2]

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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=4)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--target", type=float, default=0.6, help="largest acceptable J-process / 1-process time")
    args = parser.parse_args()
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
        for action in actions.values():
            action()  # warm the file cache
        times: dict[str, list[float]] = {name: [] for name in names}
        cpu: dict[str, list[float]] = {name: [] for name in names}
        for round_ in range(args.repeat):
            for slot in range(len(names)):
                name = names[(slot + round_) % len(names)]  # a different one goes first each round
                cpu_start = cpu_seconds()
                start = time.perf_counter()
                actions[name]()
                times[name].append(time.perf_counter() - start)
                cpu[name].append(cpu_seconds() - cpu_start)
        median = {name: statistics.median(t) for name, t in times.items()}
        median_cpu = {name: statistics.median(t) for name, t in cpu.items()}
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
