"""Pre-labelling from a few hand-labelled frames, on DeepLabCut's open-field mouse
(``../shared/corpus/video/dlc_openfield_labeled_m4s1``: 116 frames, 640x480, 4 parts,
CollectedData_Pranav.csv): the network learner, the patch learner and the per-part
normalised cross-correlation baseline (each part's 32 px patches from the learnt frames,
best match over the whole frame) side by side in one run.

    nice python bench/bench_prelabel.py [--corpus ../shared/corpus] [--quick] [--methods network,patches,NCC] [--seeds K]

Learns from every 5th frame (24) and predicts the other 92, then from 10 and from 5 frames
evenly spread (a learning curve); reports per method the median error, PCK at 5 and 10 px
(per part too), the training time (wall and CPU seconds), the prediction rate and the peak
memory so far (max RSS). Then the warm start: the network learnt from the 10 frames learns
on from the 24 with its shorter budget, beside learning the 24 from random weights.
Without PyTorch (the ``learn`` extra) the network's rows and the warm start are left out,
with a line saying so. ``--quick`` predicts every 4th held-out frame only. ``--seeds K``,
instead of the table, learns the 24 frames' network with each of K training seeds (the first
weights and the crops drawn), to show how far one run's figures are from another's.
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
from tui_mocap.learning.learners import INSTALL_HINT, predict_any, train_any  # noqa: E402
from tui_mocap.learning.network import torch_available  # noqa: E402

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


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def timed(work):
    """``work()``'s result, its wall and CPU seconds."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = work()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def print_row(count: int | str, name: str, score: dict, train_wall: float, train_cpu: float, rate: float | None,
              bodyparts: list[str]) -> None:
    speed = "-" if rate is None else f"{rate:.2f}"
    parts = " ".join(f"{p}:{m:.1f}/{k:.2f}" for p, m, k in zip(bodyparts, score["part_median"], score["part_pck10"]))
    print(f"{count:>11} {name:>8} {score['median']:>9.2f} {score['pck5']:>6.2f} {score['pck10']:>6.2f} "
          f"{train_wall:>7.1f} {train_cpu:>7.1f} {speed:>8} {peak_mib():>7.0f}  {parts}", flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--corpus", default=str(Path(__file__).resolve().parents[2] / "shared" / "corpus"))
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--methods", default="network,patches,NCC", help="which rows, comma-separated")
    parser.add_argument("--seeds", type=int, default=1, metavar="K",
                        help="instead of the table: the network from 24 frames learnt with each of K training seeds")
    args = parser.parse_args()
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    folder = Path(args.corpus) / "video" / "dlc_openfield_labeled_m4s1"
    labels = read_dlc_csv(folder / "CollectedData_Pranav.csv")
    images = [cv2.imread(str(folder / index.rsplit("/", 1)[-1])) for index in labels.index]
    frames = len(images)
    print(f"{folder.name}: {frames} frames, {images[0].shape[1]}x{images[0].shape[0]}, parts {', '.join(labels.bodyparts)}")
    if "network" in methods and not torch_available():
        print(f"network: PyTorch is not installed, its rows and the warm start are left out ({INSTALL_HINT})")
        methods.remove("network")
    print(f"{'learnt from':>11} {'method':>8} {'median px':>9} {'PCK@5':>6} {'PCK@10':>6} {'train s':>7} {'CPU s':>7} "
          f"{'frames/s':>8} {'peak MiB':>7}  per part median px / PCK@10")
    if args.seeds > 1:
        if "network" not in methods:
            print("--seeds: the seeds are the network's, and it is not among the methods here")
            return 1
        seed_spread(labels, images, args.seeds, args.quick)
        return 0
    networks = {}
    for count in (24, 10, 5):
        learn = np.arange(0, frames, 5) if count == 24 else np.linspace(0, frames - 1, count).round().astype(int)
        held = np.setdiff1d(np.arange(frames), learn)
        if args.quick:
            held = held[::4]
        truth = labels.points[held]
        medians = {}
        for method in methods:
            learnt = [images[i] for i in learn]
            if method == "NCC":
                found, wall, _ = timed(lambda: np.array([baseline_predict(learnt, labels.points[learn], images[i]) for i in held]))
                model, train_wall, train_cpu = None, 0.0, 0.0
            else:
                model, train_wall, train_cpu = timed(lambda: train_any(labels.bodyparts, None, learnt, labels.points[learn],
                                                                       method=method))
                found, wall, _ = timed(lambda: np.array([predict_any(model, images[i]).points for i in held]))
            score = scores(found, truth)
            medians[method] = score["median"]
            print_row(count, method, score, train_wall, train_cpu, len(held) / wall, labels.bodyparts)
            if method == "network":
                networks[count] = (model, train_wall, train_cpu)
        if "NCC" in medians:
            ratios = ", ".join(f"{m} {medians[m] / medians['NCC']:.2f}" for m in medians if m != "NCC")
            if ratios:
                print(f"{'':>11} median error over NCC's: {ratios}")
    if 24 in networks and 10 in networks:
        warm_start(labels, images, networks, args.quick)
    return 0


def seed_spread(labels, images: list[np.ndarray], seeds: int, quick: bool) -> None:
    """The network from 24 frames learnt with each of ``seeds`` training seeds (the first
    weights and the crops drawn): how far one run's figures are from another's."""
    from tui_mocap.learning.network.training import SEED, train_network

    frames = len(images)
    learn = np.arange(0, frames, 5)
    held = np.setdiff1d(np.arange(frames), learn)[:: 4 if quick else 1]
    medians, pcks = [], []
    for seed in range(SEED, SEED + seeds):
        model, wall, cpu = timed(lambda: train_network(labels.bodyparts, None, [images[i] for i in learn],
                                                       labels.points[learn], seed=seed))
        found, rate_wall, _ = timed(lambda: np.array([predict_any(model, images[i]).points for i in held]))
        score = scores(found, labels.points[held])
        medians.append(score["median"])
        pcks.append(score["pck10"])
        print_row(f"24, seed {seed}", "network", score, wall, cpu, len(held) / rate_wall, labels.bodyparts)
    print(f"{'':>11} over {seeds} seeds: median {min(medians):.2f}-{max(medians):.2f} px (mean {np.mean(medians):.2f}), "
          f"PCK@10 {min(pcks):.2f}-{max(pcks):.2f} (mean {np.mean(pcks):.2f})")


def warm_start(labels, images: list[np.ndarray], networks: dict, quick: bool) -> None:
    """Learning the 24 frames on from the 10-frame network, beside the 24 from random weights."""
    frames = len(images)
    learn = np.arange(0, frames, 5)
    held = np.setdiff1d(np.arange(frames), learn)[:: 4 if quick else 1]
    first, (cold, cold_wall, cold_cpu) = networks[10][0], networks[24]
    model, wall, cpu = timed(lambda: train_any(labels.bodyparts, None, [images[i] for i in learn], labels.points[learn],
                                               method="network", start=first))
    found = np.array([predict_any(model, images[i]).points for i in held])
    print("warm start: the 10-frame network learning on from 24 frames, beside the 24 from random weights (above)")
    print_row("24 (warm)", "network", scores(found, labels.points[held]), wall, cpu, None, labels.bodyparts)
    print(f"{'':>11} {model.steps - first.steps} steps against {cold.steps}; training {wall / cold_wall:.2f} of the "
          f"cold start's wall time, {cpu / max(cold_cpu, 1e-9):.2f} of its CPU time")


if __name__ == "__main__":
    raise SystemExit(main())
