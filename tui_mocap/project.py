"""The project folder ``NAME.mocap/`` that capture writes and mark-up extends.

::

    NAME.mocap/
        project.json              what was grabbed from which source (docs/project-format.md)
        frames/frame_000123.png   full-resolution frames, named by 0-based source index
        removed/frame_000045.png  frames taken out of the sequence, kept so undo can restore them

Every write is atomic (temporary file in the same folder, then rename), so a crash leaves
either the old file or the new one. Keys this version does not know (``markup``, added by
the mark-up editor, or anything newer) are kept unchanged on save.
"""

from __future__ import annotations

import bisect
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from .atomic import atomic_write_bytes
from .bounded_input import JsonInputError, loads_bounded_json, read_regular_file
from .errors import MotionFileError
from .playback import frame_label
from .video.source import FrameSource, SourceInfo

PROJECT_FILE = "project.json"
FRAMES_FOLDER = "frames"
REMOVED_FOLDER = "removed"
FORMAT_NAME = "tui-mocap project"
FORMAT_VERSION = 1
_KNOWN_KEYS = {"format", "version", "source", "marks", "frames", "removed"}
_FRAME_KEYS = {"index", "time", "file", "source_name"}


class ProjectError(MotionFileError):
    """``project.json`` is missing, malformed, or belongs to another source."""


def frame_filename(index: int) -> str:
    """The file of source frame ``index`` (0-based), zero-padded so names sort in order.

    >>> frame_filename(123)
    'frame_000123.png'
    """
    return f"frame_{index:06d}.png"


def write_frame_image(folder: Path, index: int, image_bgr: np.ndarray) -> Path:
    """Save one full-resolution frame as PNG (lossless) into the project's frames folder."""
    ok, encoded = cv2.imencode(".png", image_bgr)
    if not ok:
        raise OSError(f"could not encode frame {index + 1} as PNG")
    path = folder / FRAMES_FOLDER / frame_filename(index)
    atomic_write_bytes(path, encoded.tobytes())
    return path


@dataclass
class GrabbedFrame:
    """One frame of the sequence: its source index (0-based) and time in seconds."""

    index: int
    time: float
    source_name: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def file(self) -> str:
        return f"{FRAMES_FOLDER}/{frame_filename(self.index)}"

    def to_json(self) -> dict[str, Any]:
        data = {"index": self.index, "time": round(self.time, 6), "file": self.file}
        if self.source_name is not None:
            data["source_name"] = self.source_name
        return {**data, **self.extra}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> GrabbedFrame:
        extra = {k: v for k, v in data.items() if k not in _FRAME_KEYS}
        return cls(int(data["index"]), float(data.get("time", 0.0)), data.get("source_name"), extra)


@dataclass
class Project:
    """A project in memory; ``frames`` is always in source order without duplicates."""

    folder: Path
    source: SourceInfo
    frames: list[GrabbedFrame] = field(default_factory=list)
    mark_in: int | None = None
    mark_out: int | None = None
    removed: list[list[GrabbedFrame]] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def indices(self) -> list[int]:
        return [frame.index for frame in self.frames]

    def has(self, index: int) -> bool:
        position = bisect.bisect_left(self.indices, index)
        return position < len(self.frames) and self.frames[position].index == index

    def record(self, frame: GrabbedFrame) -> bool:
        """Insert an already written frame in source order; False if it was there."""
        indices = self.indices
        position = bisect.bisect_left(indices, frame.index)
        if position < len(indices) and indices[position] == frame.index:
            return False
        self.frames.insert(position, frame)
        return True

    def add(self, index: int, image_bgr: np.ndarray, source_name: str | None = None) -> bool:
        """Write the frame's PNG and record it; False (and nothing written) if present."""
        if self.has(index):
            return False
        write_frame_image(self.folder, index, image_bgr)
        return self.record(GrabbedFrame(index, self.source.time_of(index), source_name))

    def remove(self, indices: list[int]) -> list[GrabbedFrame]:
        """Take frames out of the sequence as one undoable step; their PNGs move to
        ``removed/`` rather than being deleted."""
        wanted = set(indices)
        taken = [frame for frame in self.frames if frame.index in wanted]
        if not taken:
            return []
        (self.folder / REMOVED_FOLDER).mkdir(parents=True, exist_ok=True)
        for frame in taken:
            _move_if_present(self.folder / frame.file, self.folder / REMOVED_FOLDER / frame_filename(frame.index))
        self.frames = [frame for frame in self.frames if frame.index not in wanted]
        self.removed.append(taken)
        return taken

    def undo_remove(self) -> list[GrabbedFrame]:
        """Put back the frames of the last removal; returns them (empty if none)."""
        if not self.removed:
            return []
        group = self.removed.pop()
        for frame in group:
            _move_if_present(self.folder / REMOVED_FOLDER / frame_filename(frame.index), self.folder / frame.file)
            self.record(frame)
        return group

    def to_json(self) -> dict[str, Any]:
        source = self.source
        data: dict[str, Any] = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "source": {
                "path": str(source.path),
                "relative_path": _relative(source.path, self.folder),
                "kind": source.kind,
                "width": source.width,
                "height": source.height,
                "frame_count": source.frame_count,
                "fps": source.fps,
                "codec": source.codec,
            },
            "marks": {"in": self.mark_in, "out": self.mark_out},
            "frames": [frame.to_json() for frame in self.frames],
            "removed": [[frame.to_json() for frame in group] for group in self.removed],
        }
        data.update(self.extra)
        return data

    def save(self) -> Path:
        path = self.folder / PROJECT_FILE
        text = json.dumps(self.to_json(), indent=2, ensure_ascii=False) + "\n"
        atomic_write_bytes(path, text.encode("utf-8"))
        return path


def _move_if_present(source: Path, target: Path) -> None:
    if source.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(source, target)


def _relative(path: Path, folder: Path) -> str | None:
    try:
        return os.path.relpath(path.resolve(), folder.resolve())
    except ValueError:  # another drive on Windows
        return None


def is_project_folder(path: Path) -> bool:
    return path.is_dir() and (path / PROJECT_FILE).is_file()


def new_project(folder: Path, source: SourceInfo) -> Project:
    return Project(Path(folder), _absolute(source))


def _absolute(source: SourceInfo) -> SourceInfo:
    return SourceInfo(source.path.resolve(), source.kind, source.width, source.height, source.frame_count, source.fps, source.codec)


def load_project(folder: str | Path) -> Project:
    """Read ``folder/project.json``; errors name the file, line and column."""
    folder = Path(folder)
    path = folder / PROJECT_FILE
    if not path.exists():
        raise ProjectError(path, 0, 0, "no project.json here: not a tui-mocap project folder")
    try:
        text = read_regular_file(path, ProjectError, "project file").decode("utf-8")
        data = loads_bounded_json(text, allow_non_finite=True)
    except UnicodeDecodeError as error:
        raise ProjectError(path, 0, 0, f"not UTF-8 text ({error.reason})") from None
    except json.JSONDecodeError as error:
        raise ProjectError(path, error.lineno, error.colno, error.msg) from None
    except JsonInputError as error:
        line = text.count("\n", 0, error.offset) + 1
        raise ProjectError(path, line, error.offset - text.rfind("\n", 0, error.offset), error.message) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT_NAME:
        raise ProjectError(path, 1, 1, f'not a tui-mocap project (expected "format": "{FORMAT_NAME}")')
    version = data.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise ProjectError(path, 1, 1, f'malformed project: "version" must be a whole number, not {json.dumps(version)}')
    if version > FORMAT_VERSION:
        raise ProjectError(path, 1, 1, f"project version {version} is newer than this tui-mocap reads ({FORMAT_VERSION})")
    try:
        source = data["source"]
        info = SourceInfo(
            _source_path(folder, source), str(source["kind"]), int(source["width"]), int(source["height"]),
            int(source["frame_count"]), float(source["fps"]), str(source.get("codec") or ""),
        )
        frames = sorted((GrabbedFrame.from_json(f) for f in data.get("frames", [])), key=lambda f: f.index)
        removed = [[GrabbedFrame.from_json(f) for f in group] for group in data.get("removed", [])]
        marks = data.get("marks") or {}
    except (KeyError, TypeError, ValueError) as error:
        raise ProjectError(path, 0, 0, f"malformed project: {error!r}") from None
    project = Project(folder, info, [], marks.get("in"), marks.get("out"), removed,
                      {k: v for k, v in data.items() if k not in _KNOWN_KEYS})
    for frame in frames:
        project.record(frame)
    return project


def _source_path(folder: Path, source: dict[str, Any]) -> Path:
    """The recorded absolute path, or the relative one if the two folders moved together."""
    absolute = Path(source["path"])
    relative = source.get("relative_path")
    if not absolute.exists() and relative:
        moved = (folder / relative).resolve()
        if moved.exists():
            return moved
    return absolute


def open_or_create(folder: str | Path, source: SourceInfo) -> Project:
    """The project in ``folder`` if it was made from ``source``, else a new empty one."""
    folder = Path(folder)
    if not (folder / PROJECT_FILE).exists():
        if folder.exists() and any(folder.iterdir()):
            raise ProjectError(folder, 0, 0, "folder exists, is not empty and holds no project.json; choose another folder")
        return new_project(folder, source)
    project = load_project(folder)
    if project.source.path.resolve() != source.path.resolve():
        raise ProjectError(folder / PROJECT_FILE, 0, 0,
                           f"this project was made from {project.source.path}, not {source.path}; choose another folder")
    return project


def source_changes(project: Project, source: FrameSource) -> list[str]:
    """Why the frames of ``project`` may no longer be the same frames of ``source``: a
    folder whose readable images changed (indices shift) or a video replaced by another."""
    info, then = source.info, project.source
    if info.kind == "images":
        moved = [frame for frame in project.frames if frame.source_name is not None
                 and (frame.index >= info.frame_count or source.frame_name(frame.index) != frame.source_name)]
        if not moved:
            return []
        first = moved[0]
        now = source.frame_name(first.index) if first.index < info.frame_count else "past the last image"
        return [f"the folder's images changed since frames were grabbed: "
                f"{frame_label(first.index, info.frame_count)} was {first.source_name} and is now {now} "
                f"({len(moved)} grabbed frame{'s' if len(moved) != 1 else ''} differ); grab again into a new project"]
    if (info.frame_count, info.width, info.height) != (then.frame_count, then.width, then.height):
        return [f"the video differs from the one frames were grabbed from ({then.frame_count} frames "
                f"{then.width}x{then.height} then, {info.frame_count} frames {info.width}x{info.height} now)"]
    return []


def default_project_folder(source: Path, where: Path | None = None) -> Path:
    """``NAME.mocap`` in the working folder (the source's own folder may be read-only).

    >>> default_project_folder(Path("/videos/horse.mp4"), Path("/work")).as_posix()
    '/work/horse.mocap'
    """
    if source.name in ("", ".", ".."):
        source = source.resolve()  # `annotate .` inside a folder of images: name it after the folder
    name = source.name if source.is_dir() else (source.stem or source.name)  # a folder's dots are its name
    return (where or Path.cwd()) / f"{name}.mocap"
