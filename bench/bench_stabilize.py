"""Camera motion from the background: accuracy on a synthetic hand-held clip, on real
hand-held footage (as filmed, and dimmed), on the static corpus videos, and speed beside a
bare Lucas-Kanade baseline measured in the same run.

    python bench/bench_stabilize.py [--frames 150] [--against REVISION] [--only synthetic|real|static]

``--against main`` also runs ``tui_mocap/stabilize/camera_motion.py`` as it is at that git
revision (loaded beside today's package), so every figure has yesterday's beside it; the
chained neighbour estimate (each frame fitted to the previous one alone, multiplied out)
runs always.

Synthetic clip (``tui_mocap.synthetic.handheld``): 640x360, the corpus dog walking
(``bvh/animal/mann_dog_example_30fps.bvh``, or the procedural horse without the corpus)
drawn side-on over a textured background; the camera pans after the subject and shakes
(smooth random roll of 1.5 degrees and 3 px peak). The subject mask comes from every 5th
frame's points, as grabbed frames would give it. Targets: root path RMS <= 2% of the
subject's size (against a static camera's view; "as filmed" for comparison), and the
bones' world directions after reconstruction within 1 degree of the static camera's.

Static corpus videos (Muybridge horse, DeepLabCut mouse), no subject mask: the estimated
camera motion should be near zero: the largest shift of the picture's centre and the
largest roll. The Muybridge clip is in fact not one camera: each photograph came from
another of the cameras along the track (the backdrop's post moves about 100 px from one
photograph to the next, the frame number in the corner changes), and each is held for 2-3
video frames; it is expected to be refused as pictures from many cameras.

Real hand-held footage (``video/handheld_person_walking_plaza.mkv``, see the corpus's
SOURCES.md: a man walks towards a hand-held camera on a sunny plaza, 640x360, 250 frames;
no subject mask), then the same frames dimmed here (x0.25 light, x0.3 contrast about the
mean, Gaussian noise of 2 grey levels per channel, seed 0), then dimmed with the walker's
band painted out. No ground truth: jitter, drift to frame 0 and held transforms are read
from the clip as filmed (see ``Yardstick``). On the synthetic clip the same estimators are
compared with the true camera.

Speed: camera estimation on frames already in memory (decoding not counted), against the
bare baseline of one ``cv2.calcOpticalFlowPyrLK`` call per frame on as many fixed corners as
the estimation starts from (200), with the same window and levels. Target: >= 100 frames/s.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct  # noqa: E402
from tui_mocap import stabilize  # noqa: E402
from tui_mocap.stabilize import (CUT, WEAK, SubjectMask, apply_homography, estimate_camera_motion,  # noqa: E402
                                 stabilize_points, subject_mask_from_points)
from tui_mocap.stabilize.camera_motion import TrackingSettings  # noqa: E402
from tui_mocap.synthetic import trotting_horse  # noqa: E402
from tui_mocap.synthetic.handheld import handheld_clip  # noqa: E402
from tui_mocap.video.source import open_source  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT.parent / "shared" / "corpus"
HANDHELD = CORPUS / "video/handheld_person_walking_plaza.mkv"
WALKER = (200, 0, 240, 360)  # source pixels: the band the walking man crosses (painted out as --exclude would)
DOG = CORPUS / "bvh/animal/mann_dog_example_30fps.bvh"
STATIC_VIDEOS = [CORPUS / "video/muybridge_race_horse_gallop.mp4", CORPUS / "video/dlc_openfield_mouse_m3v1.mp4"]


def subject_motion():
    if DOG.exists():
        from tui_mocap import load

        return load(DOG), "corpus dog (mann_dog_example_30fps.bvh)"
    return trotting_horse(frames=300), "procedural horse (corpus absent)"


def bone_angles(a: np.ndarray, b: np.ndarray, parents: np.ndarray) -> np.ndarray:
    """Angle in degrees between the bones of positions ``a`` and ``b`` (frames, joints, 3)."""
    bones = np.flatnonzero(parents >= 0)
    da = a[:, bones] - a[:, parents[bones]]
    db = b[:, bones] - b[:, parents[bones]]
    cos = (da * db).sum(-1) / (np.linalg.norm(da, axis=-1) * np.linalg.norm(db, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


def image_bone_angles(a: np.ndarray, b: np.ndarray, parents: np.ndarray) -> np.ndarray:
    bones = np.flatnonzero(parents >= 0)
    da = a[:, bones] - a[:, parents[bones]]
    db = b[:, bones] - b[:, parents[bones]]
    turn = np.arctan2(da[..., 1], da[..., 0]) - np.arctan2(db[..., 1], db[..., 0])
    return np.degrees(np.abs((turn + np.pi) % (2 * np.pi) - np.pi))


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values ** 2)))


def bench_synthetic(frames: int):
    motion, label = subject_motion()
    clip = handheld_clip(motion, size=(640, 360), frames=frames, seed=1)
    keys = np.arange(0, len(clip.frames), 5)
    mask = subject_mask_from_points(keys, clip.points[keys])
    started = time.perf_counter()
    camera = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, mask)
    masked_rate = len(clip.frames) / (time.perf_counter() - started)
    stabilized = stabilize_points(clip.points, camera.transforms)
    root_error = np.linalg.norm(stabilized[:, 0] - clip.static_points[:, 0], axis=1)
    filmed_error = np.linalg.norm(clip.points[:, 0] - clip.static_points[:, 0], axis=1)
    size = clip.subject_size
    print(f"synthetic hand-held clip: {label}, {len(clip.frames)} frames 640x360, subject {size:.0f} px, "
          f"{len(clip.definition.joints)} points, cuts {camera.cuts}, {masked_rate:.0f} frames/s with the subject mask")
    print(f"  root path RMS  stabilised {rms(root_error):.2f} px = {100 * rms(root_error) / size:.3f}% of the subject "
          f"(target <= 2%); as filmed {rms(filmed_error):.1f} px = {100 * rms(filmed_error) / size:.1f}%")
    corners = np.array([[0.0, 0.0], [640.0, 0.0], [0.0, 360.0], [640.0, 360.0]])
    corner_error = max(np.abs(apply_homography(camera.transforms[f], corners) - apply_homography(clip.truth[f], corners)).max()
                       for f in range(len(clip.frames)))
    print(f"  transform error at the picture's corners: max {corner_error:.2f} px")
    parents = clip.definition.parents
    image_error = image_bone_angles(stabilized, clip.static_points, parents)
    filmed_image = image_bone_angles(clip.points, clip.static_points, parents)
    print(f"  image bone directions vs static camera: stabilised median {np.median(image_error):.3f} max "
          f"{image_error.max():.3f} deg; as filmed median {np.median(filmed_image):.2f} max {filmed_image.max():.2f} deg")
    options = ReconstructionOptions()
    static = reconstruct(clip.static_points, clip.definition, options=options)
    ours = reconstruct(stabilized, clip.definition, options=options)
    filmed = reconstruct(clip.points, clip.definition, options=options)
    world = bone_angles(ours.positions, static.positions, parents)
    world_filmed = bone_angles(filmed.positions, static.positions, parents)
    print(f"  world bone directions vs static camera's reconstruction: stabilised median {np.median(world):.3f} "
          f"p95 {np.percentile(world, 95):.3f} deg (target <= 1); as filmed median {np.median(world_filmed):.2f} "
          f"p95 {np.percentile(world_filmed, 95):.2f} deg")
    return clip, mask


def against_truth(clip, mask, estimators: dict[str, "Estimator"]) -> None:
    """Jitter and drift of each estimator on the synthetic clip, against the true camera:
    the error at the picture's corners and centre, its change from frame to frame (jitter)
    and its size (drift to frame 0)."""
    width, height = clip.size
    points = np.array([[0.0, 0.0], [width, 0.0], [0.0, height], [width, height], [width / 2, height / 2]])
    truth = np.array([apply_homography(m, points) for m in clip.truth])
    print("  against the true camera (error at the picture's corners and centre):")
    for name, estimator in estimators.items():
        try:
            estimate = estimator(clip.frames, clip.size, mask)
        except ValueError as error:  # CameraMotionError, of whichever module's revision
            print(f"    {name:22s} refused: {getattr(error, 'message', error)}")
            continue
        error = np.array([apply_homography(m, points) for m in estimate.transforms]) - truth
        jitter = np.linalg.norm(np.diff(error, axis=0), axis=2).mean(axis=1)
        drift = np.linalg.norm(error, axis=2).mean(axis=1)
        print(f"    {name:22s} jitter median {np.median(jitter):.3f} p90 {np.percentile(jitter, 90):.3f} px; "
              f"drift median {np.median(drift):.2f} max {drift.max():.2f} px; cuts {estimate.cuts}, weak {estimate.weak}; "
              f"{len(clip.frames) / estimate.seconds:.0f} frames/s")


def bench_static_videos(frames: int, modules: dict) -> None:
    """Each stabiliser module on the static corpus videos (decoded again for each)."""
    for path in STATIC_VIDEOS:
        if not path.exists():
            print(f"{path.name}: not found (corpus absent), skipped")
            continue
        for name, module in modules.items():
            with open_source(path) as source:
                info = source.info
                count = min(frames, info.frame_count)
                label = f"{path.name}: {count} frames {info.width}x{info.height}, {name}"
                started = time.perf_counter()
                try:
                    camera = module.estimate_camera_motion((image for _, image in source.frames(0, count)), count,
                                                           (info.width, info.height))
                except ValueError as error:  # CameraMotionError, of whichever module's revision
                    print(f"{label}: refused: {getattr(error, 'message', error)}")
                    continue
                elapsed = time.perf_counter() - started
            centre = np.array([info.width / 2, info.height / 2])
            shift = np.array([np.linalg.norm(apply_homography(m, centre) - centre) for m in camera.transforms])
            roll = np.degrees(np.abs(np.arctan2(camera.transforms[:, 1, 0], camera.transforms[:, 0, 0])))
            scale = np.abs(np.hypot(camera.transforms[:, 0, 0], camera.transforms[:, 1, 0]) - 1)
            print(f"{label}: centre shift max {shift.max():.2f} px (median {np.median(shift):.2f}), roll max "
                  f"{roll.max():.3f} deg, scale change max {100 * scale.max():.2f}%, cuts {len(camera.cuts)}, "
                  f"weak {int((camera.status == WEAK).sum())}, {count / elapsed:.0f} frames/s with decoding")


def bench_speed(frames: np.ndarray, other=None, other_name: str = "") -> None:
    greys = [cv2.cvtColor(f, cv2.COLOR_BGR2GRAY) for f in frames]
    settings = TrackingSettings()
    corners = cv2.goodFeaturesToTrack(greys[0], settings.max_corners, 0.01, 8).astype(np.float32)
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 20, 0.03)

    def baseline() -> None:
        for previous, grey in zip(greys, greys[1:]):
            cv2.calcOpticalFlowPyrLK(previous, grey, corners, None, winSize=(21, 21), maxLevel=3, criteria=criteria)

    def ours() -> None:
        estimate_camera_motion(frames, len(frames), (640, 360), None, settings)

    def best(function) -> float:
        times = []
        for _ in range(3):
            started = time.perf_counter()
            function()
            times.append(time.perf_counter() - started)
        return min(times)

    base, mine = best(baseline), best(ours)
    steps = len(frames) - 1
    print(f"speed at 640x360 (frames in memory): camera estimation {len(frames) / mine:.0f} frames/s (target >= 100); "
          f"bare calcOpticalFlowPyrLK on {len(corners)} corners {steps / base:.0f} frames/s; ours takes {mine / len(frames) / (base / steps):.2f}x "
          "the baseline's time per frame")
    if other is not None:
        theirs = best(lambda: other.estimate_camera_motion(frames, len(frames), (640, 360), None, other.TrackingSettings()))
        print(f"  the stabiliser at {other_name}: {len(frames) / theirs:.0f} frames/s, {theirs / len(frames) / (base / steps):.2f}x "
              f"the bare baseline's time per frame; today's takes {mine / theirs:.2f}x its time")


# Real hand-held footage: measured without ground truth, beside the same run's baselines.

CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01)
Estimator = Callable[[list[np.ndarray], tuple[int, int]], "Estimate"]


@dataclass
class Estimate:
    transforms: np.ndarray  # (frames, 3, 3) source pixels -> the reference's
    cuts: int
    weak: int
    seconds: float


def read_video(path: Path) -> list[np.ndarray]:
    capture = cv2.VideoCapture(str(path))
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            return frames
        frames.append(frame)


def dimmed(frames: list[np.ndarray], brightness: float = 0.25, contrast: float = 0.3, noise: float = 2.0,
           seed: int = 0) -> list[np.ndarray]:
    """The clip as a dim evening would film it: ``brightness`` times the light, ``contrast``
    times the contrast about the mean, and Gaussian sensor noise (grey levels per channel)."""
    rng = np.random.default_rng(seed)
    out = []
    for frame in frames:
        light = frame.astype(np.float32) * brightness
        mean = float(light.mean())
        pixels = mean + contrast * (light - mean) + rng.normal(0.0, noise, light.shape)
        out.append(np.clip(np.round(pixels), 0, 255).astype(np.uint8))
    return out


def _flow(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ahead, ok, _ = cv2.calcOpticalFlowPyrLK(a, b, points.reshape(-1, 1, 2), None, winSize=(31, 31), maxLevel=4, criteria=CRITERIA)
    back, ok_back, _ = cv2.calcOpticalFlowPyrLK(b, a, ahead, None, winSize=(31, 31), maxLevel=4, criteria=CRITERIA)
    round_trip = np.linalg.norm((back - points.reshape(-1, 1, 2)).reshape(-1, 2), axis=1)
    return ahead.reshape(-1, 2), (ok.ravel() == 1) & (ok_back.ravel() == 1) & (round_trip < 0.5)


def _probe(grey: np.ndarray) -> np.ndarray:
    found = cv2.goodFeaturesToTrack(grey, 500, 0.01, 12, blockSize=7)
    return np.zeros((0, 2), np.float32) if found is None else found.reshape(-1, 2)


@dataclass
class Yardstick:
    """The clip as filmed, and its corners' frame-to-frame motion (measured once), read the
    same way whatever variant the estimators saw, so the noise of a dim variant does not
    blur the yardstick:

    - jitter: for each pair of consecutive frames, corners (500, blockSize 7, other than the
      estimators' own) followed by Lucas-Kanade (31 px, 4 levels, forward-backward within
      0.5 px) from one frame to the next; the median distance between where the two frames'
      transforms put each corner in the reference is the residual frame-to-frame motion;
    - drift to frame 0: every 5th frame warped into frame 0's view by its transform, and
      frame 0's corners followed into it: the median displacement (the pictures not lined up);
    - held: the longest run of frames repeating one transform exactly, and how far the
      background moved meanwhile (the median corner step, summed).
    """

    greys: list[np.ndarray]
    steps: list[tuple[np.ndarray, np.ndarray]]  # per pair: corners in frame f - 1 and where they are in f

    @classmethod
    def of(cls, frames: list[np.ndarray]) -> "Yardstick":
        greys = [cv2.cvtColor(f, cv2.COLOR_BGR2GRAY) for f in frames]
        steps = []
        for previous, grey in zip(greys, greys[1:]):
            points = _probe(previous)
            moved, ok = _flow(previous, grey, points)
            steps.append((points[ok], moved[ok]))
        return cls(greys, steps)

    def jitter(self, transforms: np.ndarray) -> np.ndarray:
        out = np.full(len(self.steps), np.nan)
        for f, (before, after) in enumerate(self.steps, start=1):
            if len(before) >= 10:
                residual = apply_homography(transforms[f], after) - apply_homography(transforms[f - 1], before)
                out[f - 1] = np.median(np.linalg.norm(residual, axis=1))
        return out

    def drift(self, transforms: np.ndarray, every: int = 5) -> np.ndarray:
        reference = self.greys[0]
        height, width = reference.shape
        points = _probe(reference)
        out = []
        for f in range(every, len(self.greys), every):
            warped = cv2.warpPerspective(self.greys[f], transforms[f], (width, height))
            inside = cv2.erode(cv2.warpPerspective(np.full_like(reference, 255), transforms[f], (width, height)), np.ones((31, 31), np.uint8))
            xs, ys = np.round(points).astype(int).T
            kept = points[inside[ys, xs] > 0]
            moved, ok = _flow(reference, warped, kept) if len(kept) >= 20 else (kept, np.zeros(len(kept), bool))
            out.append(np.median(np.linalg.norm(moved[ok] - kept[ok], axis=1)) if ok.sum() >= 10 else np.nan)
        return np.array(out)

    def held(self, transforms: np.ndarray) -> tuple[int, float]:
        """The longest run of repeated transforms and the background's motion over it (px)."""
        step = np.array([np.median(np.linalg.norm(a - b, axis=1)) if len(b) else 0.0 for b, a in self.steps])
        best, moved, run, run_moved = 0, 0.0, 0, 0.0
        for f in range(1, len(transforms)):
            if np.array_equal(transforms[f], transforms[f - 1]):
                run, run_moved = run + 1, run_moved + step[f - 1]
                if run > best:
                    best, moved = run, run_moved
            else:
                run, run_moved = 0, 0.0
        return best, moved


def stabiliser(module) -> Estimator:
    def estimate(frames: list[np.ndarray], size: tuple[int, int], subject=None) -> Estimate:
        started = time.perf_counter()
        motion = module.estimate_camera_motion(frames, len(frames), size, subject)
        seconds = time.perf_counter() - started
        return Estimate(motion.transforms, int((motion.status == CUT).sum()), int((motion.status == WEAK).sum()), seconds)
    return estimate


def chained_neighbours(frames: list[np.ndarray], size: tuple[int, int], subject=None) -> Estimate:
    """Each frame fitted to the previous one alone (the same corners, Lucas-Kanade and RANSAC
    as the stabiliser), the steps multiplied out to frame 0; a step that cannot be fitted
    repeats the last transform."""
    started = time.perf_counter()
    greys = [cv2.cvtColor(f, cv2.COLOR_BGR2GRAY) for f in frames]
    mask = None
    if subject is not None and subject.rectangles:
        mask = np.full(greys[0].shape, 255, np.uint8)
        for x, y, w, h in subject.rectangles:
            mask[int(y):int(y + h), int(x):int(x + w)] = 0
    transforms, failed = [np.eye(3)], 0
    for previous, grey in zip(greys, greys[1:]):
        corners = cv2.goodFeaturesToTrack(previous, 200, 0.01, 8, mask=mask)
        matrix = None
        if corners is not None and len(corners) >= 10:
            moved, status, _ = cv2.calcOpticalFlowPyrLK(previous, grey, corners, None, winSize=(21, 21), maxLevel=3)
            ok = status.ravel() == 1
            if ok.sum() >= 10:
                matrix, _ = cv2.estimateAffinePartial2D(moved[ok], corners[ok], method=cv2.RANSAC, ransacReprojThreshold=1.0)
        if matrix is None:
            failed += 1
            transforms.append(transforms[-1])
        else:
            transforms.append(transforms[-1] @ np.vstack([matrix, [0.0, 0.0, 1.0]]))
    return Estimate(np.array(transforms), 0, failed, time.perf_counter() - started)


def module_at(revision: str):
    """``tui_mocap/stabilize/camera_motion.py`` as it was at a git ``revision``, loaded beside
    today's (it imports the package's other modules, which must still offer what it uses)."""
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:tui_mocap/stabilize/camera_motion.py"],
                            check=True, capture_output=True, text=True).stdout
    name = "tui_mocap.stabilize._camera_motion_at_" + revision.replace("/", "_").replace("~", "_").replace("^", "_")
    spec = importlib.util.spec_from_loader(name, loader=None)
    module = importlib.util.module_from_spec(spec)
    module.__package__ = "tui_mocap.stabilize"
    sys.modules[name] = module
    exec(compile(source, f"{revision}:camera_motion.py", "exec"), module.__dict__)
    return module


def report(label: str, frames: list[np.ndarray], yardstick: Yardstick, estimators: dict[str, Estimator], subject=None) -> None:
    size = (frames[0].shape[1], frames[0].shape[0])
    print(f"{label}: {len(frames)} frames {size[0]}x{size[1]}")
    for name, estimator in estimators.items():
        try:
            estimate = estimator(frames, size, subject)
        except ValueError as error:  # CameraMotionError, of whichever module's revision
            print(f"  {name:22s} refused: {getattr(error, 'message', error)}")
            continue
        jitter, drift = yardstick.jitter(estimate.transforms), yardstick.drift(estimate.transforms)
        run, moved = yardstick.held(estimate.transforms)
        print(f"  {name:22s} jitter median {np.nanmedian(jitter):.3f} p90 {np.nanpercentile(jitter, 90):.3f} px; "
              f"drift to frame 0 median {np.nanmedian(drift):.2f} p90 {np.nanpercentile(drift, 90):.2f} px "
              f"({np.isnan(drift).sum()} of {len(drift)} unmeasured); cuts {estimate.cuts}, weak {estimate.weak}; "
              f"longest held {run} frames while the background moved {moved:.0f} px; "
              f"{len(frames) / estimate.seconds:.0f} frames/s")


def bare_stretch_pan(count: int = 80, size: tuple[int, int] = (320, 180)):
    """:func:`tui_mocap.synthetic.bare_wall_pan.bare_wall_pan` (the clip the tests use) in
    colour, as an object with ``frames``, ``size`` and ``truth`` like a hand-held clip's."""
    from types import SimpleNamespace

    from tui_mocap.synthetic.bare_wall_pan import bare_wall_pan

    grey, truth = bare_wall_pan(count, size)
    return SimpleNamespace(frames=[cv2.cvtColor(g, cv2.COLOR_GRAY2BGR) for g in grey], size=size, truth=truth)


def bench_real(estimators: dict[str, Estimator], frames_wanted: int) -> None:
    if not HANDHELD.exists():
        print(f"{HANDHELD.name}: not found (corpus absent), skipped")
        return
    frames = read_video(HANDHELD)[:frames_wanted]
    yardstick = Yardstick.of(frames)
    dim = dimmed(frames)
    report(f"{HANDHELD.name} as filmed", frames, yardstick, estimators)
    report(f"{HANDHELD.name} dimmed (x0.25 light, x0.3 contrast, noise 2 grey levels)", dim, yardstick, estimators)
    report(f"{HANDHELD.name} dimmed, the walker's band {WALKER} painted out", dim, yardstick, estimators,
           SubjectMask(rectangles=(WALKER,)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=150)
    parser.add_argument("--against", metavar="REVISION", help="also run the stabiliser of this git revision (e.g. main)")
    parser.add_argument("--only", choices=("synthetic", "real", "static"), help="run one part")
    args = parser.parse_args()
    estimators: dict[str, Estimator] = {"stabiliser": stabiliser(stabilize)}
    other = module_at(args.against) if args.against else None
    if other is not None:
        estimators[f"stabiliser at {args.against}"] = stabiliser(other)
    estimators["chained neighbours"] = chained_neighbours
    if args.only in (None, "synthetic"):
        clip, mask = bench_synthetic(args.frames)
        against_truth(clip, mask, estimators)
        print("dim pan over a wall whose fine texture stops for 500 px, 80 frames 320x180:")
        against_truth(bare_stretch_pan(), None, estimators)
        bench_speed(np.array(clip.frames), other, args.against or "")
    if args.only in (None, "real"):
        bench_real(estimators, 250)
    if args.only in (None, "static"):
        modules = {"stabiliser": stabilize}
        if other is not None:
            modules[f"stabiliser at {args.against}"] = other
        bench_static_videos(args.frames * 4, modules)


if __name__ == "__main__":
    main()
