"""What the command line and the Python API read out of a project: its mark-up, one row
per grabbed frame, with each row's frame file and the time between frames."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..annotation.markup import Markup
from .errors import ProjectError, whole_file_error
from .load import load_project
from .model import PROJECT_FILE, Project


@dataclass
class ProjectMarkup:
    markup: Markup
    frame_names: list[str]  # each row's image, relative to the project folder
    frame_indices: list[int]  # each row's 0-based source frame
    frame_time: float
    path: Path  # the project.json
    project: Project  # the document it was read from (read-only)


def grabbed_frame_time(times: list[float], source_fps: float | None) -> float:
    """Seconds between grabbed frames (they may be every k-th frame of the source).

    >>> grabbed_frame_time([0.0, 0.5, 1.0], 24.0), grabbed_frame_time([], 25.0), grabbed_frame_time([], None)
    (0.5, 0.04, 0.03333333333333333)
    """
    steps = np.diff(np.asarray(times, np.float64))
    if steps.size and np.all(steps > 0):
        return float(np.median(steps))
    return 1.0 / source_fps if source_fps and source_fps > 0 else 1 / 30


def project_frame_time(project: Project) -> float:
    return grabbed_frame_time([frame.time for frame in project.frames], project.source.fps)


def project_folder(path: str | Path) -> Path:
    """The folder, given the folder or its project.json."""
    path = Path(path)
    return path.parent if path.name == PROJECT_FILE else path


def read_project_markup(folder: str | Path) -> ProjectMarkup:
    """The mark-up of the project's grabbed frames; a located error when there is none."""
    project = load_project(project_folder(folder), read_only=True)
    path = project.folder / PROJECT_FILE
    markup = project.markup_view()
    if markup is None:
        raise _located_in_document(path, ["markup"], "$.markup: the project has no mark-up yet; mark up some frames "
                                   "first (tui-mocap markup PROJECT)")
    if not project.frames:
        raise _located_in_document(path, ["frames"], "$.frames: the project has no grabbed frames")
    return ProjectMarkup(markup, [frame.file for frame in project.frames], project.indices,
                         project_frame_time(project), path, project)


def _located_in_document(path: Path, where: list, message: str) -> ProjectError:
    """An error about the value at ``where`` in project.json, at its line and column."""
    from .. import jsonpath as J
    from .load import read_document

    _, text = read_document(path)
    line, column = J.locate(text, where)
    return ProjectError(path, line, column, message)


def first_frame_size(folder: str | Path, names: list[str]) -> tuple[int, int] | None:
    """``(width, height)`` of the first grabbed frame's image; None when there is none or it
    does not open (a project saved before it recorded its image size)."""
    from PIL import Image

    try:
        with Image.open(Path(folder) / names[0]) as image:
            return image.size
    except (OSError, IndexError):
        return None


def frame_reader(folder: str | Path, names: list[str], cached_frames: int = 8) -> Callable[[int], np.ndarray]:
    """A function giving row ``n``'s frame as a BGR image, for the tracker; the last few
    frames read are kept, since tracking between keyframes reads each twice."""
    import cv2

    folder = project_folder(folder)

    @lru_cache(maxsize=cached_frames)
    def read(number: int) -> np.ndarray:
        path = folder / names[number]
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise whole_file_error(path, "cannot read this frame image")
        return image

    return read
