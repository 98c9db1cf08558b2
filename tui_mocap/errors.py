"""Errors that carry where in which file the problem is, so users can fix it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


def location(path: str | Path, line: int | None = 0, column: int | None = 0) -> str:
    """``path:line:column``, ``path:line`` or just ``path`` where the position is unknown
    (0 or None): an error about a whole file carries no made-up position.

    >>> location("walk.bvh", 3, 7), location("walk.bvh", 3, 0), location("project.lock", 0, 0), location("a", None, None)
    ('walk.bvh:3:7', 'walk.bvh:3', 'project.lock', 'a')
    """
    if not line or line < 0:
        return str(path)
    return f"{path}:{line}" if not column or column < 0 else f"{path}:{line}:{column}"


@dataclass
class MotionFileError(Exception):
    """A file could not be read; ``line`` and ``column`` count from 1 (0 or None = unknown,
    and then left out of the message).

    >>> str(MotionFileError("walk.bvh", 3, 7, "expected a number", found="abc"))
    "walk.bvh:3:7: error: expected a number, found 'abc'"
    >>> str(MotionFileError("walk.bvh", 0, 0, "is a fifo, not a file to write"))
    'walk.bvh: error: is a fifo, not a file to write'
    """

    path: str | Path
    line: int | None
    column: int | None
    message: str
    found: str | None = None
    expected: str | None = None

    def __post_init__(self) -> None:
        super().__init__(str(self))

    def __str__(self) -> str:
        # A message quotes the file (a key, a name): a hostile file must not make it a megabyte.
        message = self.message if len(self.message) <= 400 else self.message[:397] + "..."
        text = f"{location(self.path, self.line, self.column)}: error: {message}"
        if self.found is not None:
            shown = self.found if len(self.found) <= 40 else self.found[:37] + "..."
            text += f", found {shown!r}"
        return text


class BvhError(MotionFileError):
    """A BVH file is malformed."""


class UnsupportedFormatError(MotionFileError):
    """No reader knows this file type."""


class AsfError(MotionFileError):
    """An Acclaim skeleton (ASF) file is malformed."""


class AmcError(MotionFileError):
    """An Acclaim motion (AMC) file is malformed or does not fit its skeleton."""


class BvaError(MotionFileError):
    """A Biovision BVA file is malformed."""


class AskError(MotionFileError):
    """An Alias skeleton (ASK) file is malformed."""


class HtrError(MotionFileError):
    """A Motion Analysis HTR file is malformed."""


class SkeletonFileError(MotionFileError):
    """A SKELETON.json (or a template) is malformed."""


class LabelsFileError(MotionFileError):
    """A file of 2D labels (DeepLabCut CSV) is malformed or does not fit the skeleton."""


class MarkupError(MotionFileError):
    """The mark-up stored in a project is malformed."""
