"""Tracking and reconstruction timings, each beside a baseline measured in the same run.

    python bench/bench_reconstruction.py

Tracking: 25 joints on a 960x540 rendered frame sequence; per frame, a tracking step is
forward LK, backward LK (the forward-backward check) and the patch similarity. Baseline:
one bare ``cv2.calcOpticalFlowPyrLK`` call on the same points. Target: under 10 ms.

Reconstruction: 1000 frames of the procedural horse (29 joints, 1 px noise) with the scale
estimated, 2D smoothing, depth signs resolved from the first frame's (the rigid choice for
branching joints searched on every frame), rotations and Euler angles. Baseline: forward kinematics of the
resulting motion (``tui_mocap.positions``). Target: under 100 ms. Then the whole-clip
least-squares refinement of the same 1000 x 29 points (``refine_clip``). Target: under 2 s.
And the same reconstruction with no user signs, every sign solved over the clip
(``depth="auto"``), and as ``convert`` does it by default (the signs, the refinement, the
signs again with its scale, the refinement again).

Accuracy, for context: median bone-direction error at 1 px noise with the robust scale,
the true scale and the literal ``max(d / l)`` scale; tracking error between keyframes 20
frames apart against linear interpolation of the two keyframes.

    python bench/bench_reconstruction.py --labels [--baseline CHECKOUT] [--long] [--long-baseline]

Label files at video length, through the CLI (``convert labels.csv --skeleton S.json
--smoothing 3``, each run a fresh process): real captures projected to 2D as
bench_depth.py projects them (azimuth 45 degrees, level, subject ~400 px, 1 px noise) and
written with the project's DeepLabCut writer. LAFAN1 ground2_subject2 (30 fps) at 17
points for 1,387 and 5,550 frames (1x and 4x) and at its 22 joints, and Mixamo's walk in a
circle (60 fps) at 60 points. Figures per case: CPU time per joint-frame of the whole
command (imports, reading, writing included), of the sign solve and the refinement alone,
and peak memory; with ``--baseline`` the same for another checkout (e.g. ``git worktree add
/tmp/before main``), run alternately in the same session, and the ratios. ``--long``:
54,000 frames x 22 points (the 19 marks, Spine and both shoulders; the LAFAN1 clip played
forwards and backwards) for linearity and memory; ``--long-baseline`` runs the baseline there too (several minutes).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tui_mocap.kinematics import positions  # noqa: E402
from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct  # noqa: E402
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse  # noqa: E402
from tui_mocap.synthetic.textured_video import render_textured_video  # noqa: E402
from tui_mocap.tracking.lucas_kanade import CRITERIA, PYRAMID_LEVELS, WINDOW, to_gray  # noqa: E402
from tui_mocap.tracking.tracker import track_between, track_forward  # noqa: E402

JOINTS = 25
REPEATS = 5


def best_of(function, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def bench_tracking() -> None:
    motion = trotting_horse(frames=21, fps=60.0, stride_frames=48.0, turn_degrees=45.0)
    view = orthographic_view(motion, 1.5, end_names=HORSE_END_NAMES, length_unit=100.0)
    points = view.points[:, :JOINTS]
    video = render_textured_video(points, view.positions[:, :JOINTS, 2], size=(960, 540))
    frames = [cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) for f in video.frames]
    steps = len(frames) - 1
    forward = best_of(lambda: track_forward(frames, 0, len(frames), points[0])) / steps
    between = best_of(lambda: track_between(frames, 0, steps, points[0], points[-1])) / (steps + 1)
    grays = [to_gray(f) for f in frames]

    def bare() -> None:
        current = points[0].astype(np.float32).reshape(-1, 1, 2)
        for a, b in zip(grays, grays[1:]):
            current, _, _ = cv2.calcOpticalFlowPyrLK(a, b, current, None, winSize=WINDOW,
                                                     maxLevel=PYRAMID_LEVELS - 1, criteria=CRITERIA)

    baseline = best_of(bare) / steps
    print(f"tracking, {JOINTS} joints, 960x540, per frame (best of {REPEATS}):")
    print(f"  baseline one calcOpticalFlowPyrLK call     {baseline * 1e3:7.2f} ms")
    print(f"  track_forward (LK + back-check + patches)  {forward * 1e3:7.2f} ms  ({forward / baseline:.1f}x baseline; target < 10 ms)")
    print(f"  track_between (two tracks, blended)        {between * 1e3:7.2f} ms  ({between / baseline:.1f}x baseline)")


def bench_reconstruction() -> None:
    motion = trotting_horse(frames=1000, turn_degrees=180.0)
    view = orthographic_view(motion, 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    noisy = view.points + np.random.default_rng(0).normal(0, 1, view.points.shape)
    # The user has set the signs on the first frame; the rest are kept or chosen for rigidity.
    first_frame_signs = np.where(np.arange(motion.frame_count)[:, None] == 0, view.signs, 0)
    options = ReconstructionOptions(signs=first_frame_signs, smoothing=3)
    elapsed = best_of(lambda: reconstruct(noisy, view.definition, options=options))
    result = reconstruct(noisy, view.definition, options=options)
    fk = best_of(lambda: positions(result.motion))
    print(f"reconstruction, 1000 frames, {len(view.definition.joints)} joints (best of {REPEATS}):")
    print(f"  baseline forward kinematics of the result  {fk * 1e3:7.2f} ms")
    print(f"  reconstruct                                {elapsed * 1e3:7.2f} ms  ({elapsed / fk:.1f}x baseline; target < 100 ms)")
    automatic = ReconstructionOptions(smoothing=3, depth="auto")
    auto = best_of(lambda: reconstruct(noisy, view.definition, options=automatic), 2)
    print(f"  reconstruct, signs solved over the clip    {auto * 1e3:7.2f} ms  ({auto / fk:.1f}x baseline; no user signs)")
    default = ReconstructionOptions(smoothing=3, depth="auto", refine=True)
    whole = best_of(lambda: reconstruct(noisy, view.definition, options=default), 2)
    print(f"  reconstruct as convert does by default     {whole * 1e3:7.2f} ms  ({whole / fk:.1f}x baseline; signs, "
          "refinement, signs again, refinement)")
    from tui_mocap.reconstruction.camera_model import CameraModel
    from tui_mocap.reconstruction.from_points import image_to_world
    from tui_mocap.reconstruction.refine import refine_clip

    xy = image_to_world(result.points, result.origin)
    lengths = view.definition.lengths
    refine = best_of(lambda: refine_clip(xy, result.positions, view.definition.parents, lengths, CameraModel(), result.scale), 2)
    fit = refine_clip(xy, result.positions, view.definition.parents, lengths, CameraModel(), result.scale)
    print(f"  refine_clip (least squares, whole clip)    {refine * 1e3:7.2f} ms  ({refine / fk:.1f}x baseline; "
          f"{fit.iterations} iterations; target < 2 s)")


def bone_direction_error(found: np.ndarray, truth: np.ndarray, parents: np.ndarray) -> np.ndarray:
    bones = parents >= 0
    a = (found - found[:, parents.clip(0)])[:, bones]
    b = (truth - truth[:, parents.clip(0)])[:, bones]
    cosine = np.sum(a * b, -1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    return np.degrees(np.arccos(np.clip(cosine, -1, 1)))


def bench_accuracy() -> None:
    view = orthographic_view(trotting_horse(frames=240, turn_degrees=90.0), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    noisy = view.points + np.random.default_rng(1).normal(0, 1, view.points.shape)
    parents = view.definition.parents
    bones = parents >= 0
    projected = np.linalg.norm(noisy[:, bones] - noisy[:, parents[bones]], axis=-1)
    literal_max = float(np.max(projected / view.definition.lengths[bones]))
    print("reconstruction accuracy, 1 px noise, 3-frame smoothing, true signs (median bone-direction error):")
    for label, scale in (("robust estimate", None), ("true scale", view.pixels_per_unit), ("literal max(d/l) (baseline)", literal_max)):
        result = reconstruct(noisy, view.definition, options=ReconstructionOptions(scale=scale, signs=view.signs, smoothing=3))
        error = np.median(bone_direction_error(result.positions, view.positions, parents))
        print(f"  {label:30s} scale {result.scale / view.pixels_per_unit:6.3f} x true   {error:5.2f} deg")

    motion = trotting_horse(frames=21, fps=60.0, stride_frames=48.0, turn_degrees=45.0)
    view = orthographic_view(motion, 1.5, end_names=HORSE_END_NAMES, length_unit=100.0)
    video = render_textured_video(view.points, view.positions[..., 2])
    track = track_between(video.frames, 0, 20, view.points[0], view.points[20])
    t = np.linspace(0, 1, 21)[:, None, None]
    linear = (1 - t) * view.points[0] + t * view.points[20]
    # Points that stayed clear of other discs from the nearer keyframe on.
    ahead = np.logical_and.accumulate(video.visible, axis=0)
    behind = np.logical_and.accumulate(video.visible[::-1], axis=0)[::-1]
    clear = np.where((np.arange(21) <= 10)[:, None], ahead, behind)[1:-1]
    for label, points in (("forward+backward blend", track.points), ("linear interpolation (baseline)", linear)):
        error = np.linalg.norm(points - view.points, axis=-1)[1:-1][clear]
        print(f"  tracking, {label:32s} median {np.median(error):6.2f} px  95th {np.percentile(error, 95):6.2f} px")


ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT.parent / "shared" / "corpus"
LAFAN_CLIP = "bvh/human/lafan1/ground2_subject2.bvh"
MIXAMO_CLIP = "bvh/human/mixamo/Walk-In-Circle.bvh"
LONG_FRAMES = 54_000

# Run in a fresh interpreter on the checkout given by PYTHONPATH: the command's own CPU time,
# peak memory and the time inside the sign solve and the refinement, as JSON on the last line.
CHILD = """
import json, resource, sys, time
from tui_mocap.reconstruction import pipeline
spent = {"signs": 0.0, "refine": 0.0}
def timed(name, function):
    def call(*args, **kwargs):
        start = time.process_time()
        try:
            return function(*args, **kwargs)
        finally:
            spent[name] += time.process_time() - start
    return call
pipeline.solve_signs = timed("signs", pipeline.solve_signs)
pipeline.refine_clip = timed("refine", pipeline.refine_clip)
from tui_mocap.cli import main
code = main(sys.argv[1:])
usage = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"code": code, "cpu": usage.ru_utime + usage.ru_stime, "peak_mb": usage.ru_maxrss / 1024, **spent}))
"""


def write_label_file(folder: Path, name: str, clip: str, keep: list[str] | None, frames: int | None,
                     ping_pong: bool = False) -> tuple[Path, Path, int, int]:
    """A DeepLabCut CSV of ``clip`` projected as bench_depth.py does, 1 px of noise, and its
    skeleton; ``keep`` None: every joint (no end sites); ``frames`` past the clip's end with
    ``ping_pong``: played forwards and backwards. Returns the paths, frames and points."""
    import tui_mocap
    from bench_depth import HUMAN_BENDS, IMAGE
    from tui_mocap.annotation.skeleton_json import write_skeleton
    from tui_mocap.formats.dlc_csv import format_dlc_csv
    from tui_mocap.reconstruction.camera_model import CameraModel
    from tui_mocap.synthetic.camera_view import camera_view, marked_definition

    motion = tui_mocap.load(CORPUS / clip)
    keep = [joint.name for joint in motion.skeleton.joints] if keep is None else keep
    bends = {name: bend for name, bend in HUMAN_BENDS.items() if name in keep}
    bends.update({f"mixamorig7:{name}": bend for name, bend in HUMAN_BENDS.items() if f"mixamorig7:{name}" in keep})
    definition, world = marked_definition(motion, keep, bends)
    if ping_pong and frames and frames > world.shape[0]:
        cycle = np.concatenate([world, world[::-1]])
        world = np.concatenate([cycle] * (frames // cycle.shape[0] + 1))
    world = world[:frames]
    view = camera_view(definition, world, 45.0, 0.0, CameraModel(), subject_pixels=400.0, image_size=IMAGE)
    points = view.points + np.random.default_rng(0).normal(0, 1.0, view.points.shape)
    labels, skeleton = folder / f"{name}.csv", folder / f"{name}.json"
    labels.write_text(format_dlc_csv(definition.names, points, np.ones(points.shape[:2]), [str(i) for i in range(len(points))]))
    write_skeleton(definition, skeleton)
    return labels, skeleton, points.shape[0], points.shape[1]


def run_convert(checkout: Path, labels: Path, skeleton: Path, output: Path) -> dict:
    environment = dict(os.environ, PYTHONPATH=str(checkout))
    command = [sys.executable, "-c", CHILD, "convert", str(labels), "--skeleton", str(skeleton), "--smoothing", "3",
               "-o", str(output), "--force"]
    done = subprocess.run(command, env=environment, capture_output=True, text=True, cwd=checkout)
    if done.returncode != 0:
        raise RuntimeError(f"convert on {checkout} failed: {done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def bench_labels(baseline: Path | None, long: bool, long_baseline: bool) -> None:
    from bench_depth import LAFAN

    lafan_points = __import__("tui_mocap").load(CORPUS / LAFAN_CLIP).skeleton.point_names
    longer = [name for name in lafan_points if name in LAFAN + ["Spine", "LeftShoulder", "RightShoulder"]]  # parents first
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        mixamo = [name for name in __import__("tui_mocap").load(CORPUS / MIXAMO_CLIP).skeleton.point_names][:60]
        cases = [("LAFAN1 1x", LAFAN_CLIP, LAFAN, 1387, False), ("LAFAN1 4x", LAFAN_CLIP, LAFAN, 5550, False),
                 ("LAFAN1 22 joints", LAFAN_CLIP, None, 1387, False), ("Mixamo 60 points", MIXAMO_CLIP, mixamo, None, False)]
        if long:
            cases.append(("LAFAN1 long", LAFAN_CLIP, longer, LONG_FRAMES, True))
        print("convert labels.csv --smoothing 3 (LAFAN1 / Mixamo projected, 1 px), CPU time per joint-frame:")
        print(f"  {'case':18s} {'frames':>6s} {'pts':>4s} {'tree':8s} {'command':>9s} {'signs':>8s} {'refine':>8s} "
              f"{'s+r':>8s} {'peak':>8s}")
        for label, clip, keep, frames, ping_pong in cases:
            labels, skeleton, count, points = write_label_file(folder, label.replace(" ", "_"), clip, keep, frames, ping_pong)
            trees = [("this", ROOT)]
            if baseline is not None and (frames != LONG_FRAMES or long_baseline):
                trees.append(("baseline", baseline))
            figures = {}
            for name, tree in trees:
                run = run_convert(tree, labels, skeleton, folder / f"{label}-{name}.bvh")
                figures[name] = run
                per = 1e6 / (count * points)
                print(f"  {label:18s} {count:6d} {points:4d} {name:8s} {run['cpu'] * per:7.1f}us {run['signs'] * per:6.1f}us "
                      f"{run['refine'] * per:6.1f}us {(run['signs'] + run['refine']) * per:6.1f}us {run['peak_mb']:6.0f}MB")
            if len(figures) == 2:
                this, base = figures["this"], figures["baseline"]
                print(f"  {'':18s} {'':6s} {'':4s} {'ratio':8s} {base['cpu'] / this['cpu']:8.1f}x {base['signs'] / this['signs']:7.1f}x "
                      f"{base['refine'] / this['refine']:7.1f}x {(base['signs'] + base['refine']) / (this['signs'] + this['refine']):7.1f}x")


def option_value(argv: list[str], name: str) -> str | None:
    return argv[argv.index(name) + 1] if name in argv else None


if __name__ == "__main__":
    if "--labels" in sys.argv:
        sys.path.insert(0, str(ROOT / "bench"))
        given = option_value(sys.argv, "--baseline")
        bench_labels(Path(given).resolve() if given else None, "--long" in sys.argv, "--long-baseline" in sys.argv)
    else:
        bench_tracking()
        bench_reconstruction()
        bench_accuracy()
