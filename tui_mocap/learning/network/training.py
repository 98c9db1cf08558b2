"""Training the heatmap network on the user's labels: the frames at the working scale,
augmented crops around the animal, Adam for a fixed number of steps (so that ~20 frames
of any resolution take the same time: the crops are the same size at the working scale),
from random weights or from a previous network of the same parts with fewer steps."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..model import LearningError, Progress, no_progress, training_set
from ..exemplars import to_scaled
from .augment import Augmentation, batch, prepared, rotation_range, working_scale
from .state import Architecture, NetworkModel
from .unet import build_network, denormals_flushed, set_threads, weights_of

STEPS = 1200  # from random weights
WARM_STEPS = 400  # from a previous network of the same parts (a few more labels)
BATCH = 8
CROP_POSES = 1.6  # a crop's side over the working pose size: the animal and some of its surroundings
LEARNING_RATE = 1e-3
POSITIVE_WEIGHT = 10.0  # the loss near a part counts up to 1 + this: a map of zeros must not be a cheap answer
CLIP_NORM = 1.0  # the gradient's norm is cut to this, so that one odd batch cannot kill the ReLUs
FINAL_RATE = 0.05  # the rate falls (cosine) to this fraction of the first at the last step
RESCALE_TOLERANCE = 0.25  # a warm start keeps the previous working scale while the pose's size is this close
SEED = 0


def crop_side(multiple: int, pose_px: float) -> int:
    """The crop's side: ``CROP_POSES`` working poses, rounded up to the network's multiple.

    >>> crop_side(32, 72.0)
    128
    """
    return int(np.ceil(CROP_POSES * pose_px / multiple) * multiple)


def learning_rate(step: int, steps: int) -> float:
    """Cosine decay from ``LEARNING_RATE`` to ``FINAL_RATE`` of it.

    >>> learning_rate(0, 10) == LEARNING_RATE, round(learning_rate(10, 10) / LEARNING_RATE, 3)
    (True, 0.05)
    """
    fall = 0.5 * (1.0 + np.cos(np.pi * min(step, steps) / max(steps, 1)))
    return float(LEARNING_RATE * (FINAL_RATE + (1.0 - FINAL_RATE) * fall))


def train_network(names: Sequence[str], parents: np.ndarray | None, images: Sequence[np.ndarray], points: np.ndarray,
                  progress: Progress = no_progress, start: NetworkModel | None = None, steps: int | None = None,
                  seed: int = SEED) -> NetworkModel:
    """Learn from ``images`` and their ``(frames, parts, 2)`` labels (NaN = not placed),
    starting from ``start`` when it is a network of the same parts (then with
    ``WARM_STEPS``); ``steps`` overrides the budget; ``seed`` draws the first weights and the
    crops (the same seed, the same network). ``progress`` may raise to cancel."""
    import torch

    began = time.perf_counter()
    progress(0.0, "learning the skeleton")
    labelled = training_set(names, parents, images, points)
    names, images, points = labelled.names, labelled.images, labelled.points
    partners, spatial, size = labelled.partners, labelled.spatial, labelled.size
    architecture = Architecture(len(names))
    warm = start is not None and start.can_start(names, architecture)
    scale = working_scale(size)
    if warm and abs(start.scale / scale - 1.0) <= RESCALE_TOLERANCE:
        scale = start.scale  # the weights learnt the animal at that size; zoom covers the difference
    budget = steps if steps is not None else (WARM_STEPS if warm else STEPS)
    set_threads()
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    network = build_network(architecture, start.weights if warm else None)
    frames = [prepared(image, scale, architecture.channels) for image in images]
    augmentation = Augmentation(crop_side(architecture.multiple, size * scale), rotation_range(points, spatial.heading),
                                partners)
    working_points = to_scaled(points, scale)
    optimiser = torch.optim.Adam(network.parameters(), lr=learning_rate(0, budget))
    network.train()
    with denormals_flushed():
        for step in range(budget):
            if step % 10 == 0:
                progress(0.02 + 0.98 * step / budget, "training the network")
            for group in optimiser.param_groups:
                group["lr"] = learning_rate(step, budget)
            loss = _step(network, optimiser, batch(frames, working_points, augmentation, rng, BATCH))
            if not np.isfinite(loss):
                raise LearningError("the network's training diverged; label a few more frames and learn again")
    progress(1.0, "learnt")
    steps_before = start.steps if warm else 0
    return NetworkModel(names, architecture, weights_of(network), spatial, scale, size, images[0].shape[:2],
                        len(images), time.perf_counter() - began, steps_before + budget, warm)


def _step(network: Any, optimiser: Any, samples: tuple[np.ndarray, np.ndarray, np.ndarray]) -> float:
    """One Adam step on a batch of crops, target maps and which parts are labelled; the loss."""
    import torch

    crops, maps, known = (torch.from_numpy(array) for array in samples)
    weight = (1.0 + POSITIVE_WEIGHT * maps) * known[:, :, None, None]
    loss = (weight * (network(crops) - maps) ** 2).mean()
    optimiser.zero_grad()
    loss.backward()
    torch.nn.utils.clip_grad_norm_(network.parameters(), CLIP_NORM)
    optimiser.step()
    return float(loss.detach())
