"""Wall time and peak memory of the commands that hostile files made slow, here and at another revision.

    python bench/bench_hostile_readers.py [--against REV] [--repeat N] [--bones B]

Each case is one ``tui-mocap`` command in a fresh process (``validate`` of a file with an
8 MiB line, or ``convert`` of a skeleton of B bones, default 5000), timed to its exit with
its own processor time and peak resident memory (``wait4``): on a shared machine the
processor time is the figure to compare with a bound, the wall time the one a user waits. ``--against REV`` runs the same commands with the
package of that git revision (extracted to a temporary folder) in the same run, the two
taking turns so that a busy machine slows both alike. A process that only prints
``--version`` is timed as the floor every command pays.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(REPO), str(REPO / "tests")]

from bench_formats import generated_asf  # noqa: E402

DATA = REPO / "tests" / "data"
EIGHT_MIB = 8 << 20


def _long_line(text: str, after: str) -> str:
    """``text`` with an 8 MiB line of numbers after the first line holding ``after``."""
    lines = text.split("\n")
    at = next(n for n, line in enumerate(lines) if after in line) + 1
    return "\n".join(lines[:at] + [("1.0 " * (EIGHT_MIB // 4))] + lines[at:])


def _amc_of(bones: int) -> str:
    lines = [":FULLY-SPECIFIED", ":DEGREES"]
    for frame in (1, 2):
        lines += [str(frame), "root 0 0 0 0 0 0"] + [f"b{i} 1 2 3" for i in range(1, bones + 1)]
    return "\n".join(lines) + "\n"


def write_cases(folder: Path, bones: int) -> list[tuple[str, list[str]]]:
    """The hostile files in ``folder`` and, for each case, its name and command-line arguments.
    The 8 MiB lines are numbers (``1.0 1.0 ...``; commas in the CSV) after a line of each file."""
    from tui_mocap.formats.acclaim import motion_to_acclaim
    from tui_mocap.formats.amc import format_amc
    from tui_mocap.formats.asf import format_asf
    from tui_mocap.formats.bvh import format_bvh
    from tui_mocap.synthetic import trotting_horse
    from fuzzing import generated_seeds

    horse = trotting_horse(frames=4)
    labels = next(seed for seed in generated_seeds() if seed.name == "labels.csv")  # with its SKELETON.json
    skeleton, values = motion_to_acclaim(horse)
    files = {
        "digits.bvh": format_bvh(horse).replace("CHANNELS 3", "CHANNELS " + "9" * 5000, 1),
        "long.htr": _long_line((DATA / "leg.htr").read_text(), "[Hips]"),
        "long.asf": _long_line(generated_asf(30, "tree"), ":bonedata"),
        "long.amc": _long_line(format_amc(values, skeleton), "root"),
        "long_amc.asf": format_asf(skeleton),  # the skeleton the long AMC reads
        "long.bva": _long_line((DATA / "two_segments.bva").read_text(), "INCHES"),
        "long.csv": _long_line(labels.data.decode(), "coords").replace("1.0 ", "1.0,"),
        "SKELETON.json": labels.beside["SKELETON.json"].decode(),
        "many.asf": generated_asf(bones, "tree"),
        "many.amc": _amc_of(bones),
    }
    for name, text in files.items():
        (folder / name).write_text(text)
    return [
        ("BVH, CHANNELS of 5000 digits", ["validate", "digits.bvh"]),
        ("HTR, an 8 MiB row", ["validate", "long.htr"]),
        ("ASF, an 8 MiB line", ["validate", "long.asf"]),
        ("AMC, an 8 MiB row", ["validate", "long.amc", "--skeleton", "long_amc.asf"]),
        ("BVA, an 8 MiB row", ["validate", "long.bva"]),
        ("CSV labels, an 8 MiB row", ["convert", "long.csv", "--skeleton", "SKELETON.json", "-o", "out/labels.bvh"]),
        (f"ASF of {bones} bones -> AMC", ["convert", "many.asf", "-o", "out/many.amc", "--force"]),
        (f"ASF of {bones} bones -> BVH", ["convert", "many.asf", "-o", "out/many.bvh"]),
        (f"ASF+AMC of {bones} bones -> AMC", ["convert", "many.amc", "--skeleton", "many.asf", "-o", "out/again.amc", "--force"]),
        (f"ASF+AMC of {bones} bones -> BVH", ["convert", "many.amc", "--skeleton", "many.asf", "-o", "out/again.bvh"]),
    ]


Timing = tuple[float, float, float, int]  # wall seconds, processor seconds, peak MiB, exit code


def timed(package: Path, arguments: list[str], folder: Path) -> Timing:
    """Seconds to exit, processor seconds, peak resident MiB and exit code of ``python -m tui_mocap ARGS``
    importing ``package``."""
    environment = dict(os.environ, PYTHONPATH=str(package))
    start = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-m", "tui_mocap", *arguments], cwd=folder, env=environment,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    seconds = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    return seconds, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024, child.returncode


def extracted(revision: str, into: Path) -> Path:
    """The tree of ``revision`` written under ``into`` (git archive: no worktree, no checkout)."""
    archive = into / "tree.tar"
    with archive.open("wb") as stream:
        subprocess.run(["git", "-C", str(REPO), "archive", revision], stdout=stream, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(into / "tree", filter="data")
    return into / "tree"


def medians(runs: list[Callable[[], Timing]], repeat: int) -> list[Timing]:
    """Median seconds, processor seconds and MiB of each run (and its last exit code), the runs taking turns."""
    results: list[list[Timing]] = [[] for _ in runs]
    for turn in range(repeat):
        for slot in range(len(runs)):
            index = (slot + turn) % len(runs)
            results[index].append(runs[index]())
    return [tuple(statistics.median(r[k] for r in each) for k in range(3)) + (each[-1][3],) for each in results]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--against", metavar="REV", help="also run the package of this git revision, e.g. main")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each command (default 3; medians are shown)")
    parser.add_argument("--bones", type=int, default=5000, help="bones of the big skeleton (default 5000)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="tui-mocap-bench-hostile-") as scratch:
        folder = Path(scratch) / "files"
        (folder / "out").mkdir(parents=True)
        cases = write_cases(folder, args.bones)
        packages = [("here", REPO)]
        if args.against:
            packages.append((args.against, extracted(args.against, Path(scratch))))
        floor = [lambda p=p: timed(p, ["--version"], folder) for _, p in packages]
        runs = floor + [lambda p=p, a=a: timed(p, a, folder) for _, a in cases for _, p in packages]
        results = medians(runs, args.repeat)
    width = max(len(name) for name, _ in cases)
    header = f"{'case':<{width}}" + "".join(f"  {label + ' s':>10} {'cpu s':>6} {'MiB':>5} {'exit':>4}" for label, _ in packages)
    if args.against:
        header += f"  {'cpu ratio':>9}"
    print(header)
    rows = [("start-up (--version)", results[:len(packages)])]
    rows += [(name, results[len(packages) * (1 + n):len(packages) * (2 + n)]) for n, (name, _) in enumerate(cases)]
    for name, measured in rows:
        line = f"{name:<{width}}" + "".join(f"  {s:>10.2f} {cpu:>6.2f} {mib:>5.0f} {code:>4}" for s, cpu, mib, code in measured)
        if args.against:
            line += f"  {measured[0][1] / measured[1][1]:>9.2f}"
        print(line)
    print(f"medians of {args.repeat} runs; cpu ratio = here / {args.against}" if args.against else f"medians of {args.repeat} runs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
