"""The two learners behind one pair of calls: the heatmap network when PyTorch imports (the
``learn`` extra), the patch learner otherwise, or the one asked for (``method``, or the
``TUI_MOCAP_LEARNER`` environment variable when the method is ``auto``)."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from .model import LearningError, PartModel, Prediction, Progress, no_progress, predict, train
from .network import torch_available
from .network.state import NetworkModel

METHODS = ("auto", "network", "patches")
LEARNER_VARIABLE = "TUI_MOCAP_LEARNER"
INSTALL_HINT = "pip install 'tui-mocap[learn]' --extra-index-url https://download.pytorch.org/whl/cpu"

LearntModel = PartModel | NetworkModel


def chosen_method(method: str = "auto") -> str:
    """``network`` or ``patches``: the one asked for, or for ``auto`` the environment's
    choice, else the network when torch imports.

    >>> chosen_method("patches")
    'patches'
    """
    if method == "auto":
        method = os.environ.get(LEARNER_VARIABLE, "auto").strip().lower() or "auto"
        source = f"{LEARNER_VARIABLE}={method!r}"
    else:
        source = f"method {method!r}"
    if method not in METHODS:
        raise LearningError(f"{source}: expected one of {', '.join(METHODS)}")
    if method == "patches":
        return "patches"
    if torch_available():
        return "network"
    if method == "network":
        raise LearningError(f"the network learner needs PyTorch, which is not installed: {INSTALL_HINT}")
    return "patches"


def method_of(model: LearntModel) -> str:
    return "network" if isinstance(model, NetworkModel) else "patches"


def learner_said(method: str, seconds: float, reused: bool = False, warm_started: bool = False) -> str:
    """Which learner made a model and how, for the message after a run.

    >>> learner_said("patches", 2.96)
    'the patch learner, 3.0 s'
    >>> learner_said("network", 131.2, warm_started=True)
    'the network, learning on from the last one, 131 s'
    >>> learner_said("network", 131.2, reused=True)
    'the network learnt from these labels before'
    """
    name = "the network" if method == "network" else "the patch learner"
    if reused:
        return f"{name} learnt from these labels before"
    how = ", learning on from the last one" if warm_started else ""
    return f"{name}{how}, {seconds:.0f} s" if seconds >= 10 else f"{name}{how}, {seconds:.1f} s"


def model_said(model: LearntModel, reused: bool = False) -> str:
    """:func:`learner_said` of a model."""
    return learner_said(method_of(model), model.seconds, reused, bool(getattr(model, "warm_started", False)))


def train_any(names: Sequence[str], parents: np.ndarray | None, images: Sequence[np.ndarray], points: np.ndarray,
              progress: Progress = no_progress, method: str = "auto", start: LearntModel | None = None) -> LearntModel:
    """Learn with the chosen learner; the network starts from ``start`` when it is a
    network of the same parts (the patch learner always learns afresh, it is quick)."""
    if chosen_method(method) == "patches":
        return train(names, parents, images, points, progress)
    from .network.training import train_network

    return train_network(names, parents, images, points, progress, start if isinstance(start, NetworkModel) else None)


def predict_any(model: LearntModel, image: np.ndarray, fixed: np.ndarray | None = None) -> Prediction:
    """Every part's point on one frame, by the learner that made ``model``; the parts in
    ``fixed`` (``(parts, 2)``, NaN where free: the user's points) held where they are."""
    if isinstance(model, NetworkModel):
        from .network.inference import predict_network

        return predict_network(model, image, fixed)
    return predict(model, image, fixed)
