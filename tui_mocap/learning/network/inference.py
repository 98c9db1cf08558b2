"""Running the network on a frame: the whole frame at the working scale, each part's map
peaks as candidates, the skeleton tree's exact choice among them (bone lengths, and the
left/right the labels show), sub-pixel peaks and a confidence per point."""

from __future__ import annotations


import cv2
import numpy as np

from ..exemplars import from_scaled, to_scaled
from ..model import Prediction, check_frame_shape
from ..peaks import peak_candidates, subpixel
from ..spatial import SpatialModel, clamped, held_parts, scaled_spatial, sides_kept, solve_tree_either_way
from .augment import STRIDE, map_centres, prepared
from .state import NetworkModel
from .unet import build_network, denormals_flushed, set_threads

CANDIDATES = 8  # map peaks per part handed to the tree
UNARY_WEIGHT = 20.0  # a map's peak of 1 against a bone ~4.5 spreads off for half of it
FLOOR = 0.02  # peaks lower than this are no candidates (but a part always keeps its best)


def heatmaps(model: NetworkModel, image: np.ndarray) -> np.ndarray:
    """``(parts, h, w)`` maps of a frame: the working scale over ``STRIDE``; the mean of the
    frame's maps and its mirror image's (flipped back, left and right parts traded), as the
    network learnt both."""
    import torch

    if model._module is None:
        set_threads()
        network = build_network(model.architecture, model.weights)
        network.eval()
        model._module = network
    frame = prepared(image, model.scale, model.architecture.channels)
    multiple = model.architecture.multiple
    height, width = frame.shape[:2]
    padded = cv2.copyMakeBorder(frame, 0, -height % multiple, 0, -width % multiple, cv2.BORDER_REFLECT101)
    padded = padded.reshape(padded.shape[0], padded.shape[1], -1).transpose(2, 0, 1)
    both = np.ascontiguousarray(np.stack([padded, padded[:, :, ::-1]]))
    with torch.inference_mode(), denormals_flushed():
        maps = model._module(torch.from_numpy(both)).numpy()
    maps = mirror_mean(maps[0], maps[1], model.spatial.partners)
    return maps[:, :-(-height // STRIDE), :-(-width // STRIDE)]


def mirror_mean(maps: np.ndarray, mirror_maps: np.ndarray, partners: np.ndarray) -> np.ndarray:
    """The mean of a frame's ``(parts, h, w)`` maps and those of its mirror image, flipped
    back with each part's map its partner's. On a side whose input length is even (the
    padded frame's), map column j of the mirror image is column ``w - 1 - j`` of the frame.

    >>> m = np.array([[[1.0, 0.0]], [[0.0, 0.0]]]); mirrored = np.array([[[0.0, 0.0]], [[1.0, 0.0]]])
    >>> mirror_mean(m, mirrored, np.array([1, 0]))[0].tolist()
    [[0.5, 0.5]]
    """
    return 0.5 * (maps + mirror_maps[partners][:, :, ::-1])


def log_peak(part_map: np.ndarray, x: int, y: int) -> tuple[float, float]:
    """The peak near (x, y) to a fraction of a pixel: the parabola of :func:`~..peaks.subpixel`
    through the logarithm of its neighbours (exact for a Gaussian peak).

    >>> xs = np.arange(5.0); g = np.exp(-((xs - 2.3) ** 2) / 2)[None, :] * np.ones((3, 1))
    >>> round(log_peak(g.astype(np.float32), 2, 1)[0], 6)
    2.3
    """
    left, top = max(x - 1, 0), max(y - 1, 0)
    logged = np.log(np.clip(part_map[top:y + 2, left:x + 2], 1e-4, None))
    found = subpixel(logged, np.array([[x - left, y - top]]))[0]
    return float(found[0] + left), float(found[1] + top)


def bone_fit(spatial: SpatialModel, points: np.ndarray) -> np.ndarray:
    """(parts,) 1 where a part's distance to its parent is the learnt length, falling off
    over a few spreads (1 at the root).

    >>> from tui_mocap.learning.spatial import learn_spatial
    >>> tree = learn_spatial(np.array([[[0.0, 0.0], [10.0, 0.0]]]), np.array([-1, 0]), np.arange(2))
    >>> bone_fit(tree, np.array([[0.0, 0.0], [10.0, 0.0]])).tolist()
    [1.0, 1.0]
    """
    parents = spatial.parents
    child = parents >= 0
    fit = np.ones(len(points))
    distance = np.linalg.norm(points[child] - points[parents[child]], axis=-1)
    fit[child] = np.exp(-0.5 * ((distance - spatial.length[child]) / spatial.spread[child]) ** 2 / 4.0)
    return fit


def predict_network(model: NetworkModel, image: np.ndarray, fixed: np.ndarray | None = None) -> Prediction:
    """Every part's point on one frame and how sure the network is of it; the parts in
    ``fixed`` (``(parts, 2)``, NaN where free) are held where the user placed them (sure) and
    the rest are solved around them."""
    check_frame_shape(model.frame_shape, image)
    maps = heatmaps(model, image)
    ys, xs = map_centres(STRIDE * maps.shape[1]), map_centres(STRIDE * maps.shape[2])
    candidates, unary, values = [], [], []
    for part_map in maps:
        cells, value = peak_candidates(part_map, CANDIDATES)
        strong = np.maximum(value >= FLOOR, np.arange(len(value)) == 0)
        cells, value = cells[strong], value[strong]
        candidates.append(cells)
        values.append(value)
        unary.append(-UNARY_WEIGHT * value)
    held = held_parts(fixed, len(maps))
    working = [np.stack([xs[c[:, 0]], ys[c[:, 1]]], axis=1) for c in candidates]
    working, unary = clamped(working, unary, None if fixed is None else to_scaled(fixed, model.scale), -UNARY_WEIGHT)
    picked = solve_tree_either_way(scaled_spatial(model.spatial, model.scale), working, unary).picked
    cells = np.array([(0.0, 0.0) if held[p] else log_peak(maps[p], *(int(v) for v in candidates[p][k]))
                      for p, k in enumerate(picked)])
    points = from_scaled(cells * STRIDE + (STRIDE - 1) / 2.0, model.scale)
    if fixed is not None:
        points[held] = fixed[held]  # where the user put them, before the sides are judged
    points = sides_kept(model.spatial, points, fixed)
    strength = np.clip([1.0 if held[p] else values[p][k] for p, k in enumerate(picked)], 0.0, 1.0)
    return Prediction(points, np.where(held, 1.0, strength * bone_fit(model.spatial, points)))
