"""Labelled frames the pre-labelling learner has never been tuned on, made from real motion:
corpus captures posed by our own forward kinematics and drawn as shaded tapered limbs over a
textured background, seen by a moving pinhole camera (level, or from above), with the body's
own limbs hiding each other. The labels are the projected joints of a few named points per
capture, left/right pairs among them.

    nice python bench/prelabel_rendered.py [--corpus ../shared/corpus] [--quick] [--baseline-24] [--causes]
        [--methods network,patches,NCC] [--learnt 11,24] [--shades both|apart|same]

For every capture, camera and size it learns from 11 and from 24 frames and predicts the same
44 held-out frames (the issue's unseen set learns from 11 and predicts 44), and prints the
median error, PCK at 5 and 10 px per part, left/right swaps counted apart, training time and
prediction rate, beside the patch-correlation baseline of bench_prelabel.py in the same run;
once with the left and right limbs in slightly different shades and once in the same shade.
The baseline runs from 11 frames (from 24 too with ``--baseline-24``, ~20 more minutes).
``--quick`` predicts every 4th held-out frame and renders one size per capture but the first;
``--causes`` tells what makes the sets hard: the level sets again with the camera still and
over an even field.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from rendered_scenes import (CAMERAS, CAPTURES, Camera, RenderedSet, capture_frames, render_capture,  # noqa: E402,F401
                             spread_frames)
from tui_mocap.annotation.sides import name_side  # noqa: E402

# ---- the bench ---------------------------------------------------------------------------

Learner = tuple[str, Callable, Callable]  # label, train(names, parents, images, points), predict(model, image) -> points
FRAMES_RENDERED = 68  # 24 to learn from and 44 held out, spread over the clip
HELD_OUT = 44


def learners(wanted: Sequence[str] | None = None) -> list[Learner]:
    """The learners ``tui_mocap.learning`` has here (the network only where PyTorch imports),
    or those of them named in ``wanted``."""
    from tui_mocap.learning.learners import predict_any, train_any
    from tui_mocap.learning.network import torch_available

    methods = [m for m in ("network", "patches") if m != "network" or torch_available()]
    if wanted is not None:
        methods = [m for m in methods if m in wanted]
    return [(method, lambda *a, m=method: train_any(*a, method=m), lambda model, image: predict_any(model, image).points)
            for method in methods]


def split(frames: int = FRAMES_RENDERED) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(24 to learn from, the 11 of them spread evenly, the 44 held out) of the rendered frames.

    >>> a, b, c = split(); len(a), len(b), len(c), len(np.intersect1d(a, c))
    (24, 11, 44, 0)
    """
    learn = spread_frames(frames, frames - HELD_OUT)
    return learn, learn[spread_frames(len(learn), 11)], np.setdiff1d(np.arange(frames), learn)


def side_pairs(names: list[str]) -> list[tuple[int, int]]:
    """(left, right) indices of the parts named as mirror pairs.

    >>> side_pairs(["head", "lhand", "rhand"])
    [(1, 2)]
    """
    pairs = []
    for n, name in enumerate(names):
        found = name_side(name, names)
        if found is not None and found[0] == "left":
            pairs.append((n, names.index(found[1])))
    return pairs


def swapped(predicted: np.ndarray, truth: np.ndarray, pairs: list[tuple[int, int]], within: float = 10.0) -> np.ndarray:
    """(frames, pairs) the pair's two points each lie within ``within`` px of the other's
    truth, and not both of their own.

    >>> t = np.array([[[0.0, 0.0], [50.0, 0.0]]]); swapped(t[:, ::-1], t, [(0, 1)]).tolist()
    [[True]]
    """
    if not pairs:
        return np.zeros((len(truth), 0), bool)
    left, right = np.array(pairs).T
    own = np.maximum(np.linalg.norm(predicted[:, left] - truth[:, left], axis=-1),
                     np.linalg.norm(predicted[:, right] - truth[:, right], axis=-1))
    other = np.maximum(np.linalg.norm(predicted[:, left] - truth[:, right], axis=-1),
                       np.linalg.norm(predicted[:, right] - truth[:, left], axis=-1))
    return (other <= within) & (own > within)


def score(predicted: np.ndarray, rendered: RenderedSet, held: np.ndarray) -> dict:
    truth, visible = rendered.points[held], rendered.visible[held]
    error = np.linalg.norm(predicted - truth, axis=-1)
    swaps = swapped(predicted, truth, side_pairs(rendered.names))
    return {"median": float(np.median(error)), "pck5": float((error <= 5).mean()), "pck10": float((error <= 10).mean()),
            "pck10_seen": float((error[visible] <= 10).mean()) if visible.any() else float("nan"),
            "pck10_hidden": float((error[~visible] <= 10).mean()) if (~visible).any() else float("nan"),
            "swaps": int(swaps.sum()), "pair_frames": int(swaps.size),
            "part_median": np.median(error, axis=0), "part_pck5": (error <= 5).mean(axis=0),
            "part_pck10": (error <= 10).mean(axis=0)}


def measure(rendered: RenderedSet, learner: Learner, learn: np.ndarray, held: np.ndarray) -> tuple[dict, float, float]:
    """Scores, training seconds and frames predicted per second."""
    _, train, predict = learner
    started = time.perf_counter()
    model = train(rendered.names, rendered.parents, [rendered.images[i] for i in learn], rendered.points[learn])
    trained = time.perf_counter() - started
    started = time.perf_counter()
    predicted = np.array([predict(model, rendered.images[i]) for i in held])
    return score(predicted, rendered, held), trained, len(held) / (time.perf_counter() - started)


def measure_baseline(rendered: RenderedSet, learn: np.ndarray, held: np.ndarray) -> tuple[dict, float, float]:
    from bench_prelabel import baseline_predict

    images, points = [rendered.images[i] for i in learn], rendered.points[learn]
    started = time.perf_counter()
    predicted = np.array([baseline_predict(images, points, rendered.images[i]) for i in held])
    return score(predicted, rendered, held), 0.0, len(held) / (time.perf_counter() - started)


def row(label: str, learnt: int, method: str, result: tuple[dict, float, float], names: list[str]) -> str:
    s, trained, rate = result
    parts = " ".join(f"{n}:{m:.1f}/{k:.2f}" for n, m, k in zip(names, s["part_median"], s["part_pck10"]))
    return (f"{label:<27} {learnt:>3} {method:>8} {s['median']:>7.2f} {s['pck5']:>5.2f} {s['pck10']:>6.2f} "
            f"{s['pck10_seen']:>5.2f} {s['pck10_hidden']:>6.2f} {s['swaps']:>3}/{s['pair_frames']:<4} "
            f"{trained:>6.2f} {rate:>6.2f}  {parts}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--corpus", default=str(Path(__file__).resolve().parents[2] / "shared" / "corpus"))
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--baseline-24", action="store_true", help="the baseline from 24 frames too (twice its time)")
    parser.add_argument("--causes", action="store_true",
                        help="the level sets from 11 frames, again with the camera still and over an even field")
    parser.add_argument("--methods", default="network,patches,NCC",
                        help="which learners, comma-separated (the network only where PyTorch imports)")
    parser.add_argument("--learnt", default="11,24", help="learn from these counts of frames (11, 24)")
    parser.add_argument("--shades", choices=("both", "apart", "same"), default="both",
                        help="the left and right limbs shaded apart, in the same shade, or each in turn")
    args = parser.parse_args()
    corpus = Path(args.corpus)
    wanted = [m.strip() for m in args.methods.split(",") if m.strip()]
    methods = learners(wanted)
    with_baseline = "NCC" in wanted
    counts = {int(c) for c in args.learnt.split(",") if c.strip()}
    shadings = {"both": (True, False), "apart": (True,), "same": (False,)}[args.shades]
    if not methods:
        print("no learner to measure: --methods names none that runs here", file=sys.stderr)
        return 2
    if args.causes:
        return causes(corpus, methods[0])
    learn24, learn11, held = split()
    if args.quick:
        held = held[::4]
    print(f"{FRAMES_RENDERED} frames rendered per set, spread over the capture; learn from 24 or 11 of them, "
          f"predict {len(held)} others. Errors in px; PCK@10 also on the parts seen and hidden behind a limb; "
          "swaps: frames a left/right pair traded places (of pair-frames).")
    print(f"{'set':<27} {'lrn':>3} {'method':>8} {'median':>7} {'PCK5':>5} {'PCK10':>6} {'seen':>5} {'hidden':>6} "
          f"{'swaps':>8} {'train':>6} {'fr/s':>6}  per part median / PCK@10")
    totals: dict[tuple[int, str], list[dict]] = {}
    for number, capture in enumerate(CAPTURES):
        for camera in CAMERAS[:1] if args.quick and number else CAMERAS:
            for sides_differ in shadings:
                motion_frames = capture_frames(capture, corpus)
                rendered = render_capture(capture, camera, spread_frames(motion_frames, FRAMES_RENDERED), corpus,
                                          sides_differ, seed=number)
                label = f"{rendered.label} {'L/R' if sides_differ else 'same'}"
                for learn in [learn for learn in (learn11, learn24) if len(learn) in counts]:
                    results = [(name, measure(rendered, (name, t, p), learn, held)) for name, t, p in methods]
                    if with_baseline and (len(learn) == 11 or args.baseline_24):
                        results.append(("NCC", measure_baseline(rendered, learn, held)))
                    for name, result in results:
                        print(row(label, len(learn), name, result, rendered.names), flush=True)
                        totals.setdefault((len(learn), name), []).append(result[0])
                    if results[-1][0] == "NCC":
                        ratio = results[0][1][0]["median"] / results[-1][1][0]["median"]
                        print(f"{'':<27} {'':>3} {'ratio':>8} {ratio:>7.2f}  ({methods[0][0]} / NCC median error)")
    print("\nover every set (median of the sets' medians, mean PCK; swaps summed):")
    for (learnt, name), scores in sorted(totals.items()):
        swaps, pairs = sum(s["swaps"] for s in scores), sum(s["pair_frames"] for s in scores)
        print(f"  learnt from {learnt:>2}  {name:>8}: median {np.median([s['median'] for s in scores]):6.2f} px, "
              f"PCK@5 {np.mean([s['pck5'] for s in scores]):.2f}, PCK@10 {np.mean([s['pck10'] for s in scores]):.2f}, "
              f"swaps {swaps}/{pairs}  (target from 11: median <= 5 px, PCK@10 >= 0.85)")
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    return 0


def causes(corpus: Path, learner: Learner) -> int:
    """What makes the sets hard: each capture's level set from 11 frames (every 4th held-out
    frame predicted), as rendered, with the camera still (no turn round the subject; it
    still follows the root), over an even grey field, and both."""
    _, learn11, held = split()
    still = Camera("still", CAMERAS[0].elevation, 0.0, CAMERAS[0].size)
    print(f"{learner[0]}, learnt from 11, {len(held[::4])} predicted: median px / PCK@10")
    print(f"{'capture':<10} {'as rendered':>12} {'camera still':>12} {'even field':>12} {'both':>12}")
    for number, capture in enumerate(CAPTURES):
        cells = []
        for camera, plain in ((CAMERAS[0], False), (still, False), (CAMERAS[0], True), (still, True)):
            rendered = render_capture(capture, camera, spread_frames(capture_frames(capture, corpus), FRAMES_RENDERED),
                                      corpus, True, seed=number, plain_field=plain)
            result = measure(rendered, learner, learn11, held[::4])[0]
            cells.append(f"{result['median']:.1f}/{result['pck10']:.2f}")
        print(f"{capture.label:<10} " + " ".join(f"{cell:>12}" for cell in cells), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
