"""The capture screen of ``tui-mocap annotate``: source view, saved view, grabbing."""

from .app import CaptureApp

__all__ = ["CaptureApp"]
