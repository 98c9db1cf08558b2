"""BVH parse peak memory and time against numpy's own parse of the same text, before/after in one run.

    python bench/bench_parse_memory.py [--repeat N] [--against CHECKOUT] [--quick]

Files: LAFAN1 (../shared/corpus) tiled 1x to 16x (its frames repeated), CMU 01_03, and
generated skeletons of 22, 200 and 2000 joints (a chain, about 1M joint-frames each). Each
file is measured in a fresh child process per checkout (this one, and ``--against`` another
checkout such as ``git worktree add /tmp/before main``):

- peak: ``tracemalloc`` peak of ``tui_mocap.load(path)``, as a ratio to the file's size;
- rss: the peak resident size (``VmHWM``; ``ru_maxrss`` where there is no /proc) of a child that
  loads, less that of a control child that only warmed up: what the system sees;
- time: median CPU seconds (``time.process_time``: on a shared machine wall time measures the
  other processes too) of ``load`` against ``numpy.fromstring`` of the motion text already in
  memory (the floor), interleaved; ns per joint-frame beside it.

The floor's own peak is ``numpy.fromstring`` of the file's motion text read as a string.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT.parent / "shared" / "corpus"
LAFAN1 = CORPUS / "bvh/human/lafan1/ground2_subject2.bvh"
CMU = CORPUS / "bvh/human/cmu/01_03.bvh"

# Run in the child with the checkout's tui_mocap first on the path; prints one JSON line.
CHILD = r'''
import json, resource, statistics, sys, time, tracemalloc
import numpy as np
import tui_mocap
path, repeat, what = sys.argv[1], int(sys.argv[2]), sys.argv[3]

def motion_text(path):
    text = open(path).read()
    return text[text.index("Frame Time"):].split("\n", 1)[1]

def floor_peak():
    return np.fromstring(motion_text(path), sep=" ")

def warm_up():
    """Load a one-frame copy first: the reader's imports are not the load's memory."""
    import os, tempfile
    lines = []
    with open(path) as file:
        for line in file:
            if line.strip().upper() == "MOTION":
                break
            lines.append(line)
    head = "".join(lines)
    folder = tempfile.mkdtemp()
    small = os.path.join(folder, "small.bvh")
    with open(small, "w") as file:
        file.write(head + "MOTION\nFrames: 0\nFrame Time: 0.1\n")
    tui_mocap.load(small)

warm_up()
np.fromstring("1 2", sep=" ")

def high_water_kib():
    """The process's peak resident size: VmHWM, which starts afresh at exec, where ru_maxrss
    (its fallback) keeps the forking parent's size across it on Linux."""
    try:
        with open("/proc/self/status") as status:
            return next(int(line.split()[1]) for line in status if line.startswith("VmHWM:"))
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

# Whole-process high-water marks: a load, numpy's parse, and a control that only warmed up.
if what in ("rss", "floor_rss", "control_rss"):
    {"rss": lambda: tui_mocap.load(path), "floor_rss": floor_peak, "control_rss": lambda: None}[what]()
    print(json.dumps({what + "_kib": high_water_kib()}))
else:
    tui_mocap.load(path)  # imports the reader before tracing
    tracemalloc.start()
    motion = tui_mocap.load(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    tracemalloc.start()
    floor_peak()
    floor = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    text = motion_text(path)
    actions = {"load": lambda: tui_mocap.load(path), "floor": lambda: np.fromstring(text, sep=" ")}
    runs = {name: [float("nan")] if repeat == 0 else [] for name in actions}
    for turn in range(repeat):
        for name in (list(actions) if turn % 2 == 0 else list(actions)[::-1]):
            start = time.process_time()
            actions[name]()
            runs[name].append(time.process_time() - start)
    print(json.dumps({"peak": peak, "floor_peak": floor, "load_s": statistics.median(runs["load"]),
                      "floor_s": statistics.median(runs["floor"]), "joint_frames": motion.values.shape[0] * len(motion.skeleton.joints)}))
'''


def measure(checkout: Path, path: Path, repeat: int) -> dict[str, float]:
    environment = dict(os.environ, PYTHONPATH=str(checkout))
    result: dict[str, float] = {}
    for what in ("time", "rss", "floor_rss", "control_rss"):
        done = subprocess.run([sys.executable, "-c", CHILD, str(path), str(repeat), what], env=environment,
                              capture_output=True, text=True, check=True, cwd=checkout)
        result |= json.loads(done.stdout.strip().splitlines()[-1])
    for what in ("rss", "floor_rss"):
        result[what + "_kib"] -= result["control_rss_kib"]
    return result


def tiled(source: Path, times: int, folder: Path) -> Path:
    """``source`` with its frames repeated ``times`` times (the header's frame count to match)."""
    text = source.read_text()
    head, rest = text.split("Frames:", 1)
    _, after = rest.split("\n", 1)
    time_line, frames = after.split("\n", 1)
    count = sum(1 for line in frames.splitlines() if line.strip())
    frames = frames if frames.endswith("\n") else frames + "\n"
    path = folder / f"{source.stem}_x{times}.bvh"
    path.write_text(f"{head}Frames: {count * times}\n{time_line}\n{frames * times}")
    return path


def generated_file(joint_count: int, folder: Path) -> Path:
    from bench_bvh import generated  # the skeletons bench_bvh times FK on

    from tui_mocap.formats.bvh import format_bvh

    path = folder / f"chain_{joint_count}.bvh"
    path.write_text(format_bvh(generated(joint_count, "deep"), precision=4))
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per file (0: memory only)")
    parser.add_argument("--against", type=Path, help="another checkout measured the same way (e.g. /tmp/before)")
    parser.add_argument("--quick", action="store_true", help="1x, 4x LAFAN1 and 22, 2000 joints only")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / "bench"))
    checkouts = {"this": ROOT} | ({"against": args.against.resolve()} if args.against else {})
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="tui-mocap-parse-memory-") as scratch:
        folder = Path(scratch)
        files: list[tuple[str, Path]] = []
        if LAFAN1.exists():
            files += [(f"LAFAN1 x{k}", tiled(LAFAN1, k, folder)) for k in ((1, 4) if args.quick else (1, 2, 4, 8, 16))]
        if CMU.exists() and not args.quick:
            files.append(("CMU 01_03", CMU))
        files += [(f"{n} joints", generated_file(n, folder)) for n in ((22, 2000) if args.quick else (22, 200, 2000))]
        print(f"{'file':13s} {'MB':>6s} {'checkout':8s} {'peak/file':>9s} {'rss/file':>8s} {'load/floor':>10s} "
              f"{'ns/joint-frame':>14s} {'floor peak/file':>15s} {'floor rss/file':>14s}")
        for label, path in files:
            size = path.stat().st_size
            for name, checkout in checkouts.items():
                m = measure(checkout, path, args.repeat)
                print(f"{label:13s} {size / 1e6:6.1f} {name:8s} {m['peak'] / size:9.2f} {m['rss_kib'] * 1024 / size:8.2f} "
                      f"{m['load_s'] / m['floor_s']:10.3f} {m['load_s'] * 1e9 / m['joint_frames']:14.1f} "
                      f"{m['floor_peak'] / size:15.2f} {m['floor_rss_kib'] * 1024 / size:14.2f}")
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
