"""glTF out, judged by others: the Khronos glTF-Validator, Blender's glTF importer, and
Blender's own export of the same motion as the file-size baseline.

Run from the repository root (one Blender start per file and check; a few minutes)::

    python bench/bench_gltf.py [--quick] [--node-modules DIR] [--json OUT]

Sources: the corpus's people (CMU 01_01 BVH, LAFAN1), the three dogs, the elephant, an ASF/AMC
take (CMU 01_01.amc) and a reconstruction (the procedural horse drawn in 2D, through
``convert labels.csv --skeleton SKELETON.json``). Each is written by ``tui-mocap convert``
as ``.glb`` and as ``.gltf`` + ``.bin``; then:

- ``write glb / bvh``: ``tui_mocap.save`` of the motion read, as .glb and as BVH (the
  baseline, same run), the fastest of 3;
- validator: ``node bench/gltf_validate.js`` (the npm ``gltf-validator`` package, found in
  ``--node-modules`` or ``NODE_PATH``) gives errors / warnings of our two files and of
  Blender's GLB;
- ``pose``: an evaluation of the node tree and animation independent of the writer
  (tests/gltf_pose.py, through pygltflib) against tui-mocap's FK, every frame, joints and
  End Sites; the figure is the largest difference divided by the skeleton's size;
- ``Blender glb`` / ``gltf``: Blender imports our file (bench/blender_gltf.py), pose-bone
  heads at up to ``--frames`` frames spread over the take, against FK the same way;
- Blender's export: Blender imports the BVH (the motion written as BVH first) and exports
  glTF itself; its sizes are the baseline (``size ours / Blender``, GLB and .gltf + .bin),
  its joints, evaluated by tests/gltf_pose.py at its keys, the cross-check against FK.

The motion compared with is the one written: the source file read by tui-mocap (for the
reconstruction, the BVH convert writes with ``--precision 17`` from the same labels).
Exits 1 if a validator error is found or a figure exceeds ``--tolerance`` (1e-3).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import numpy as np  # noqa: E402

import gltf_pose  # noqa: E402
import tui_mocap  # noqa: E402
from tui_mocap.cli import main as cli  # noqa: E402
from tui_mocap.formats.gltf import buffer_path, metres_per_unit  # noqa: E402

CORPUS = ROOT.parent / "shared" / "corpus"
BLENDER_SCRIPT = ROOT / "bench" / "blender_gltf.py"
VALIDATOR_SCRIPT = ROOT / "bench" / "gltf_validate.js"


@dataclass(frozen=True)
class Case:
    label: str
    source: Path  # what convert reads
    units: str
    options: tuple[str, ...] = ()  # more convert options (the reconstruction's skeleton)


def corpus_cases(quick: bool) -> list[Case]:
    human, animal = CORPUS / "bvh" / "human", CORPUS / "bvh" / "animal"
    cmu_unit = "0.056444"  # CMU's length unit: 1/0.45 inch
    cases = [Case("CMU 01_01 (BVH)", human / "cmu" / "01_01.bvh", cmu_unit),
             Case("LAFAN1 example", human / "lafan1" / "Lafan1_example.bvh", "cm"),
             Case("dog (MANN, 30 fps)", animal / "mann_dog_example_30fps.bvh", "cm"),
             Case("elephant (Truebones)", animal / "truebones_elephant_idle1.bvh", "m"),
             Case("CMU 01_01 (ASF/AMC)", CORPUS / "asfamc" / "cmu" / "01_01.amc", cmu_unit)]
    if not quick:
        cases[3:3] = [Case("dog D1_010 (MANN)", animal / "mann_dog_D1_010_KAN01_002_go2offsets.bvh", "cm"),
                      Case("dog D1_ex03 (MANN)", animal / "mann_dog_D1_ex03_KAN02_006_go2offsets.bvh", "cm"),
                      Case("LAFAN1 ground2_subject2", human / "lafan1" / "ground2_subject2.bvh", "cm")]
    return [case for case in cases if case.source.exists()]


def horse_case(folder: Path) -> Case:
    """The procedural horse, turning, drawn exactly in 2D: labels and a skeleton (metres)."""
    from tui_mocap.annotation.skeleton_json import format_skeleton_json
    from tui_mocap.formats.dlc_csv import format_dlc_csv
    from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

    view = orthographic_view(trotting_horse(frames=90, turn_degrees=30), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    images = [f"img{n:03d}.png" for n in range(view.points.shape[0])]
    labels = folder / "labels.csv"
    labels.write_text(format_dlc_csv(view.definition.names, view.points, np.ones(view.points.shape[:2]), images))
    skeleton = folder / "SKELETON.json"
    skeleton.write_text(format_skeleton_json(view.definition))
    return Case("reconstruction (horse labels)", labels, "m", ("--skeleton", str(skeleton)))


def convert(case: Case, output: Path, *more: str) -> float:
    """``tui-mocap convert`` of the case; seconds taken."""
    args = ["convert", str(case.source), "-o", str(output), *case.options, *more]
    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):  # a reconstruction prints its report
        code = cli(args)
    if code != 0:
        raise RuntimeError(f"convert {' '.join(args)} exited {code}")
    return time.perf_counter() - start


def best_time(work, repeats: int = 3) -> float:
    """The fastest of ``repeats`` runs of ``work``, in seconds."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        best = min(best, time.perf_counter() - start)
    return best


def validate(files: list[Path], node_modules: str | None) -> list[tuple[int, int]]:
    """(errors, warnings) of each file by the Khronos validator."""
    env = dict(os.environ)
    if node_modules:
        env["NODE_PATH"] = node_modules
    proc = subprocess.run(["node", str(VALIDATOR_SCRIPT), *map(str, files)], capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        raise RuntimeError(f"gltf-validator failed: {proc.stderr.strip()[-300:]}")
    reports = json.loads(proc.stdout)
    for report in reports:
        for message in report["issues"]["messages"][:5]:
            if message["severity"] <= 1:
                print(f"    {report['uri']}: {message['code']} {message['message']} at {message.get('pointer')}", file=sys.stderr)
    return [(r["issues"]["numErrors"], r["issues"]["numWarnings"]) for r in reports]


def blender(blender_exe: str, *args: str) -> None:
    proc = subprocess.run([blender_exe, "-b", "--factory-startup", "--python", str(BLENDER_SCRIPT), "--", *args],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"blender {args[0]} failed: {(proc.stderr.strip() or proc.stdout.strip())[-400:]}")


def spread(count: int, most: int) -> np.ndarray:
    """Up to ``most`` frame indices spread over ``count`` frames, first and last included.

    >>> spread(10, 3).tolist(), spread(2, 5).tolist()
    ([0, 4, 9], [0, 1])
    """
    return np.unique(np.linspace(0, count - 1, min(count, most)).astype(np.int64))


def relative_error(found: dict[str, list] | dict[str, np.ndarray], names: list[str], expected: np.ndarray,
                   size: float) -> tuple[float, list[str]]:
    """Largest |found - expected| over the named points (missing ones listed) / ``size``."""
    missing = [name for name in names if name not in found]
    columns = [n for n, name in enumerate(names) if name in found]
    if not columns:
        return float("inf"), missing
    points = np.stack([np.asarray(found[names[n]], dtype=np.float64) for n in columns], axis=1)
    return float(np.abs(points - expected[:, columns]).max()) / size, missing


def blender_heads(blender_exe: str, path: Path, times: np.ndarray, folder: Path) -> dict[str, list]:
    out = folder / f"{path.name}.heads.json"
    blender(blender_exe, "heads", str(path), str(out), ",".join(repr(float(t)) for t in times))
    return json.loads(out.read_text())["heads"]


def file_size(path: Path) -> int:
    """A file's bytes, with its .bin for a .gltf."""
    return path.stat().st_size + (buffer_path(path).stat().st_size if path.suffix == ".gltf" else 0)


def run_case(case: Case, folder: Path, args: argparse.Namespace) -> dict:
    folder.mkdir(parents=True)
    glb, gltf, bvh = folder / "ours.glb", folder / "ours.gltf", folder / "motion.bvh"
    seconds = convert(case, glb, "--units", case.units)
    convert(case, gltf, "--units", case.units)
    convert(case, bvh, "--precision", "17")
    motion = tui_mocap.load(bvh)
    scale = metres_per_unit(case.units)
    size = motion.skeleton.size() * scale
    names = motion.skeleton.point_names
    world = tui_mocap.positions(motion) * scale
    times = np.arange(motion.frame_count) * motion.frame_time
    row = {"case": case.label, "frames": motion.frame_count, "joints": len(motion.skeleton.joints),
           "end_sites": len(motion.skeleton.end_sites), "seconds": seconds,
           "write_glb": best_time(lambda: tui_mocap.save(motion, folder / "again.glb", units=case.units)),
           "write_bvh": best_time(lambda: tui_mocap.save(motion, folder / "again.bvh"))}
    row["pose_glb"], missing = relative_error(gltf_pose.world_positions(glb, times), names, world, size)
    row["pose_gltf"], _ = relative_error(gltf_pose.world_positions(gltf, times), names, world, size)
    row["pose_missing"] = missing
    files = [glb, gltf]
    if args.blender:
        picked = spread(motion.frame_count, args.frames)
        for path, key in ((glb, "blender_glb"), (gltf, "blender_gltf")):
            heads = blender_heads(args.blender, path, np.float32(times[picked]).astype(np.float64), folder)
            row[key], row[f"{key}_missing"] = relative_error(heads, names, world[picked], size)
        theirs_glb, theirs_gltf = folder / "blender.glb", folder / "blender.gltf"
        blender(args.blender, "export", str(bvh), repr(scale), str(theirs_glb), str(theirs_gltf))
        row["size_ours"], row["size_blender"] = file_size(glb), file_size(theirs_glb)
        row["size_ours_gltf"], row["size_blender_gltf"] = file_size(gltf), file_size(theirs_gltf)
        keys = keys_of(theirs_glb)
        joints = motion.skeleton.names
        compared = min(len(keys), motion.frame_count)
        row["blender_export"], row["blender_export_missing"] = relative_error(
            gltf_pose.world_positions(theirs_glb, keys[:compared]), joints, world[:compared, : len(joints)], size)
        row["blender_export_keys"] = len(keys)
        files.append(theirs_glb)
    if args.validator:
        row["validator"] = validate(files, args.node_modules)
    return row


def keys_of(path: Path) -> np.ndarray:
    """The key times of a file's first animation's longest sampler."""
    document, buffers = gltf_pose.load(path)
    inputs = {sampler.input for sampler in document.animations[0].samplers}
    return max((gltf_pose.accessor(document, buffers, i)[:, 0] for i in inputs), key=len)


def print_table(rows: list[dict]) -> None:
    print("| source | frames | joints + ends | convert s | write glb / bvh ms | validator errors/warnings (glb, gltf, Blender's glb) "
          "| pose glb / gltf | Blender import glb / gltf | Blender's export | size ours / Blender (glb) | (gltf + bin) |")
    print("| --- | ---: | ---: | ---: | ---: | --- | --- | --- | --- | --- | --- |")
    for row in rows:
        if "error" in row:
            print(f"| {row['case']} | failed: {row['error']} ||||||||||")
            continue
        checks = ", ".join(f"{e}/{w}" for e, w in row.get("validator", [])) or "not run"
        pose = f"{row['pose_glb']:.1e} / {row['pose_gltf']:.1e}"
        imported = (f"{row['blender_glb']:.1e} / {row['blender_gltf']:.1e}" if "blender_glb" in row else "not run")
        export = f"{row['blender_export']:.1e}" if "blender_export" in row else "not run"
        sizes = (f"{row['size_ours'] / 1e3:.0f} kB / {row['size_blender'] / 1e3:.0f} kB = {row['size_ours'] / row['size_blender']:.2f}"
                 if "size_ours" in row else "")
        sizes_gltf = (f"{row['size_ours_gltf'] / row['size_blender_gltf']:.2f}" if "size_ours" in row else "")
        print(f"| {row['case']} | {row['frames']} | {row['joints']} + {row['end_sites']} | {row['seconds']:.2f} "
              f"| {row['write_glb'] * 1e3:.0f} / {row['write_bvh'] * 1e3:.0f} | {checks} "
              f"| {pose} | {imported} | {export} | {sizes} | {sizes_gltf} |")


def failures(row: dict, tolerance: float) -> list[str]:
    if "error" in row:
        return [row["error"]]
    found = [f"{key} {row[key]:.1e}" for key in ("pose_glb", "pose_gltf", "blender_glb", "blender_gltf", "blender_export")
             if key in row and not row[key] <= tolerance]
    found += [f"{key}: {row[key]}" for key in ("pose_missing", "blender_glb_missing", "blender_gltf_missing") if row.get(key)]
    found += [f"validator errors {row['validator']}" for _ in [0] if any(e for e, _w in row.get("validator", []))]
    return found


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="leave out the long LAFAN1 take and two of the dogs")
    parser.add_argument("--blender", default=shutil.which("blender"), help="Blender to run (default: blender on PATH)")
    parser.add_argument("--no-blender", dest="blender", action="store_const", const=None)
    parser.add_argument("--node-modules", default=os.environ.get("NODE_PATH"),
                        help="the node_modules folder holding gltf-validator (default: NODE_PATH)")
    parser.add_argument("--no-validator", dest="validator", action="store_false")
    parser.add_argument("--frames", type=int, default=60, help="frames Blender's pose is read at, per file (default 60)")
    parser.add_argument("--tolerance", type=float, default=1e-3, help="largest difference / skeleton size (default 1e-3)")
    parser.add_argument("--json", metavar="OUT", help="also write the rows as JSON")
    args = parser.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        cases = corpus_cases(args.quick) + [horse_case(Path(tmp))]
        for n, case in enumerate(cases):
            try:
                rows.append(run_case(case, Path(tmp) / f"case{n}", args))
            except (RuntimeError, OSError, tui_mocap.MotionFileError) as error:
                rows.append({"case": case.label, "error": str(error)})
            print(f"  {case.label}: done", file=sys.stderr)
    print_table(rows)
    bad = {row["case"]: failures(row, args.tolerance) for row in rows}
    for case, problems in bad.items():
        if problems:
            print(f"    {case}: {'; '.join(problems)}", file=sys.stderr)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 1 if any(bad.values()) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
