"""The mark-up inside a capture project folder ``NAME.mocap/`` (``project.json``).

``project.json`` holds a ``"frames"`` list (``frames/frame_000123.png`` ...) and the
mark-up under ``"markup"``. Reading and writing the mark-up goes through the two small
functions here so the rest of the code does not depend on the project's other keys.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..bounded_input import JsonInputError, loads_bounded_json, read_regular_file
from ..errors import MarkupError
from .markup import Markup, markup_from_dict, markup_to_dict

PROJECT_FILE = "project.json"
MARKUP_KEY = "markup"


@dataclass
class ProjectMarkup:
    markup: Markup
    frame_names: list[str]  # each frame's image, relative to the project folder
    frame_time: float
    path: Path  # the project.json


def project_file(folder: str | Path) -> Path:
    folder = Path(folder)
    return folder if folder.name == PROJECT_FILE else folder / PROJECT_FILE


def load_project_data(folder: str | Path) -> tuple[dict, Path]:
    path = project_file(folder)
    if not path.exists():
        raise MarkupError(path, 0, 0, "no project.json here; expected a NAME.mocap project folder")
    try:
        text = read_regular_file(path, MarkupError, "project file").decode("utf-8")
        data = loads_bounded_json(text, allow_non_finite=True)
    except UnicodeDecodeError as error:
        raise MarkupError(path, 0, 0, f"not UTF-8 text ({error.reason})") from None
    except json.JSONDecodeError as error:
        raise MarkupError(path, error.lineno, error.colno, f"invalid JSON: {error.msg}") from None
    except JsonInputError as error:
        line = text.count("\n", 0, error.offset) + 1
        raise MarkupError(path, line, error.offset - text.rfind("\n", 0, error.offset), f"refused JSON: {error.message}") from None
    if not isinstance(data, dict):
        raise MarkupError(path, 1, 1, "expected a JSON object")
    return data, path


def frame_names(data: dict) -> list[str]:
    """Frame file names from the project's ``"frames"`` list (strings, or objects with a
    ``"file"`` or ``"path"``).

    >>> frame_names({"frames": ["frames/frame_000000.png", {"file": "frames/frame_000001.png"}]})
    ['frames/frame_000000.png', 'frames/frame_000001.png']
    """
    names = []
    for number, entry in enumerate(data.get("frames", []) or []):
        if isinstance(entry, dict):
            entry = entry.get("file") or entry.get("path") or f"frame_{number:06d}"
        names.append(str(entry))
    return names


def grabbed_frame_time(times: list[float], source_fps: float | None) -> float:
    """Seconds between grabbed frames (they may be every k-th frame of the source).

    >>> grabbed_frame_time([0.0, 0.5, 1.0], 24.0), grabbed_frame_time([], 25.0), grabbed_frame_time([], None)
    (0.5, 0.04, 0.03333333333333333)
    """
    steps = np.diff(np.asarray(times, np.float64))
    if steps.size and np.all(steps > 0):
        return float(np.median(steps))
    return 1.0 / source_fps if source_fps and source_fps > 0 else 1 / 30


def frame_time(data: dict) -> float:
    """The frame time of a capture project's grabbed frames, from ``project.json``."""
    frames = [entry for entry in data.get("frames", []) or [] if isinstance(entry, dict)]
    times = [float(entry["time"]) for entry in frames if isinstance(entry.get("time"), (int, float))]
    source = data.get("source") if isinstance(data.get("source"), dict) else {}
    fps = source.get("fps", data.get("fps"))
    return grabbed_frame_time(times if len(times) == len(frames) else [], fps if isinstance(fps, (int, float)) else None)


def markup_from_project(data: dict, path: str | Path) -> Markup:
    """The adaptation point to the project format: where the mark-up lives in project.json."""
    if MARKUP_KEY not in data or data[MARKUP_KEY] is None:
        raise MarkupError(path, 0, 0, "the project has no mark-up yet; mark up some frames first")
    return markup_from_dict(data[MARKUP_KEY], path)


def read_project_markup(folder: str | Path) -> ProjectMarkup:
    data, path = load_project_data(folder)
    markup = markup_from_project(data, path)
    names = frame_names(data)
    if names and len(names) != markup.frame_count:
        raise MarkupError(path, 0, 0, f"markup has {markup.frame_count} frames but the project lists {len(names)}")
    return ProjectMarkup(markup, names or [str(n) for n in range(markup.frame_count)], frame_time(data), path)


def write_project_markup(folder: str | Path, markup: Markup) -> None:
    """Store the mark-up in project.json atomically, leaving the other keys as they are."""
    from ..atomic import atomic_write_text

    path = project_file(folder)
    data, _ = load_project_data(folder) if path.exists() else ({}, path)
    data[MARKUP_KEY] = markup_to_dict(markup)
    atomic_write_text(path, json.dumps(data, ensure_ascii=False, indent=1) + "\n")


def frame_reader(folder: str | Path, names: list[str], cached_frames: int = 8) -> Callable[[int], np.ndarray]:
    """A function giving frame ``n`` of the project as a BGR image, for the tracker; the
    last few frames read are kept, since tracking between keyframes reads each twice."""
    import cv2

    folder = project_file(folder).parent

    @lru_cache(maxsize=cached_frames)
    def read(number: int) -> np.ndarray:
        path = folder / names[number]
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise MarkupError(path, 0, 0, "cannot read this frame image")
        return image

    return read
