"""From per-frame 2D joint points to 3D positions and BVH rotations (Taylor 2000).

The names below load :mod:`.from_points` (and its solvers) on first use, so reading a
project, which only needs :mod:`.settings`, does not pay for them.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_FROM_POINTS = ("Reconstruction", "ReconstructionError", "ReconstructionOptions", "image_to_world", "reconstruct",
                "world_to_image")

__all__ = list(_FROM_POINTS)


def __getattr__(name: str) -> Any:
    if name in _FROM_POINTS:
        return getattr(import_module(".from_points", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
