"""What can go wrong with a project folder, as errors that say where and what to do."""

from __future__ import annotations

from ..errors import MotionFileError


class ProjectError(MotionFileError):
    """A file of the project folder is missing, malformed, or belongs to another source.

    An error about a whole file (a fifo, a link out of the folder, an array of
    ``markup.npz``) has no line: it is written ``path: error: ...``, never with a made-up
    position. ``line`` and ``column`` are None then (0 is read the same way).

    >>> str(ProjectError("horse.mocap/markup.npz", None, None, "$.points: expected finite numbers"))
    'horse.mocap/markup.npz: error: $.points: expected finite numbers'
    >>> str(ProjectError("horse.mocap/project.json", 7, 13, "$.marks.in: expected a whole number"))
    'horse.mocap/project.json:7:13: error: $.marks.in: expected a whole number'
    """


def whole_file_error(path: object, message: str) -> ProjectError:
    """A :class:`ProjectError` about ``path`` as a whole (no line or column to give)."""
    return ProjectError(path, None, None, message)  # type: ignore[arg-type]


class ProjectLockedError(ProjectError):
    """Another running tui-mocap holds the project; the message names it."""


class ProjectReadOnlyError(PermissionError):
    """The project was opened read-only (another session holds it): nothing is written."""
