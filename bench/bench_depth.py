"""Depth accuracy on real captures the project has never seen, projected like footage.

    python bench/bench_depth.py [--quick] [--final] [--template-lengths SEEDS | --spellings]

Ground truth: the joints a person would mark on real captures in ../shared/corpus, in
four sets: development (two dogs, CMU 01_01: the depth priors were built on these), held
out (the elephant, LAFAN1, CMU 01_03: checked while building), unseen (a third dog, LAFAN1
ground, Mixamo walking in a circle, Xia walking: first looked at once the priors'
constants were fixed) and, with ``--final``, a last check run once at the end (CMU boxing,
Bandai bow, bvh-toolbox walk). Each is resampled to ~30 fps, at most FRAMES frames from
the start, and seen from azimuth 45 degrees, level or 15 degrees above, by an
orthographic camera (subject ~400 px) or a 60 degree pinhole 3 m or 8 m from a person
(1.76 and 4.7 body sizes for every subject), in a 1280x720 image, with 0 or 1 px of
noise, smoothing 3.

Figures: median and 95th percentile bone-direction error (camera frame, degrees) and the
share of bones more than 10 degrees out of the image plane whose depth sign is wrong.
The constants of the depth priors and of the refinement were chosen on the development
clips only; the other sets are the check that they carry over.

Methods: "true signs" (the baseline: the reconstruction told every sign, no refinement);
"towards" (every bone towards the camera: the old default, no user input); "auto" (the
depth priors' signs, no refinement); "auto+refine" (what ``convert`` does by default: the
signs, the least-squares refinement, the signs again on its bones and a second fit);
"auto+fov" (pinhole views: the camera model given); "1 frame" (auto+refine with the first
frame's true signs, as a user would set them). Figures are printed per clip, then as the
median over each set of clips (development, held out, unseen) and over all of them.

``--template-lengths SEEDS``: the default reconstruction (auto+refine; auto+fov seen
through a pinhole) given SKELETON.json lengths from a template, each bone's true length
off by 10-20% either way (paired limbs alike), one template per seed, beside the true
lengths marked as measured ("true lengths") and the true lengths as a template ("true as
template") in the same run, on the same noise draws. Extra figures for these: the share of
the bones that pass within 5 degrees of the image plane whose length (proportion) comes
out within 5% of the truth, and the flags (the bones the reconstruction calls doubtful):
the share of the wrong signs they catch and the share of all bone-frames they flag.

``--spellings``: instead, each clip's joints renamed the ways people name them -- the
capture's own ``LeftUpLeg``, ``l_UpLeg``, ``UpLeg_l``, ``Lupleg``, ``UpLeg_HL`` (animals) or
``near_UpLeg`` (people), neutral names ``UpLeg_a`` / ``UpLeg_b`` with ``"side"`` written on
the top of each limb, and the same neutral names with no side -- reconstructed from the
same points as ``convert`` does (auto+refine; auto+fov for the pinhole): every spelling
with a known side must give the same figures as the capture's own names.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import tui_mocap  # noqa: E402
from tui_mocap.annotation.sides import definition_sides, side_spellings  # noqa: E402
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition  # noqa: E402
from tui_mocap.reconstruction.camera_model import CameraModel  # noqa: E402
from tui_mocap.reconstruction.lengths import length_groups  # noqa: E402
from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct  # noqa: E402
from tui_mocap.synthetic.camera_view import camera_view, marked_definition  # noqa: E402

CORPUS = Path(__file__).resolve().parent.parent.parent / "shared" / "corpus"
FRAMES = 240
IMAGE = (1280, 720)
PERSON_METRES = 1.7

HUMAN_BENDS = {"LeftLeg": "forward", "RightLeg": "forward", "LeftFoot": "backward", "RightFoot": "backward",
               "LeftForeArm": "backward", "RightForeArm": "backward"}
DOG_BENDS = {"LeftLeg": "forward", "RightLeg": "forward", "LeftFoot": "backward", "RightFoot": "backward",
             "LeftForeArm": "backward", "RightForeArm": "backward"}
ELEPHANT_BENDS = {"Bip01_L_Calf": "forward", "Bip01_R_Calf": "forward", "Bip01_L_Foot": "backward",
                  "Bip01_R_Foot": "backward", "Bip01_L_Forearm": "backward", "Bip01_R_Forearm": "backward",
                  "Bip01_L_Hand": "forward", "Bip01_R_Hand": "forward"}


def sides(*names: str) -> list[str]:
    return [n.replace("*", side) for n in names for side in ("Left", "Right")]


DOG = ["Hips", "Spine1", "Neck", "Head", "Head_End"] + sides("*Arm", "*ForeArm", "*Hand", "*Hand_End", "*UpLeg", "*Leg",
                                                              "*Foot", "*Foot_End") + ["Tail", "Tail1_End"]
CMU = ["Hips", "Spine1", "Neck1", "Head", "Head_End"] + sides("*UpLeg", "*Leg", "*Foot", "*ToeBase", "*Arm", "*ForeArm", "*Hand")
LAFAN = ["Hips", "Spine2", "Neck", "Head", "Head_End"] + sides("*UpLeg", "*Leg", "*Foot", "*Toe", "*Arm", "*ForeArm", "*Hand")
ELEPHANT = ["Hips", "BN_Tail_01", "BN_Tail_04_End", "Bip01_Spine2", "Bip01_Neck", "Bip01_Head", "BN_Nose_06_End"] + [
    n.replace("*", s) for n in ("Bip01_*_Thigh", "Bip01_*_Calf", "Bip01_*_Foot", "Bip01_*_Toe0", "Bip01_*_Toe0_End",
                                "Bip01_*_UpperArm", "Bip01_*_Forearm", "Bip01_*_Hand", "Bip01_*_Hand_End") for s in "LR"]

MIXAMO = [f"mixamorig7:{name}" for name in ["Hips", "Spine1", "Neck", "Head", "HeadTop_End"] + sides(
    "*UpLeg", "*Leg", "*Foot", "*ToeBase", "*Arm", "*ForeArm", "*Hand")]
MIXAMO_BENDS = {f"mixamorig7:{name}": bend for name, bend in HUMAN_BENDS.items()}
XIA = ["Hips", "Spine1", "Neck1", "Head", "Head_End"] + sides("*UpLeg", "*Leg", "*Foot", "*ToeBase", "*Arm", "*ForeArm", "*Hand")
DOG3 = ["Hips", "Spine1", "Neck", "Head", "Head_End"] + sides("*Arm", "*ForeArm", "*Hand", "*Hand_End", "*UpLeg", "*Leg",
                                                               "*Foot", "*Foot_End") + ["Tail1", "Tail1_End"]

BOXING = ["Hips", "Chest", "Neck", "Head", "Head_End"] + sides("*Hip", "*Knee", "*Ankle", "*Toes", "*Shoulder", "*Elbow", "*Wrist")
BOXING_BENDS = {f"{side}{joint}": bend for joint, bend in (("Knee", "forward"), ("Ankle", "backward"), ("Elbow", "backward"))
                for side in ("Left", "Right")}
BANDAI = ["Hips", "Chest", "Neck", "Head", "Head_End"] + [f"{joint}_{side}" for joint in (
    "UpperLeg", "LowerLeg", "Foot", "Toes", "UpperArm", "LowerArm", "Hand") for side in "LR"]
BANDAI_BENDS = {f"{joint}_{side}": bend for joint, bend in (("LowerLeg", "forward"), ("Foot", "backward"), ("LowerArm", "backward"))
                for side in "LR"}
WALK = ["Hips", "Spine1", "Neck", "Head", "Head_End"] + sides("*UpLeg", "*Leg", "*Foot", "*Arm", "*ForeArm", "*Hand")

DEVELOPMENT, HELD_OUT, UNSEEN, FINAL = "development", "held out", "unseen", "final check"
CLIPS = [  # (label, file, marked points, bends, set)
    ("dog", "bvh/animal/mann_dog_example_30fps.bvh", DOG, DOG_BENDS, DEVELOPMENT),
    ("dog 2", "bvh/animal/mann_dog_D1_010_KAN01_002_go2offsets.bvh", DOG, DOG_BENDS, DEVELOPMENT),
    ("CMU 01_01", "bvh/human/cmu/01_01.bvh", CMU, HUMAN_BENDS, DEVELOPMENT),
    ("elephant", "bvh/animal/truebones_elephant_idle1.bvh", ELEPHANT, ELEPHANT_BENDS, HELD_OUT),
    ("LAFAN1", "bvh/human/lafan1/Lafan1_example.bvh", LAFAN, HUMAN_BENDS, HELD_OUT),
    ("CMU 01_03", "bvh/human/cmu/01_03.bvh", CMU, HUMAN_BENDS, HELD_OUT),
    # Looked at only once the priors' constants were fixed: the check that they carry over.
    ("dog 3", "bvh/animal/mann_dog_D1_ex03_KAN02_006_go2offsets.bvh", DOG3, DOG_BENDS, UNSEEN),
    ("LAFAN1 ground", "bvh/human/lafan1/ground2_subject2.bvh", LAFAN, HUMAN_BENDS, UNSEEN),
    ("Mixamo circle", "bvh/human/mixamo/Walk-In-Circle.bvh", MIXAMO, MIXAMO_BENDS, UNSEEN),
    ("Xia walk", "bvh/human/xia/normal.bvh", XIA, HUMAN_BENDS, UNSEEN),
    # Run once, after everything else was settled.
    ("CMU boxing", "bvh/human/cmu/Boxing_Toes.bvh", BOXING, BOXING_BENDS, FINAL),
    ("Bandai bow", "bvh/human/bandai/dataset-1_bow_active_001.bvh", BANDAI, BANDAI_BENDS, FINAL),
    ("toolbox walk", "peers/bvh-toolbox/walk01.bvh", WALK, HUMAN_BENDS, FINAL),
]

VIEWS = [  # (label, elevation, camera, distance in metres for a person, noise px)
    ("ortho level 0px", 0.0, "ortho", None, 0.0),
    ("ortho level 1px", 0.0, "ortho", None, 1.0),
    ("ortho above 1px", 15.0, "ortho", None, 1.0),
    ("pinhole 3m level 1px", 0.0, "pinhole", 3.0, 1.0),
    ("pinhole 8m level 1px", 0.0, "pinhole", 8.0, 1.0),
    ("pinhole 3m above 1px", 15.0, "pinhole", 3.0, 1.0),
]


def bone_errors(found: np.ndarray, truth: np.ndarray, parents: np.ndarray) -> np.ndarray:
    bones = parents >= 0
    a = (found - found[:, parents.clip(0)])[:, bones]
    b = (truth - truth[:, parents.clip(0)])[:, bones]
    with np.errstate(invalid="ignore", divide="ignore"):  # a bone of zero length has no direction
        cosine = np.sum(a * b, -1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    return np.degrees(np.arccos(np.clip(cosine, -1, 1)))


def wrong_signs(found: np.ndarray, truth: np.ndarray, parents: np.ndarray, out: np.ndarray) -> float:
    bones = parents >= 0
    a = (found - found[:, parents.clip(0)])[:, bones, 2]
    b = (truth - truth[:, parents.clip(0)])[:, bones, 2]
    mask = out[:, bones]
    return float(np.mean((np.sign(a) != np.sign(b))[mask])) if mask.any() else float("nan")


def load_clip(path: Path, keep: list[str], bends: dict[str, str]):
    motion = tui_mocap.load(path)
    step = max(int(round(1 / (30 * motion.frame_time))), 1)
    definition, world = marked_definition(motion, keep, bends)
    return definition, world[: FRAMES * step : step]


def with_lengths(definition: SkeletonDefinition, lengths: np.ndarray, measured: bool) -> SkeletonDefinition:
    joints = [JointSpec(j.name, j.parent, None if not np.isfinite(length) else float(length), j.rotation_order, j.bend,
                        measured and np.isfinite(length)) for j, length in zip(definition.joints, lengths)]
    return SkeletonDefinition(tuple(joints), definition.rotation_order, definition.name)


def template_lengths(definition: SkeletonDefinition, seed: int) -> np.ndarray:
    """The true lengths, each bone off by 10-20% either way; paired limbs alike."""
    rng = np.random.default_rng(1000 + seed)
    groups = length_groups(definition.names, definition.parents, definition.given_sides, definition.lengths)
    factor = 1 + rng.choice([-1.0, 1.0], groups.size) * rng.uniform(0.1, 0.2, groups.size)
    return definition.lengths * factor[np.maximum(groups, 0)]


def length_methods(definition: SkeletonDefinition, seeds: int, pinhole: bool, camera: CameraModel):
    """(label, definition, options) of the lengths comparison (see the module's docstring)."""
    options = (ReconstructionOptions(smoothing=3, depth="auto", camera=camera) if pinhole
               else ReconstructionOptions(smoothing=3, depth="auto", refine=True))
    methods = [("true lengths", with_lengths(definition, definition.lengths, True), options),
               ("true as template", definition, options)]
    methods += [(f"template {seed}", with_lengths(definition, template_lengths(definition, seed), False), options)
                for seed in range(seeds)]
    return methods


def length_figures(result, view, definition: SkeletonDefinition) -> tuple[float, float, float]:
    """Lengths within 5% (of the bones passing within 5 degrees of the image plane), the
    flags' catch of the wrong signs and the share of bone-frames flagged, in percent."""
    parents = definition.parents
    bones = np.flatnonzero(parents >= 0)
    truth = view.camera_positions[:, bones] - view.camera_positions[:, parents[bones]]
    true_length = np.median(np.linalg.norm(truth, axis=-1), axis=0)
    passes = (np.abs(truth[..., 2]) / np.maximum(true_length, 1e-12) < np.sin(np.radians(5.0))).any(axis=0)
    found = result.positions[:, bones] - result.positions[:, parents[bones]]
    ratio = np.median(np.linalg.norm(found, axis=-1), axis=0) / np.maximum(true_length, 1e-12)
    ratio = ratio / np.median(ratio)  # proportions: the units differ by a scale
    within = 100 * float(np.mean(np.abs(ratio[passes] - 1) <= 0.05)) if passes.any() else float("nan")
    wrong = (np.sign(found[..., 2]) != np.sign(truth[..., 2])) & view.out_of_plane[:, bones]
    flags = result.doubtful[:, bones]
    catch = 100 * float(np.mean(flags[wrong])) if wrong.any() else float("nan")
    return within, catch, 100 * float(np.mean(flags))


def loaded_clips(quick: bool, final: bool):
    """``(label, set, definition, world positions)`` of each clip the run covers (the
    development ones with ``quick``, the final check only with ``final``), saying which it
    skips and announcing each."""
    clips = CLIPS[:3] if quick else [clip for clip in CLIPS if final or clip[4] != FINAL]
    for label, name, keep, bends, group in clips:
        path = CORPUS / name
        if not path.exists():
            print(f"{label}: {path} absent, skipped")
            continue
        definition, world = load_clip(path, keep, bends)
        print(f"\n{label} ({group}): {world.shape[0]} frames, {len(definition.joints)} points")
        yield label, group, definition, world


def run(quick: bool, final: bool = False, template_seeds: int = 0) -> None:
    rng = np.random.default_rng(7)
    summary: dict[tuple[str, str, str], list[tuple[float, float, float]]] = {}
    for label, group, definition, world in loaded_clips(quick, final):
        more = f" {'len5%':>6s} {'catch%':>6s} {'flag%':>6s}" if template_seeds else ""
        print(f"  {'view':22s} {'method':12s} {'median':>7s} {'p95':>6s} {'wrong%':>7s}{more} {'time':>6s}")
        for view_label, elevation, kind, metres, noise in VIEWS:
            if kind == "pinhole":
                camera = CameraModel.pinhole(60.0, IMAGE)
                view = camera_view(definition, world, 45.0, elevation, camera, distance_sizes=metres / PERSON_METRES)
            else:
                view = camera_view(definition, world, 45.0, elevation, CameraModel(), subject_pixels=400.0, image_size=IMAGE)
            points = view.points + rng.normal(0, noise, view.points.shape)
            first = np.where(np.arange(points.shape[0])[:, None] == 0, view.signs, 0)
            methods = [("true signs", ReconstructionOptions(signs=view.signs, smoothing=3)),
                       ("towards", ReconstructionOptions(smoothing=3)),
                       ("auto", ReconstructionOptions(smoothing=3, depth="auto")),
                       ("auto+refine", ReconstructionOptions(smoothing=3, depth="auto", refine=True))]
            if kind == "pinhole":
                methods.append(("auto+fov", ReconstructionOptions(smoothing=3, depth="auto", camera=view.camera)))
                methods.append(("1 frame+fov", ReconstructionOptions(smoothing=3, depth="auto", signs=first, camera=view.camera)))
            else:
                methods.append(("1 frame", ReconstructionOptions(smoothing=3, depth="auto", refine=True, signs=first)))
            methods = [(method, definition, options) for method, options in methods]
            if template_seeds:
                methods = length_methods(definition, template_seeds, kind == "pinhole", view.camera)
            for method, marked, options in methods:
                start = time.perf_counter()
                result = reconstruct(points, marked, options=options)
                elapsed = time.perf_counter() - start
                errors = bone_errors(result.positions, view.camera_positions, definition.parents)
                wrong = wrong_signs(result.positions, view.camera_positions, definition.parents, view.out_of_plane)
                figures = (float(np.nanmedian(errors)), float(np.nanpercentile(errors, 95)), 100 * wrong)
                if template_seeds:
                    figures += length_figures(result, view, definition)
                for where in (group, "all"):
                    summary.setdefault((where, view_label, method), []).append(figures)
                extra = f"  elev {result.elevation_degrees:5.1f}" if result.elevation_degrees is not None else ""
                more = "".join(f" {figure:6.1f}" for figure in figures[3:])
                print(f"  {view_label:22s} {method:12s} {figures[0]:7.2f} {figures[1]:6.1f} {figures[2]:7.1f}{more} {elapsed:5.2f}s{extra}")
    for where in (DEVELOPMENT, HELD_OUT, UNSEEN, FINAL, "all"):
        rows_of = {(view, method): rows for (group, view, method), rows in summary.items() if group == where}
        if not rows_of:
            continue
        count = len(next(iter(rows_of.values())))
        print(f"\nmedian over the {count} clips ({where}) of each figure:")
        for (view_label, method), rows in rows_of.items():
            rows = np.array(rows)
            cells = [f"{np.nanmedian(rows[:, 0]):7.2f}", f"{np.nanmedian(rows[:, 1]):6.1f}"] + [f"{v:7.1f}" for v in np.nanmedian(rows[:, 2:], axis=0)]
            print(f"  {view_label:22s} {method:12s} " + " ".join(cells))


def template_seeds_argument(argv: list[str]) -> int:
    """``--template-lengths SEEDS`` (0 when absent)."""
    if "--template-lengths" not in argv:
        return 0
    return int(argv[argv.index("--template-lengths") + 1])


SPELLINGS = ("own names", "l_ prefix", "_l suffix", "L glued", "FL/HL or near", "neutral+side", "neutral, no side")
SPELLING_VIEWS = ("ortho level 1px", "ortho above 1px", "pinhole 3m level 1px")
QUADRUPEDS = ("dog", "dog 2", "dog 3", "elephant")


def part_name(name: str, names: set[str]) -> tuple[str, str | None]:
    """The name without the word that says its side (and the separator beside it), and the side.

    >>> part_name("Bip01_L_Thigh", {"Bip01_L_Thigh", "Bip01_R_Thigh"}), part_name("Hips", {"Hips"})
    (('Bip01_Thigh', 'left'), ('Hips', None))
    """
    for side, start, end, mirror in side_spellings(name):
        if name[:start] + mirror + name[end:] in names:
            if end < len(name) and name[end] in "_.-:" and (start == 0 or name[start - 1] in "_.-:"):
                end += 1  # Bip01_L_Thigh: one separator goes with the word
            elif start > 0 and name[start - 1] in "_.-":
                start -= 1
            return name[:start] + name[end:], side
    return name, None


def spelled(definition: SkeletonDefinition, spelling: str, quadruped: bool) -> SkeletonDefinition:
    """``definition`` with its sided joints renamed in ``spelling`` (one of :data:`SPELLINGS`)."""
    if spelling == SPELLINGS[0]:
        return definition
    names = set(definition.names)
    found = definition_sides(definition)
    parents = definition.parents
    renamed = {}
    for index, joint in enumerate(definition.joints):
        part, side = part_name(joint.name, names)
        side = side or found.sides[index]
        if side is None:
            renamed[joint.name] = joint.name
            continue
        l_or_r = side[0]
        top = index
        while parents[top] >= 0 and found.sides[parents[top]] is not None:
            top = int(parents[top])
        limb = "H" if parents[top] == 0 else "F"
        renamed[joint.name] = {
            SPELLINGS[1]: f"{l_or_r}_{part}", SPELLINGS[2]: f"{part}_{l_or_r}", SPELLINGS[3]: f"{l_or_r.upper()}{part.lower()}",
            SPELLINGS[4]: f"{part}_{limb}{l_or_r.upper()}" if quadruped else f"{'near' if side == 'left' else 'off'}_{part}",
        }.get(spelling, f"{part}_{'a' if side == 'left' else 'b'}")
    tops = {j for pair in found.known_pairs for j in (pair.left, pair.right)}
    joints = tuple(JointSpec(renamed[j.name], None if j.parent is None else renamed[j.parent], j.length, j.rotation_order, j.bend,
                             j.length_measured, found.sides[i] if spelling == SPELLINGS[5] and i in tops else None)
                   for i, j in enumerate(definition.joints))
    return SkeletonDefinition(joints, definition.rotation_order)


def run_spellings(quick: bool, final: bool = False) -> None:
    """Every clip in every spelling of :data:`SPELLINGS`, from the same points."""
    rng = np.random.default_rng(7)
    views = [view for view in VIEWS if view[0] in SPELLING_VIEWS]
    table: dict[tuple[str, str], list[tuple[float, float, float]]] = {}
    mirror: dict[tuple[str, str], list[float]] = {}
    for label, group, definition, world in loaded_clips(quick, final):
        print(f"  {'spelling':17s} " + " ".join(f"{v[0]:>24s}" for v in views) + "   (median / p95 / wrong%)")
        rows: dict[str, list[str]] = {}
        for view_label, elevation, kind, metres, noise in views:
            if kind == "pinhole":
                camera = CameraModel.pinhole(60.0, IMAGE)
                view = camera_view(definition, world, 45.0, elevation, camera, distance_sizes=metres / PERSON_METRES)
                options = ReconstructionOptions(smoothing=3, depth="auto", camera=view.camera)
            else:
                view = camera_view(definition, world, 45.0, elevation, CameraModel(), subject_pixels=400.0, image_size=IMAGE)
                options = ReconstructionOptions(smoothing=3, depth="auto", refine=True)
            points = view.points + rng.normal(0, noise, view.points.shape)
            for spelling in SPELLINGS:
                renamed = spelled(definition, spelling, label in QUADRUPEDS)
                result = reconstruct(points, renamed, options=options)
                errors = bone_errors(result.positions, view.camera_positions, definition.parents)
                wrong = wrong_signs(result.positions, view.camera_positions, definition.parents, view.out_of_plane)
                figures = (float(np.nanmedian(errors)), float(np.nanpercentile(errors, 95)), 100 * wrong)
                table.setdefault((view_label, spelling), []).append(figures)
                rows.setdefault(spelling, []).append(f"{figures[0]:6.2f} /{figures[1]:6.1f} /{figures[2]:5.1f}")
                # Without a known left, the whole body's mirror image through the image plane
                # looks the same to an orthographic camera: how far it is from that instead.
                mirrored = bone_errors(result.positions, view.camera_positions * [1, 1, -1], definition.parents)
                mirror.setdefault((view_label, spelling), []).append(float(np.nanmedian(mirrored)))
        for spelling in SPELLINGS:
            example = spelled(definition, spelling, label in QUADRUPEDS).names[-3]
            print(f"  {spelling:17s} " + " ".join(f"{cell:>24s}" for cell in rows[spelling]) + f"   e.g. {example}")
        print(f"  {'(mirror image)':17s} " + " ".join(f"{mirror[(v[0], SPELLINGS[-1])][-1]:>24.2f}" for v in views)
              + "   median of the no-side row against the mirrored body")
    print("\nmedian over the clips of each figure:")
    for spelling in SPELLINGS:
        cells = []
        for view in views:
            rows_ = np.array(table.get((view[0], spelling), [(np.nan,) * 3]))
            cells.append(f"{np.nanmedian(rows_[:, 0]):6.2f} /{np.nanmedian(rows_[:, 1]):6.1f} /{np.nanmedian(rows_[:, 2]):5.1f}")
        same = all(table.get((v[0], spelling)) == table.get((v[0], SPELLINGS[0])) for v in views)
        print(f"  {spelling:17s} " + " ".join(f"{cell:>24s}" for cell in cells) + ("   = own names" if same else ""))
    closer = [np.nanmedian(np.minimum(np.array(table[(v[0], SPELLINGS[-1])])[:, 0], mirror[(v[0], SPELLINGS[-1])]))
              for v in views if (v[0], SPELLINGS[-1]) in table]
    print(f"  {'no side, or mirror':17s} " + " ".join(f"{m:>24.2f}" for m in closer)
          + "   median over the clips of the nearer of the body and its mirror image")


if __name__ == "__main__":
    if "--spellings" in sys.argv:
        run_spellings("--quick" in sys.argv, "--final" in sys.argv)
    else:
        run("--quick" in sys.argv, "--final" in sys.argv, template_seeds_argument(sys.argv))
