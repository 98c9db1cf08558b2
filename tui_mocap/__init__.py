"""tui-mocap: markerless motion capture and motion playback in the terminal.

The core (everything outside :mod:`tui_mocap.ui`) imports neither Textual nor Rich.
The names below load their modules on first use, so ``tui-mocap --version`` (and any
command that needs only a part) does not import the whole package.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # typing itself costs --version a fifth of its time; type checkers read this as True
if TYPE_CHECKING:
    from typing import Any

    from .errors import BvhError, MotionFileError
    from .motion_files import load, save
    from .kinematics import forward_kinematics, positions
    from .motion import Motion
    from .skeleton import EndSite, Joint, Skeleton

__version__ = "0.1.0"

_HOMES = {
    "BvhError": "errors", "MotionFileError": "errors",
    "load": "motion_files", "save": "motion_files",
    "forward_kinematics": "kinematics", "positions": "kinematics",
    "Motion": "motion",
    "EndSite": "skeleton", "Joint": "skeleton", "Skeleton": "skeleton",
}

__all__ = [
    "BvhError", "EndSite", "Joint", "Motion", "MotionFileError", "Skeleton",
    "forward_kinematics", "load", "positions", "save", "__version__",
]


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
