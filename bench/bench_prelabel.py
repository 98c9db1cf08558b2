"""Pre-labelling from a few hand-labelled frames, on DeepLabCut's open-field mouse
(``../shared/corpus/video/dlc_openfield_labeled_m4s1``: 116 frames, 640x480, 4 parts,
CollectedData_Pranav.csv), beside the per-part normalised cross-correlation baseline
(each part's 32 px patches from the learnt frames, best match over the whole frame)
measured in the same run.

    nice python bench/bench_prelabel.py [--corpus ../shared/corpus] [--quick]

Learns from every 5th frame (24) and predicts the other 92, then from 10 and from 5 frames
evenly spread (a learning curve); reports the median error, PCK at 5 and 10 px per part,
the training time, the prediction rate and the peak memory (max RSS). ``--quick`` predicts
every 4th held-out frame only.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tui_mocap.formats.dlc_csv import read_dlc_csv  # noqa: E402
from tui_mocap.learning.model import predict, train  # noqa: E402

BASELINE_PATCH = 32


def baseline_predict(images: list[np.ndarray], points: np.ndarray, image: np.ndarray) -> np.ndarray:
    """Each part where one of its labelled patches correlates best over the whole frame."""
    half = BASELINE_PATCH // 2
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    found = np.zeros((points.shape[1], 2))
    for part in range(points.shape[1]):
        best = -2.0
        for source, labels in zip(images, points):
            x, y = (int(round(v)) for v in labels[part])
            patch = cv2.cvtColor(source, cv2.COLOR_BGR2GRAY)[max(0, y - half):y + half, max(0, x - half):x + half]
            if patch.shape[0] < 4 or patch.shape[1] < 4:
                continue
            result = cv2.matchTemplate(grey, patch, cv2.TM_CCOEFF_NORMED)
            _, value, _, (bx, by) = cv2.minMaxLoc(result)
            if value > best:
                best = value
                found[part] = (bx + min(half, x), by + min(half, y))
    return found


def scores(predicted: np.ndarray, truth: np.ndarray) -> dict[str, np.ndarray | float]:
    error = np.linalg.norm(predicted - truth, axis=-1)
    return {"median": float(np.median(error)), "pck5": float((error <= 5).mean()), "pck10": float((error <= 10).mean()),
            "part_median": np.median(error, axis=0), "part_pck5": (error <= 5).mean(axis=0),
            "part_pck10": (error <= 10).mean(axis=0)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--corpus", default=str(Path(__file__).resolve().parents[2] / "shared" / "corpus"))
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    folder = Path(args.corpus) / "video" / "dlc_openfield_labeled_m4s1"
    labels = read_dlc_csv(folder / "CollectedData_Pranav.csv")
    images = [cv2.imread(str(folder / index.rsplit("/", 1)[-1])) for index in labels.index]
    frames = len(images)
    print(f"{folder.name}: {frames} frames, {images[0].shape[1]}x{images[0].shape[0]}, parts {', '.join(labels.bodyparts)}")
    print(f"{'learnt from':>12} {'method':>9} {'median px':>9} {'PCK@5':>6} {'PCK@10':>6} {'train s':>8} {'frames/s':>8}  "
          "per part median px / PCK@10")
    for count in (24, 10, 5):
        learn = np.arange(0, frames, 5) if count == 24 else np.linspace(0, frames - 1, count).round().astype(int)
        held = np.setdiff1d(np.arange(frames), learn)
        if args.quick:
            held = held[::4]
        truth = labels.points[held]
        started = time.perf_counter()
        model = train(labels.bodyparts, None, [images[i] for i in learn], labels.points[learn])
        trained = time.perf_counter() - started
        started, cpu = time.perf_counter(), time.process_time()
        ours = np.array([predict(model, images[i]).points for i in held])
        rate = len(held) / (time.perf_counter() - started)
        cpu_rate = len(held) / (time.process_time() - cpu)
        rows = [("ours", scores(ours, truth), trained, rate)]
        print(f"{'':>12} (ours: {cpu_rate:.2f} frames per CPU second; the machine's other load counts in frames/s)")
        if count == 24 or not args.quick:
            started = time.perf_counter()
            base = np.array([baseline_predict([images[i] for i in learn], labels.points[learn], images[i]) for i in held])
            rows.append(("NCC", scores(base, truth), 0.0, len(held) / (time.perf_counter() - started)))
        for name, score, seconds, speed in rows:
            parts = " ".join(f"{p}:{m:.1f}/{k:.2f}" for p, m, k in zip(labels.bodyparts, score["part_median"], score["part_pck10"]))
            print(f"{count:>12} {name:>9} {score['median']:>9.2f} {score['pck5']:>6.2f} {score['pck10']:>6.2f} "
                  f"{seconds:>8.2f} {speed:>8.2f}  {parts}")
        if len(rows) == 2:
            print(f"{'':>12} {'ratio':>9} {rows[0][1]['median'] / rows[1][1]['median']:>9.2f}  (ours / NCC median error)")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory {peak:.0f} MiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
