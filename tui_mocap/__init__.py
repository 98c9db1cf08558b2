"""tui-mocap: markerless motion capture and motion playback in the terminal.

The core (everything outside :mod:`tui_mocap.ui`) imports neither Textual nor Rich.
"""

from __future__ import annotations

from .errors import BvhError, MotionFileError
from .motion_files import load, save
from .kinematics import forward_kinematics, positions
from .motion import Motion
from .skeleton import EndSite, Joint, Skeleton

__version__ = "0.1.0"

__all__ = [
    "BvhError", "EndSite", "Joint", "Motion", "MotionFileError", "Skeleton",
    "forward_kinematics", "load", "positions", "save", "__version__",
]
