"""The heatmap network (torch, imported on first use): a small U-Net whose first layer
already halves the input, so nothing runs at the working scale's full resolution; an
encoder to 1/32, dilated convolutions there for a view of the whole pose, a decoder back
to 1/2 with the encoder's maps joined at each level, and one map per part."""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator
from typing import Any

import numpy as np

from .state import Architecture


@functools.cache
def _network_class() -> type:
    import torch
    from torch import nn
    from torch.nn import functional

    def conv(inputs: int, outputs: int, stride: int = 1, dilation: int = 1) -> nn.Module:
        layer = nn.Conv2d(inputs, outputs, 3, stride=stride, padding=dilation, dilation=dilation)
        nn.init.kaiming_normal_(layer.weight, nonlinearity="relu")
        nn.init.zeros_(layer.bias)
        return nn.Sequential(layer, nn.ReLU(inplace=True))

    class HeatmapNetwork(nn.Module):
        def __init__(self, architecture: Architecture) -> None:
            super().__init__()
            widths = architecture.widths
            self.down = nn.ModuleList()
            previous = architecture.channels
            for width in widths:
                self.down.append(nn.Sequential(conv(previous, width, stride=2), conv(width, width)))
                previous = width
            self.middle = nn.ModuleList(conv(widths[-1], widths[-1], dilation=d) for d in architecture.bottleneck_dilations)
            self.up = nn.ModuleList(conv(widths[level + 1] + widths[level], widths[level]) for level in range(len(widths) - 1))
            self.head = nn.Conv2d(widths[0], architecture.parts, 1)
            nn.init.normal_(self.head.weight, std=1e-3)
            nn.init.zeros_(self.head.bias)

        def forward(self, image: torch.Tensor) -> torch.Tensor:
            skips = []
            current = image
            for block in self.down:
                current = block(current)
                skips.append(current)
            for block in self.middle:
                current = current + block(current)
            for level in reversed(range(len(self.up))):
                current = functional.interpolate(current, size=skips[level].shape[-2:], mode="bilinear", align_corners=False)
                current = self.up[level](torch.cat([current, skips[level]], dim=1))
            return self.head(current)

    return HeatmapNetwork


def build_network(architecture: Architecture, weights: dict[str, np.ndarray] | None = None) -> Any:
    """A fresh network (random weights, seeded by the caller) or one holding ``weights``."""
    import torch

    network = _network_class()(architecture)
    if weights is not None:
        network.load_state_dict({name: torch.from_numpy(np.array(value)) for name, value in weights.items()})
    return network


def weights_of(network: Any) -> dict[str, np.ndarray]:
    """The network's state dict as numpy arrays (copies, float32)."""
    return {name: tensor.detach().cpu().numpy().copy() for name, tensor in network.state_dict().items()}


def free_cores(cores: int, load: float) -> int:
    """The cores not already busy (at least one), from the load average: torch's threads
    spin while they wait for each other, so on a machine busy with other work two threads
    measured ~6x slower than one.

    >>> free_cores(2, 0.1), free_cores(2, 1.2), free_cores(8, 30.0)
    (2, 1, 1)
    """
    return int(min(cores, max(1, round(cores - load))))


def set_threads() -> int:
    """Torch's threads set to the free cores this process may run on; returns how many."""
    import os

    import torch

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = 0.0
    threads = free_cores(cores, load)
    torch.set_num_threads(threads)
    return threads


@contextlib.contextmanager
def denormals_flushed() -> Iterator[None]:
    """Denormal numbers read as zero while the network runs (their arithmetic is many times
    slower), and the processor's usual behaviour back afterwards: the flag is the thread's
    global state, which the rest of the program (numpy, tests) expects untouched."""
    import torch

    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)
