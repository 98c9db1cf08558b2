"""A learnt network as plain data (no torch): its architecture's numbers, its weights as
named numpy arrays, the skeleton tree and the working scale, so that it can be cached as
named arrays and checked for a warm start without importing torch."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..spatial import SpatialModel


@dataclass(frozen=True)
class Architecture:
    parts: int
    widths: tuple[int, ...] = (16, 24, 32, 48, 64)  # channels at strides 2, 4, 8, 16, 32
    bottleneck_dilations: tuple[int, ...] = (1, 2)  # extra convs at the coarsest level, for a pose-wide view
    channels: int = 3  # the input's colour channels (1: grey, as networks cached before colour were)

    def as_array(self) -> np.ndarray:
        """The numbers as one integer array (for the cache).

        >>> Architecture.from_array(Architecture(3).as_array()) == Architecture(3)
        True
        >>> Architecture.from_array(Architecture(3).as_array()[:-1]).channels  # cached before colour
        1
        """
        return np.array([self.parts, len(self.widths), *self.widths, len(self.bottleneck_dilations),
                         *self.bottleneck_dilations, self.channels], np.int64)

    @staticmethod
    def from_array(numbers: np.ndarray) -> Architecture:
        values = [int(v) for v in numbers]
        depth = values[1]
        widths = tuple(values[2:2 + depth])
        end = 3 + depth + values[2 + depth]
        dilations = tuple(values[3 + depth:end])
        channels = values[end] if len(values) > end else 1
        return Architecture(values[0], widths, dilations, channels)

    @property
    def multiple(self) -> int:
        """Input sides must be a multiple of this (the coarsest level's stride)."""
        return 2 ** len(self.widths)


@dataclass
class NetworkModel:
    names: list[str]
    architecture: Architecture
    weights: dict[str, np.ndarray]  # the state dict as numpy arrays
    spatial: SpatialModel
    scale: float  # the working scale over the frame's
    size: float  # the labelled pose's size in px
    frame_shape: tuple[int, int]  # (height, width) of the frames learnt from
    frames_learnt: int
    seconds: float
    steps: int  # training steps taken, counting those of the model it started from
    warm_started: bool = False
    _module: object | None = field(default=None, repr=False, compare=False)  # the built torch module, once run

    def can_start(self, names: list[str], architecture: Architecture) -> bool:
        """Whether a network for ``names`` and ``architecture`` can start from these weights."""
        return list(self.names) == list(names) and self.architecture == architecture
