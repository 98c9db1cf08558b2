"""What can go wrong with a project folder, as errors that say where and what to do."""

from __future__ import annotations

from ..errors import MotionFileError


class ProjectError(MotionFileError):
    """A file of the project folder is missing, malformed, or belongs to another source."""


class ProjectLockedError(ProjectError):
    """Another running tui-mocap holds the project; the message names it."""


class ProjectReadOnlyError(PermissionError):
    """The project was opened read-only (another session holds it): nothing is written."""
