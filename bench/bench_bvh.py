"""BVH parse, write and forward-kinematics speed, as ratios to baselines measured in the same run.

    python bench/bench_bvh.py [--repeat N] [FILE.bvh ...]

Parsing: against ``numpy.fromstring`` of the motion text. Writing: ``format_bvh`` against
``np.savetxt`` of the same values and against bvhtoolbox's writer (``BvhTree.write``, which
re-joins the strings it kept), when installed. FK: nanoseconds per joint-frame over 1x to
16x LAFAN1 (its frames tiled in memory) and over generated skeletons of 22 to 2000 joints,
next to the same code run as whole (frames x joints) arrays, as it was before blocks; peak
memory (tracemalloc) against the size the tiled file would have. Without FILE arguments it
uses the two large files of ../shared/corpus. Timings are medians of N interleaved runs.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import time
import tracemalloc
from pathlib import Path
from statistics import median

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import tui_mocap  # noqa: E402
from tui_mocap import kinematics  # noqa: E402
from tui_mocap.formats.bvh import format_bvh  # noqa: E402
from tui_mocap.motion import Motion  # noqa: E402
from tui_mocap.skeleton import EndSite, Joint, Skeleton  # noqa: E402

CORPUS = Path(__file__).resolve().parent.parent.parent / "shared" / "corpus"
LAFAN1 = CORPUS / "bvh/human/lafan1/ground2_subject2.bvh"
DEFAULT_FILES = [LAFAN1, CORPUS / "bvh/human/cmu/01_03.bvh"]
WHOLE_ARRAYS = 1 << 62  # BLOCK_JOINT_FRAMES that makes one block of everything: FK as before


def interleaved(actions: dict[str, object], repeat: int) -> dict[str, float]:
    """Median seconds of each action, the actions taking turns so that a busy machine slows all alike."""
    for action in actions.values():
        action()
    runs: dict[str, list[float]] = {name: [] for name in actions}
    names = list(actions)
    for turn in range(repeat):
        for name in names[turn % len(names):] + names[:turn % len(names)]:
            start = time.perf_counter()
            actions[name]()
            runs[name].append(time.perf_counter() - start)
    return {name: median(times) for name, times in runs.items()}


def motion_text(path: Path) -> str:
    text = path.read_text()
    after = text[text.index("Frame Time"):]
    return after.split("\n", 1)[1]


def peak_memory(function) -> int:
    tracemalloc.start()
    function()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def with_blocks(joint_frames: int, function):
    def run():
        saved = kinematics.BLOCK_JOINT_FRAMES
        kinematics.BLOCK_JOINT_FRAMES = joint_frames
        try:
            return function()
        finally:
            kinematics.BLOCK_JOINT_FRAMES = saved
    return run


def parse_peers(path: Path) -> dict[str, object]:
    actions: dict[str, object] = {}
    try:
        import bvh as bvh_20tab

        actions["bvh (20tab) parse"] = lambda: bvh_20tab.Bvh(path.read_text()).frames
    except ImportError:
        pass
    try:
        import bvhio

        actions["bvhio parse"] = lambda: bvhio.readAsHierarchy(str(path))
    except ImportError:
        pass
    return actions


def bench_parse(path: Path, repeat: int) -> None:
    text = motion_text(path)
    motion = tui_mocap.load(path)
    actions = {"numpy.fromstring of the motion text": lambda: np.fromstring(text, sep=" "), "tui_mocap.load": lambda: tui_mocap.load(path)}
    peers = parse_peers(path)
    medians = interleaved(actions, repeat) | (interleaved(peers, 1) if peers else {})
    size = path.stat().st_size
    print(f"{path.name}: {size / 1e6:.1f} MB, {motion.frame_count} frames, {len(motion.skeleton.joints)} joints")
    baseline = medians["numpy.fromstring of the motion text"]
    for name, seconds in medians.items():
        print(f"  {name:40s} {seconds * 1000:8.1f} ms  ({seconds / baseline:.2f}x fromstring)")
    memory = peak_memory(lambda: tui_mocap.load(path))
    print(f"  {'peak memory while loading':40s} {memory / 1e6:8.1f} MB  ({memory / size:.2f}x file size)")


def bench_write(path: Path, repeat: int) -> None:
    motion = tui_mocap.load(path)
    actions: dict[str, object] = {
        "format_bvh (precision 6)": lambda: format_bvh(motion),
        "np.savetxt of the values (%.6f)": lambda: np.savetxt(io.StringIO(), motion.values, fmt="%.6f"),
    }
    try:
        from bvhtoolbox import BvhTree

        tree = BvhTree(path.read_text())
        actions["bvhtoolbox BvhTree.write"] = lambda: tree.write(io.StringIO())
    except ImportError:
        print("  (bvhtoolbox not installed: pip install bvhtoolbox to compare with it)")
    medians = interleaved(actions, repeat)
    fastest_peer = min(seconds for name, seconds in medians.items() if not name.startswith("format_bvh"))
    print(f"writing {path.name} as text ({motion.values.size} values), median of {repeat}")
    for name, seconds in medians.items():
        print(f"  {name:40s} {seconds * 1000:8.1f} ms  ({seconds / fastest_peer:.2f}x the fastest other writer)")


def bench_fk_frames(path: Path, repeat: int) -> None:
    motion = tui_mocap.load(path)
    joints = len(motion.skeleton.joints)
    size = path.stat().st_size
    print(f"FK of {path.name} tiled k times ({joints} joints), ns per joint-frame, median of {repeat}")
    print(f"  {'k':>3s} {'frames':>7s} {'blocks':>8s} {'vs 1x':>6s} {'whole arrays':>13s} {'peak MB':>8s} {'x file':>7s}")
    per_one = None
    for k in (1, 2, 4, 8, 16):
        tiled = Motion(motion.skeleton, np.tile(motion.values, (k, 1)), motion.frame_time)
        joint_frames = tiled.frame_count * joints
        medians = interleaved({"blocks": lambda: kinematics.positions(tiled),
                               "whole": with_blocks(WHOLE_ARRAYS, lambda: kinematics.positions(tiled))}, repeat)
        blocks, whole = (medians[name] * 1e9 / joint_frames for name in ("blocks", "whole"))
        per_one = per_one or blocks
        memory = peak_memory(lambda: kinematics.positions(tiled))
        print(f"  {k:3d} {tiled.frame_count:7d} {blocks:8.0f} {blocks / per_one:6.2f} {whole:13.0f} {memory / 1e6:8.1f} {memory / (k * size):7.2f}")


def generated(joint_count: int, shape: str, joint_frames: int = 1_000_000) -> Motion:
    """A ``deep`` chain or a ``wide`` fan of ``joint_count`` joints, about ``joint_frames`` of random motion."""
    joints = [Joint("root", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"))]
    for index in range(1, joint_count):
        joints.append(Joint(f"j{index}", index - 1 if shape == "deep" else 0, np.array([0.0, 1.0, 0.5]), ("Zrotation", "Xrotation", "Yrotation")))
    skeleton = Skeleton(joints, [EndSite(joint_count - 1, np.array([0.0, 1.0, 0.0]))])
    frames = joint_frames // joint_count
    return Motion(skeleton, np.random.default_rng(joint_count).uniform(-90, 90, (frames, skeleton.channel_count)), 1 / 30)


def bench_fk_joints(repeat: int) -> None:
    print(f"FK of generated skeletons, 1M joint-frames each, ns per joint-frame, median of {repeat}")
    print(f"  {'shape':5s} {'joints':>6s} {'blocks':>8s} {'vs 22':>6s} {'whole arrays':>13s}")
    for shape in ("deep", "wide"):
        first = None
        for joint_count in (22, 200, 2000):
            motion = generated(joint_count, shape)
            joint_frames = motion.frame_count * joint_count
            medians = interleaved({"blocks": lambda: kinematics.positions(motion),
                                   "whole": with_blocks(WHOLE_ARRAYS, lambda: kinematics.positions(motion))}, repeat)
            blocks, whole = (medians[name] * 1e9 / joint_frames for name in ("blocks", "whole"))
            first = first or blocks
            print(f"  {shape:5s} {joint_count:6d} {blocks:8.0f} {blocks / first:6.2f} {whole:13.0f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("files", nargs="*", type=Path)
    args = parser.parse_args()
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for path in args.files or DEFAULT_FILES:
        if not path.exists():
            print(f"{path}: not found, skipped")
            continue
        bench_parse(path, args.repeat)
    if LAFAN1.exists():
        bench_write(LAFAN1, max(args.repeat, 9))
        bench_fk_frames(LAFAN1, args.repeat)
    bench_fk_joints(args.repeat)
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
