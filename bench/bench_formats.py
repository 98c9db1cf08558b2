"""Parse time of the CMU take 01_01 as ASF/AMC next to the BVH reader on the same take as BVH.

    python bench/bench_formats.py [--repeat N]

Both files hold the same 2751-frame capture (the BVH adds a rest frame). Times are medians of
N runs in this process, the readers taking turns. The baseline of each file is its numpy
floor: ``np.fromstring`` of just its numbers (the BVH's motion lines; the AMC's values and
frame numbers with the bone names taken out beforehand), the least any reader can cost.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from tui_mocap.formats.acclaim import acclaim_to_motion  # noqa: E402
from tui_mocap.formats.amc import parse_amc, read_amc  # noqa: E402
from tui_mocap.formats.asf import read_asf_skeleton  # noqa: E402
from tui_mocap.formats.bvh import read_bvh  # noqa: E402
from tui_mocap.formats.text import read_text  # noqa: E402

import numpy as np  # noqa: E402

CORPUS = REPO.parent / "shared" / "corpus"
AMC = CORPUS / "asfamc" / "cmu" / "01_01.amc"
ASF = CORPUS / "asfamc" / "cmu" / "01.asf"
BVH = CORPUS / "bvh" / "human" / "cmu" / "01_01.bvh"


def interleaved_medians(actions: list, repeat: int) -> list[float]:
    """Median seconds of each action, the actions taking turns so that a busy machine slows all alike."""
    for action in actions:
        action()  # warm the file cache and imports
    times: list[list[float]] = [[] for _ in actions]
    for run in range(repeat):
        for slot in range(len(actions)):
            index = (slot + run) % len(actions)
            start = time.perf_counter()
            actions[index]()
            times[index].append(time.perf_counter() - start)
    return [statistics.median(t) for t in times]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    missing = [p for p in (AMC, ASF, BVH) if not p.exists()]
    if missing:
        print(f"corpus files not found: {', '.join(map(str, missing))}", file=sys.stderr)
        return 1
    skeleton = read_asf_skeleton(ASF)
    text = read_text(AMC)
    values = parse_amc(text, skeleton)
    amc_numbers = re.sub(r"(?m)^[A-Za-z_:#].*$", lambda m: " ".join(m.group().split()[1:]) if not m.group().startswith((":", "#")) else "", text)
    bvh_text = BVH.read_text()
    bvh_numbers = bvh_text[bvh_text.index("Frame Time"):].split("\n", 1)[1]
    rows = [
        ("numpy floor: fromstring of 01_01.bvh's motion", BVH, lambda: np.fromstring(bvh_numbers, sep=" ")),
        ("numpy floor: fromstring of 01_01.amc's numbers", AMC, lambda: np.fromstring(amc_numbers, sep=" ")),
        ("BVH reader, 01_01.bvh", BVH, lambda: read_bvh(BVH)),
        ("AMC reader, 01_01.amc (+ 01.asf), to Motion", AMC, lambda: read_amc(AMC)),
        ("  of which: AMC text to per-bone arrays", AMC, lambda: parse_amc(text, skeleton)),
        ("  of which: ASF/AMC kinematics to BVH-style channels", AMC, lambda: acclaim_to_motion(skeleton, values)),
    ]
    medians = interleaved_medians([action for _, _, action in rows], args.repeat)
    floors = {BVH: medians[0], AMC: medians[1]}
    print(f"median of {args.repeat} interleaved runs; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"{'what':52s} {'size':>8s} {'seconds':>9s} {'x floor':>8s} {'x BVH':>7s}")
    for (label, path, _), seconds in zip(rows, medians):
        print(f"{label:52s} {path.stat().st_size / 1e6:7.2f}M {seconds:9.4f} {seconds / floors[path]:8.2f} {seconds / medians[2]:7.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
