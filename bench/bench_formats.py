"""Parse time of the CMU take 01_01 as ASF/AMC next to the BVH reader on the same take as BVH.

    python bench/bench_formats.py [--repeat N] [--bones 1000,12000]

Both files hold the same 2751-frame capture (the BVH adds a rest frame). Times are medians of
N runs in this process, the readers taking turns. The baseline of each file is its numpy
floor: ``np.fromstring`` of just its numbers (the BVH's motion lines; the AMC's values and
frame numbers with the bone names taken out beforehand), the least any reader can cost.

Then ASF and HTR files of 1,000 and 12,000 generated bones (a binary tree and a chain):
reading time per bone should not grow with the bone count.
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
from tui_mocap.formats.asf import parse_asf  # noqa: E402
from tui_mocap.formats.bvh import read_bvh  # noqa: E402
from tui_mocap.formats.htr import parse_htr  # noqa: E402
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


def generated_asf(bones: int, shape: str) -> str:
    """An ASF of ``bones`` bones with 3 rotational dofs and limits, as a binary ``tree`` or a ``chain``."""
    lines = [":version 1.10", ":name generated", ":units", "  length 1.0", "  angle deg", ":root", "  order TX TY TZ RX RY RZ",
             "  axis XYZ", "  position 0 0 0", "  orientation 0 0 0", ":bonedata"]
    for i in range(1, bones + 1):
        lines += ["  begin", f"    id {i}", f"    name b{i}", "    direction 0 1 0", "    length 1.5", f"    axis 0 0 {i % 30} XYZ",
                  "    dof rx ry rz", "    limits (-180 180)", "           (-180 180)", "           (-180 180)", "  end"]
    children: dict[str, list[str]] = {}
    for i in range(1, bones + 1):
        parent = "root" if i == 1 else f"b{i - 1}" if shape == "chain" else f"b{i // 2}"
        children.setdefault(parent, []).append(f"b{i}")
    lines += [":hierarchy", "  begin"] + [f"    {parent} {' '.join(kids)}" for parent, kids in children.items()] + ["  end", ""]
    return "\n".join(lines)


def generated_htr(segments: int, shape: str, frames: int = 2) -> str:
    """An HTR of ``segments`` segments, each with a base rotation, as a binary ``tree`` or a ``chain``."""
    lines = ["[Header]", "FileType htr", "DataType HTRS", "FileVersion 1", f"NumSegments {segments}", f"NumFrames {frames}",
             "DataFrameRate 60", "EulerRotationOrder ZYX", "CalibrationUnits mm", "RotationUnits Degrees", "GlobalAxisofGravity Y",
             "BoneLengthAxis Y", "ScaleFactor 1.0", "[SegmentNames&Hierarchy]"]
    lines += [f"s{i} {'GLOBAL' if i == 1 else f's{i - 1}' if shape == 'chain' else f's{i // 2}'}" for i in range(1, segments + 1)]
    lines += ["[BasePosition]"] + [f"s{i} 0 10 0 {i % 7 + 1} 0 0 10" for i in range(1, segments + 1)]
    for i in range(1, segments + 1):
        lines += [f"[s{i}]"] + [f"{f + 1} 0 0 0 {f} 2 3 1" for f in range(frames)]
    return "\n".join(lines + ["[EndOfFile]", ""])


def bones_table(counts: list[int]) -> None:
    """Reading time per bone of generated ASF (to a Motion) and HTR files; flat means linear."""
    print(f"\nreading generated skeletons, microseconds per bone (ratio to the smallest count of the same kind)")
    print(f"{'file':24s} " + " ".join(f"{count:>14d}" for count in counts))
    for label, make, read in (("ASF, binary tree", lambda n: generated_asf(n, "tree"), lambda t: acclaim_to_motion(parse_asf(t))),
                              ("ASF, chain", lambda n: generated_asf(n, "chain"), lambda t: acclaim_to_motion(parse_asf(t))),
                              ("HTR, binary tree", lambda n: generated_htr(n, "tree"), parse_htr),
                              ("HTR, chain", lambda n: generated_htr(n, "chain"), parse_htr)):
        per_bone = []
        for count in counts:
            text = make(count)
            start = time.perf_counter()
            read(text)
            per_bone.append((time.perf_counter() - start) / count * 1e6)
        print(f"{label:24s} " + " ".join(f"{us:7.0f} ({us / per_bone[0]:4.2f})" for us in per_bone))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--bones", default="1000,12000", help="bone counts of the generated ASF and HTR files, comma-separated")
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
    if args.bones:
        bones_table([int(count) for count in args.bones.split(",")])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
