"""Check tui-mocap's BVH forward kinematics against Blender's BVH importer, headless.

Run with ordinary Python from the repository root::

    python bench/blender_fk_check.py FILE.bvh [FILE.bvh ...]

For every file the script starts ``blender -b --factory-startup --python <this file> --
FILE OUT.json FRAMES``; inside Blender it imports the file with ``import_anim.bvh``,
evaluates the pose at the requested frames and writes the world-space head (and, where it
is an End Site, the tail) of every pose bone, converted back to BVH axes. Back in ordinary
Python it compares those points with ``tui_mocap.positions`` and prints one table row per
file: the largest absolute difference over all compared points and frames, and that
difference divided by ``Skeleton.size()`` (longest root-to-leaf chain of rest offsets).

Exit status: 0 if every file is within ``--tolerance`` (relative), 1 otherwise.

Blender specifics (Debian's Blender 3.4 importer):
- it opens the file with mode ``'rU'``, which Python 3.11 rejects, so ``open`` is wrapped
  to drop the ``'U'``;
- it fails on joints with 1 or 2 rotation channels and on ``Frames: 0``; such files are
  reported as skipped;
- Blender scene frame ``1 + i`` is the file's motion line ``i``;
- ``axis_forward='-Z', axis_up='Y'`` rotates the armature from BVH's Y-up axes to
  Blender's Z-up axes and bakes the rotation into the bones; the points are mapped back
  with the inverse of that same ``axis_conversion`` matrix;
- a Blender bone's tail is the End Site only when the joint has exactly one End Site of
  non-zero length (otherwise the importer invents a tail), so only those are compared.
"""

from __future__ import annotations

import contextlib
import json
import sys
from collections.abc import Iterator

BLENDER_IMPORT_OPTIONS = dict(
    axis_forward="-Z",
    axis_up="Y",
    global_scale=1,
    rotate_mode="NATIVE",
    use_fps_scale=False,
    update_scene_fps=False,
    use_cyclic=False,
)


# --------------------------------------------------------------------------- inside Blender


@contextlib.contextmanager
def open_accepting_mode_u() -> Iterator[None]:
    """Blender's BVH importer opens files with mode ``'rU'``, which Python 3.11 refuses:
    while it runs, ``open`` drops the ``U``."""
    import builtins

    real_open = builtins.open

    def open_without_u(file, mode="r", *args, **kwargs):
        if isinstance(mode, str) and "U" in mode:
            mode = mode.replace("U", "") or "r"
        return real_open(file, mode, *args, **kwargs)

    builtins.open = open_without_u
    try:
        yield
    finally:
        builtins.open = real_open


def blender_dump(bvh_path: str, out_path: str, frames: list[int]) -> None:
    import bpy
    from bpy_extras.io_utils import axis_conversion

    with open_accepting_mode_u():
        before = set(bpy.data.objects)
        result = bpy.ops.import_anim.bvh(filepath=bvh_path, **BLENDER_IMPORT_OPTIONS)
    if "FINISHED" not in result:
        raise RuntimeError(f"import_anim.bvh returned {result}")
    armatures = [ob for ob in bpy.data.objects if ob not in before and ob.type == "ARMATURE"]
    if len(armatures) != 1:
        raise RuntimeError(f"expected one new armature, found {len(armatures)}")
    arm = armatures[0]

    # Blender world -> BVH axes: undo the importer's axis conversion.
    to_bvh = axis_conversion(
        from_forward=BLENDER_IMPORT_OPTIONS["axis_forward"], from_up=BLENDER_IMPORT_OPTIONS["axis_up"]
    ).to_4x4().inverted()

    keyframes = 0
    if arm.animation_data and arm.animation_data.action:
        keyframes = max((len(c.keyframe_points) for c in arm.animation_data.action.fcurves), default=0)

    scene = bpy.context.scene
    heads: dict[str, list[list[float]]] = {bone.name: [] for bone in arm.pose.bones}
    tails: dict[str, list[list[float]]] = {bone.name: [] for bone in arm.pose.bones}
    for frame in frames:
        scene.frame_set(1 + frame)
        world = to_bvh @ arm.matrix_world
        for bone in arm.pose.bones:
            heads[bone.name].append(list(world @ bone.head))
            tails[bone.name].append(list(world @ bone.tail))
    with open(out_path, "w") as out:
        json.dump(
            {
                "blender": bpy.app.version_string,
                "frames": frames,
                "keyframes": keyframes,
                "matrix_world": [list(row) for row in arm.matrix_world],
                "heads": heads,
                "tails": tails,
            },
            out,
        )


# --------------------------------------------------------------------------- ordinary Python


def blender_unsupported(motion) -> str | None:
    """Why Blender 3.4's importer cannot read this file, or None."""
    from tui_mocap.skeleton import ROTATION_CHANNELS

    if motion.frame_count == 0:
        return "Frames: 0"
    for joint in motion.skeleton.joints:
        rotations = sum(c in ROTATION_CHANNELS for c in joint.channels)
        if rotations not in (0, 3):
            return f"joint {joint.name} has {rotations} rotation channels"
    return None


def pick_frames(spec: str, count: int) -> list[int]:
    named = {"first": 0, "mid": count // 2, "last": count - 1}
    frames = []
    for item in spec.split(","):
        item = item.strip()
        if item == "all":
            frames.extend(range(count))
            continue
        frame = named[item] if item in named else int(item)
        if frame < 0:
            frame += count
        if 0 <= frame < count:
            frames.append(frame)
    return sorted(set(frames))


def compare(bvh_path: str, blender: str, frame_spec: str, keep: str | None, presume_unsupported: bool = True) -> dict:
    """One table row; ``presume_unsupported=False`` runs Blender even on a file it is known
    to fail on, to record how it fails."""
    import os
    import re
    import subprocess
    import tempfile

    import numpy as np

    import tui_mocap

    motion = tui_mocap.load(bvh_path)
    skeleton = motion.skeleton
    row = {"file": bvh_path, "size": skeleton.size()}
    reason = blender_unsupported(motion) if presume_unsupported else None
    if reason:
        row["skipped"] = reason
        return row
    frames = pick_frames(frame_spec, motion.frame_count)
    row["frames"] = frames

    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "blender.json")
        cmd = [blender, "-b", "--factory-startup", "--python", os.path.abspath(__file__), "--",
               os.path.abspath(bvh_path), out, ",".join(map(str, frames))]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not os.path.exists(out):
            lines = (proc.stderr.strip() or proc.stdout.strip() or "no output").splitlines()
            raised = [line for line in lines if re.match(r"\w*(Error|Exception)\b", line)]  # the traceback's last line
            row["skipped"] = f"blender failed (exit {proc.returncode}): {(raised or lines)[-1]}"
            return row
        with open(out) as f:
            dump = json.load(f)
        if not frames:
            row["skipped"] = "imported, but there is no frame to compare"
            return row
        if keep:
            with open(keep, "w") as f:
                json.dump(dump, f)

    ours = tui_mocap.forward_kinematics(skeleton, motion.values[frames])[0]  # (F, P, 3)
    names = skeleton.point_names
    joint_count = len(skeleton.joints)
    theirs = np.full_like(ours, np.nan)
    missing = []
    for j, joint in enumerate(skeleton.joints):
        # The importer joins names containing spaces with underscores.
        head = dump["heads"].get(joint.name) or dump["heads"].get(joint.name.replace(" ", "_"))
        if head is None:
            missing.append(joint.name)
            continue
        theirs[:, j] = head
    site_counts = {}
    for site in skeleton.end_sites:
        site_counts[site.parent] = site_counts.get(site.parent, 0) + 1
    for s, site in enumerate(skeleton.end_sites):
        name = skeleton.joints[site.parent].name
        tail = dump["tails"].get(name)
        if tail is not None and site_counts[site.parent] == 1 and np.linalg.norm(site.offset) > 0.001:
            theirs[:, joint_count + s] = tail
    compared = ~np.isnan(theirs[0, :, 0])
    diff = np.abs(ours - theirs)[:, compared]  # (F, compared, 3)
    worst = np.unravel_index(int(np.argmax(diff)), diff.shape)
    point = np.flatnonzero(compared)[worst[1]]
    row.update(
        keyframes=dump["keyframes"],
        file_frames=motion.frame_count,
        joints=int(compared[:joint_count].sum()),
        end_sites=int(compared[joint_count:].sum()),
        missing=missing,
        max_abs=float(diff.max()),
        relative=float(diff.max()) / skeleton.size(),
        worst_point=names[point],
        worst_frame=frames[worst[0]],
        ours=ours[worst[0], point].tolist(),
        blender=theirs[worst[0], point].tolist(),
        blender_version=dump["blender"],
    )
    return row


def main(argv: list[str]) -> int:
    import argparse
    import os
    import shutil

    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="+", metavar="FILE.bvh")
    parser.add_argument("--blender", default=shutil.which("blender") or "blender")
    parser.add_argument("--frames", default="first,1,mid,last",
                        help="comma list of frame indices (0-based, negative from the end), "
                             "'first', 'mid', 'last' or 'all' (default: %(default)s)")
    parser.add_argument("--tolerance", type=float, default=1e-5,
                        help="largest allowed max abs diff / skeleton size (default: %(default)s)")
    parser.add_argument("--json", metavar="OUT", help="also write the rows as JSON")
    parser.add_argument("--dump-dir", metavar="DIR", help="keep Blender's point dumps there as <file>.blender.json")
    parser.add_argument("--verbose", action="store_true", help="print the worst point of every file")
    args = parser.parse_args(argv)

    rows = []
    for path in args.files:
        keep = None
        if args.dump_dir:
            os.makedirs(args.dump_dir, exist_ok=True)
            keep = os.path.join(args.dump_dir, os.path.basename(path) + ".blender.json")
        rows.append(compare(path, args.blender, args.frames, keep))
    ok = True
    print("| file | frames checked | points | max abs diff | / skeleton size |")
    print("| --- | --- | --- | --- | --- |")
    for row in rows:
        name = os.path.basename(row["file"])
        if "skipped" in row:
            print(f"| {name} | skipped: {row['skipped']} | | | |")
            continue
        frames = ", ".join(map(str, row["frames"])) if len(row["frames"]) <= 6 else f"{len(row['frames'])} frames"
        points = f"{row['joints']} joints + {row['end_sites']} end sites"
        print(f"| {name} | {frames} of {row['file_frames']} | {points} | {row['max_abs']:.2e} | {row['relative']:.2e} |")
        bad = row["relative"] > args.tolerance or row["missing"] or row["keyframes"] != row["file_frames"]
        ok = ok and not bad
        if bad or args.verbose:
            print(f"    worst: {row['worst_point']} frame {row['worst_frame']}: "
                  f"ours {row['ours']} blender {row['blender']}", file=sys.stderr)
            if row["missing"]:
                print(f"    joints without a Blender bone: {row['missing']}", file=sys.stderr)
            if row["keyframes"] != row["file_frames"]:
                print(f"    Blender keyed {row['keyframes']} frames, tui-mocap read {row['file_frames']}",
                      file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    try:
        import bpy  # noqa: F401  (present only when run by Blender)
    except ImportError:
        sys.exit(main(sys.argv[1:]))
    args = sys.argv[sys.argv.index("--") + 1:]
    try:
        blender_dump(args[0], args[1], [int(f) for f in args[2].split(",") if f])
    except Exception:
        import traceback

        traceback.print_exc()
        sys.exit(1)
