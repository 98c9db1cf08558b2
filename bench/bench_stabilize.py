"""Camera motion from the background: accuracy on a synthetic hand-held clip, the static
corpus videos, and speed beside a bare Lucas-Kanade baseline measured in the same run.

    python bench/bench_stabilize.py [--frames 150]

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

Speed: camera estimation on frames already in memory (decoding not counted), against the
bare baseline of one ``cv2.calcOpticalFlowPyrLK`` call per frame on as many fixed corners as
the estimation starts from (200), with the same window and levels. Target: >= 100 frames/s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tui_mocap.reconstruction.from_points import ReconstructionOptions, reconstruct  # noqa: E402
from tui_mocap.stabilize import apply_homography, estimate_camera_motion, stabilize_points, subject_mask_from_points  # noqa: E402
from tui_mocap.stabilize.camera_motion import CameraMotionError, TrackingSettings  # noqa: E402
from tui_mocap.synthetic import trotting_horse  # noqa: E402
from tui_mocap.synthetic.handheld import handheld_clip  # noqa: E402
from tui_mocap.video.source import open_source  # noqa: E402

CORPUS = Path(__file__).resolve().parent.parent.parent / "shared" / "corpus"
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


def bench_synthetic(frames: int) -> np.ndarray:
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
    return np.array(clip.frames)


def bench_static_videos(frames: int) -> None:
    for path in STATIC_VIDEOS:
        if not path.exists():
            print(f"{path.name}: not found (corpus absent), skipped")
            continue
        with open_source(path) as source:
            info = source.info
            count = min(frames, info.frame_count)
            started = time.perf_counter()
            try:
                camera = estimate_camera_motion((image for _, image in source.frames(0, count)), count, (info.width, info.height))
            except CameraMotionError as error:
                print(f"{path.name}: {count} frames {info.width}x{info.height}: refused: {error.message}")
                continue
            elapsed = time.perf_counter() - started
        centre = np.array([info.width / 2, info.height / 2])
        shift = np.array([np.linalg.norm(apply_homography(m, centre) - centre) for m in camera.transforms])
        roll = np.degrees(np.abs(np.arctan2(camera.transforms[:, 1, 0], camera.transforms[:, 0, 0])))
        scale = np.abs(np.hypot(camera.transforms[:, 0, 0], camera.transforms[:, 1, 0]) - 1)
        print(f"{path.name}: {count} frames {info.width}x{info.height}: centre shift max {shift.max():.2f} px "
              f"(median {np.median(shift):.2f}), roll max {roll.max():.3f} deg, scale change max {100 * scale.max():.2f}%, "
              f"cuts {len(camera.cuts)}, {count / elapsed:.0f} frames/s with decoding")


def bench_speed(frames: np.ndarray) -> None:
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=150)
    args = parser.parse_args()
    frames = bench_synthetic(args.frames)
    bench_speed(frames)
    bench_static_videos(args.frames * 4)


if __name__ == "__main__":
    main()
