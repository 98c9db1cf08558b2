"""Every BVH tui-mocap writes, imported by Blender, bvhio and bvh: same world positions?

Run from the repository root (slow: one Blender start per file)::

    python bench/portable_bvh_check.py [--channels portable|exact|both] [--frames SPEC]

Sources: every BVH of ../shared/corpus (bvh/ and peers/), every ASF/AMC motion and every
ASF alone (its base pose), the reconstruction of the procedural horse drawn in 2D (the
mark-up path's BVH), that horse without frames, and a small motion with every odd layout
(tests/bvh_peers.py). Each is written with ``tui_mocap.save`` into a temporary folder with
the given channel layout and then:

- read back by tui-mocap: the largest world-position difference against the source,
  over every frame and point (joints and End Sites), divided by ``Skeleton.size()``;
- imported by Blender headless (bench/blender_fk_check.py, run even where that importer is
  known to fail, to record how), compared with tui-mocap's FK of the written file;
- read by ``bvhio`` (its own FK, joints) and by ``bvh`` (parsed, FK from the BVH definition
  in tests/bvh_peers.py, joints and End Sites), at the same frames, against the source.

Prints one table row per source and layout; exits 1 if any portable file fails an importer
or differs by more than ``--tolerance`` (relative) anywhere.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests"), str(ROOT / "bench")]

import numpy as np  # noqa: E402

CORPUS = ROOT.parent / "shared" / "corpus"


def sources() -> list[tuple[str, object]]:
    """(label, loader) for every source: loaders return a Motion."""
    import tui_mocap
    from bvh_peers import odd_layouts_motion

    found: list[tuple[str, object]] = []
    for folder, pattern in (("bvh", "*.bvh"), ("peers", "*.bvh"), ("asfamc", "*.amc"), ("asfamc", "*.asf")):
        for path in sorted((CORPUS / folder).rglob(pattern)):
            found.append((str(path.relative_to(CORPUS)), lambda path=path: tui_mocap.load(path)))
    found.append(("reconstruction: procedural horse mark-up", horse_reconstruction))
    found.append(("procedural horse without frames", lambda: _without_frames(trotting_horse_motion())))
    found.append(("odd layouts (tests/bvh_peers.py)", odd_layouts_motion))
    return found


def trotting_horse_motion():
    from tui_mocap.synthetic import trotting_horse

    return trotting_horse(frames=12)


def _without_frames(motion):
    motion.values = motion.values[:0]
    return motion


def horse_reconstruction():
    """The BVH the mark-up's ``w`` writes for a trotting horse marked exactly in 2D."""
    from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct
    from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

    view = orthographic_view(trotting_horse(frames=48), 1.2, (960, 540), HORSE_END_NAMES)
    options = ReconstructionOptions(scale=view.pixels_per_unit, signs=view.signs)
    return reconstruct(view.points, view.definition, options=options).motion


def peer_error(reader, path: Path, frames: list[int], expected: np.ndarray, names: list[str], size: float) -> str:
    try:
        peer_names, points = reader(path, frames)
    except Exception as error:  # a reader refusing the file is what this reports
        return f"FAIL {type(error).__name__}: {str(error)[:60]}"
    if not frames:
        return "FAIL no frames to compare"
    if peer_names != names[: len(peer_names)]:
        return f"FAIL names differ ({len(peer_names)} read)"
    return f"{np.abs(points - expected[:, : len(peer_names)]).max() / size:.1e}"


def main(argv: list[str]) -> int:
    import tui_mocap
    from blender_fk_check import compare, pick_frames
    from bvh_peers import bvh_package_positions, bvhio_joint_positions
    from tui_mocap.formats.bvh import in_file_order

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--channels", choices=["portable", "exact", "both"], default="both")
    parser.add_argument("--frames", default="first,1,mid,last", help="frames given to the importers (default: %(default)s)")
    parser.add_argument("--blender", default=shutil.which("blender"))
    parser.add_argument("--tolerance", type=float, default=1e-5)
    parser.add_argument("--only", metavar="TEXT", help="only the sources whose label contains TEXT")
    args = parser.parse_args(argv)
    layouts = ["exact", "portable"] if args.channels == "both" else [args.channels]
    if not args.blender:
        print("blender not found on PATH: Blender column skipped", file=sys.stderr)

    ok = True
    counts = {layout: {"files": 0, "blender": 0, "bvhio": 0, "bvh": 0} for layout in layouts}
    print("| source | channels | joints | tui-mocap reread | Blender | bvhio | bvh | seconds |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as folder:
        for number, (label, load) in enumerate(sources()):
            if args.only and args.only not in label:
                continue
            source = in_file_order(load())  # points in the order a BVH file lists them
            size = source.skeleton.size()
            for layout in layouts:
                started = time.perf_counter()
                out = Path(folder) / f"{number:02d}_{layout}.bvh"
                tui_mocap.save(source, out, channels=layout)
                written = tui_mocap.load(out)
                expected_all = tui_mocap.positions(source) if source.frame_count else tui_mocap.positions(written)
                reread = np.abs(tui_mocap.positions(written) - expected_all).max(initial=0.0) / size
                frames = pick_frames(args.frames, written.frame_count)
                expected = expected_all[frames] if source.frame_count else tui_mocap.positions(written)[frames]
                names = written.skeleton.point_names
                if args.blender:
                    row = compare(str(out), args.blender, args.frames, None, presume_unsupported=False)
                    blender = row["skipped"][:60] if "skipped" in row else f"{row['relative']:.1e}"
                    blender_ok = "skipped" not in row and row["relative"] <= args.tolerance and not row["missing"]
                else:
                    blender, blender_ok = "-", True
                bvhio = peer_error(bvhio_joint_positions, out, frames, expected, names, size)
                bvh = peer_error(bvh_package_positions, out, frames, expected, names, size)
                good = {"blender": blender_ok, "bvhio": not bvhio.startswith("FAIL") and float(bvhio) <= args.tolerance,
                        "bvh": not bvh.startswith("FAIL") and float(bvh) <= args.tolerance}
                counts[layout]["files"] += 1
                for key, value in good.items():
                    counts[layout][key] += value
                if layout == "portable":
                    ok = ok and all(good.values()) and reread <= args.tolerance
                seconds = time.perf_counter() - started
                print(f"| {label} | {layout} | {len(source.skeleton.joints)} | {reread:.1e} | {blender} | {bvhio} | {bvh} | {seconds:.1f} |",
                      flush=True)
    print()
    for layout, count in counts.items():
        print(f"{layout}: of {count['files']} files, Blender imports {count['blender']}, bvhio {count['bvhio']}, "
              f"bvh {count['bvh']} with the same positions (tolerance {args.tolerance:g} of the skeleton size)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
