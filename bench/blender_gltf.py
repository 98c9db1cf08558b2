"""Blender's side of bench/bench_gltf.py, run as ``blender -b --factory-startup --python
bench/blender_gltf.py -- COMMAND ...``:

- ``heads FILE.glb|gltf OUT.json TIMES``: import the file with Blender's glTF importer and
  write the world-space head of every pose bone at each time (seconds, comma separated),
  in glTF's axes (Blender is Z up: glTF (x, y, z) is Blender (x, -z, y));
- ``export FILE.bvh SCALE OUT.glb OUT.gltf``: import a BVH (Y up, lengths times SCALE) and
  write it with Blender's own glTF exporter, binary and separate: the baseline.

Debian's Blender 3.4 glTF importer asks numpy for ``np.bool``, which numpy 1.24 removed, on
every file with a mesh; the alias is put back before importing. Its BVH importer opens files
with mode ``'rU'`` (refused by Python 3.11): blender_fk_check.py's ``open_accepting_mode_u`` wraps it.
"""

from __future__ import annotations

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from blender_fk_check import open_accepting_mode_u  # noqa: E402


def import_gltf_heads(path: str, out_path: str, times: list[float]) -> None:
    import bpy
    import numpy

    numpy.bool = bool  # the 3.4 importer's np.bool (see above)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        raise RuntimeError(f"import_scene.gltf returned {result}")
    armatures = [ob for ob in bpy.data.objects if ob.type == "ARMATURE"]
    if len(armatures) != 1:
        raise RuntimeError(f"expected one armature, found {len(armatures)}")
    armature = armatures[0]
    fps = scene.render.fps / scene.render.fps_base  # the importer keys time t at frame t * fps
    heads: dict[str, list[list[float]]] = {bone.name: [] for bone in armature.pose.bones}
    for time in times:
        frame = time * fps
        whole = int(frame // 1)
        scene.frame_set(whole, subframe=frame - whole)
        for bone in armature.pose.bones:
            x, y, z = armature.matrix_world @ bone.head
            heads[bone.name].append([x, z, -y])
    meshes = [ob for ob in bpy.data.objects if ob.type == "MESH"]
    with open(out_path, "w") as out:
        json.dump({"blender": bpy.app.version_string, "heads": heads, "meshes": len(meshes),
                   "vertices": sum(len(ob.data.vertices) for ob in meshes)}, out)


def export_bvh_as_gltf(bvh_path: str, scale: float, glb_path: str, gltf_path: str) -> None:
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    with open_accepting_mode_u():
        result = bpy.ops.import_anim.bvh(filepath=bvh_path, axis_forward="-Z", axis_up="Y", global_scale=scale,
                                         rotate_mode="NATIVE", update_scene_fps=True, update_scene_duration=True)
    if "FINISHED" not in result:
        raise RuntimeError(f"import_anim.bvh returned {result}")
    for path, kind in ((glb_path, "GLB"), (gltf_path, "GLTF_SEPARATE")):
        result = bpy.ops.export_scene.gltf(filepath=path, export_format=kind, export_animations=True)
        if "FINISHED" not in result:
            raise RuntimeError(f"export_scene.gltf returned {result}")
    scene = bpy.context.scene
    with open(glb_path + ".json", "w") as out:
        json.dump({"blender": bpy.app.version_string, "frame_start": scene.frame_start, "frame_end": scene.frame_end,
                   "fps": scene.render.fps / scene.render.fps_base}, out)


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:]
    try:
        if args[0] == "heads":
            import_gltf_heads(args[1], args[2], [float(t) for t in args[3].split(",") if t])
        elif args[0] == "export":
            export_bvh_as_gltf(args[1], float(args[2]), args[3], args[4])
        else:
            raise SystemExit(f"unknown command {args[0]!r}")
    except Exception:
        import traceback

        traceback.print_exc()
        sys.exit(1)
