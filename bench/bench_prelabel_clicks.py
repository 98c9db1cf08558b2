"""The clicks pre-labelling saves on a grabbed-frames project of a quadruped: the procedural
horse video (the mark-up tests' generator: 30 frames, a stride and a quarter, the horse
crossing the picture, drawn as 3 px lines), every frame grabbed, at the generator's own
192x108 and at 640x360 (the same lines on a pose three times the size), and the tracker's
video of the same horse as textured discs, one texture per joint (480x270, 60 fps); the
user marks k frames with the true joints, the project's pre-labelling predicts the others,
and each predicted point within 5 px of the truth is a placement the user did not make.

    nice python bench/bench_prelabel_clicks.py [--frames 30] [--marked 2 5 10]

Beside it, in the same run, the mark-up's own guide without learning: the nearest marked
frame's points carried over. And where the frames to label next (least sure first) send the
user: the wrong points (over 5 px) on the first 3 and 5 frames of that order, against the
same number of frames taken at random (the mean over every choice: the share of wrong points
times the frames).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from markup_projects import horse_frames, make_project, tracking_project  # noqa: E402

from tui_mocap.annotation.history import apply_edit  # noqa: E402
from tui_mocap.learning.project_prelabel import fill_predicted, frames_to_label, plan_prelabel, run_prelabel  # noqa: E402
from tui_mocap.markup_editor.session import MarkupSession  # noqa: E402

SAVED_WITHIN_PX = 5.0  # a predicted point this near the truth needs no click
VIDEO_FRAMES = 30  # longer, and the trotting horse leaves the picture
VIDEOS = ((192, 108), (640, 360), None)  # line drawings at two sizes; the textured discs


@dataclass(frozen=True)
class ClickCount:
    marked: int  # frames the user marked
    needed: int  # placements on the other frames without help
    saved: int  # predicted points within SAVED_WITHIN_PX of the truth
    carried: int  # the nearest marked frame's points within SAVED_WITHIN_PX (no learning)
    wrong_first: dict[int, int]  # frames visited in the least-sure order -> wrong points on them
    wrong_random: dict[int, float]  # the same number of frames at random -> wrong points expected
    seconds: float  # learning and predicting


def marked_frames(frame_count: int, marked: int) -> np.ndarray:
    """The frames a user marks first: spread over the grabbed frames.

    >>> marked_frames(30, 5).tolist()
    [0, 7, 14, 22, 29]
    """
    return np.linspace(0, frame_count - 1, marked).round().astype(np.int64)


def carried_points(truth: np.ndarray, marked: np.ndarray) -> np.ndarray:
    """(frames, joints, 2) each frame given its nearest marked frame's true points.

    >>> carried_points(np.arange(4.0)[:, None, None].repeat(2, -1), np.array([0, 3]))[:, 0, 0].tolist()
    [0.0, 0.0, 3.0, 3.0]
    """
    nearest = marked[np.abs(np.arange(len(truth))[:, None] - marked[None]).argmin(axis=1)]
    return truth[nearest]


def wrong_on_first(wrong: np.ndarray, order: list[int], counts: tuple[int, ...]) -> tuple[dict[int, int], dict[int, float]]:
    """Wrong points per frame ``wrong`` (frames,) on the first ``n`` frames of ``order``, and
    the number expected on ``n`` frames picked at random among those ordered.

    >>> wrong_on_first(np.array([0, 3, 1, 0]), [1, 2, 0, 3], (1, 2))
    ({1: 3, 2: 4}, {1: 1.0, 2: 2.0})
    """
    mean = float(wrong[order].mean()) if order else 0.0
    return ({n: int(wrong[order[:n]].sum()) for n in counts}, {n: mean * min(n, len(order)) for n in counts})


def count_clicks(folder: Path, truth: np.ndarray, marked: np.ndarray, visits: tuple[int, ...] = (3, 5)) -> ClickCount:
    """Mark ``marked`` frames of the project at ``folder`` with ``truth`` (frames, joints, 2)
    as the user would (the horse template, every joint placed), pre-label the rest and count."""
    session = MarkupSession.open(folder)
    try:
        session.apply_template("horse")
        for frame in marked.tolist():
            session.select_frame(frame)
            for joint in range(len(session.skeleton.joints)):
                session.select_joint(joint)
                session.place(*truth[frame, joint])
        started = time.perf_counter()
        plan = plan_prelabel(session.markup)
        result = run_prelabel(plan, session.images.read_fresh)
        seconds = time.perf_counter() - started
        markup = session.markup
        apply_edit(markup, fill_predicted(markup, result))
        predicted = result.frames
        close = np.linalg.norm(markup.points[predicted] - truth[predicted], axis=-1) <= SAVED_WITHIN_PX
        close &= markup.suggested[predicted]
        carried = np.linalg.norm(carried_points(truth, marked)[predicted] - truth[predicted], axis=-1) <= SAVED_WITHIN_PX
        wrong = np.zeros(len(truth), np.int64)
        wrong[predicted] = (~close).sum(axis=1)
        order = frames_to_label(result, len(predicted))
        first, random = wrong_on_first(wrong, order, visits)
        return ClickCount(len(marked), int(predicted.size * truth.shape[1]), int(close.sum()), int(carried.sum()),
                          first, random, seconds)
    finally:
        session.project.close()


def grabbed_horse(folder: Path, frames: int, size: tuple[int, int] | None, video_frames: int = VIDEO_FRAMES) -> np.ndarray:
    """A project of ``frames`` frames grabbed evenly from the procedural horse video (drawn
    in lines at ``size``; None: the tracker's textured discs at 480x270); its true points
    (frames, joints, 2)."""
    if size is None:
        made, points, _ = tracking_project(folder.parent, video_frames)
        grabbed = np.linspace(0, video_frames - 1, frames).round().astype(np.int64)
        images = [cv2.imread(str(path)) for path in sorted((made / "frames").glob("*"))]
        make_project(folder, [images[i] for i in grabbed])
        return points[grabbed]
    images, points, _ = horse_frames(video_frames, *size)
    grabbed = np.linspace(0, video_frames - 1, frames).round().astype(np.int64)
    make_project(folder, [images[i] for i in grabbed], step=1)
    return points[grabbed]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=30, help="frames grabbed (default 30)")
    parser.add_argument("--marked", type=int, nargs="+", default=[2, 5, 10])
    args = parser.parse_args()
    if not max(args.marked) < args.frames <= VIDEO_FRAMES:
        parser.error(f"--frames: between {max(args.marked) + 1} (more than are marked) and {VIDEO_FRAMES} (the video)")
    print(f"procedural horse, {VIDEO_FRAMES} frames, {args.frames} grabbed; "
          f"a point within {SAVED_WITHIN_PX:g} px of the truth is a click saved")
    print(f"{'size':>7} {'marked':>6} {'needed':>6} {'saved':>6} {'share':>6} {'carried':>7} {'share':>6} {'ratio':>6} "
          f"{'wrong on first 3 / random':>26} {'first 5 / random':>17} {'learn+predict s':>15}")
    for size in VIDEOS:
        for marked in args.marked:
            with tempfile.TemporaryDirectory() as scratch:
                folder = Path(scratch) / "horse.mocap"
                truth = grabbed_horse(folder, args.frames, size)
                count = count_clicks(folder, truth, marked_frames(args.frames, marked))
            print_count("discs" if size is None else f"{size[0]}x{size[1]}", count)
    print("ratio: clicks saved by learning over those the carried guide saves")
    return 0


def print_count(size: str, count: ClickCount) -> None:
    ratio = count.saved / count.carried if count.carried else float("inf")
    print(f"{size:>7} {count.marked:>6} {count.needed:>6} {count.saved:>6} {count.saved / count.needed:>6.2f} "
          f"{count.carried:>7} {count.carried / count.needed:>6.2f} {ratio:>6.2f} "
          f"{count.wrong_first[3]:>15} / {count.wrong_random[3]:<8.1f} "
          f"{count.wrong_first[5]:>8} / {count.wrong_random[5]:<6.1f} "
          f"{count.seconds:>15.1f}", flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
