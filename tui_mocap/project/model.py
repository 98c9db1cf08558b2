"""The project folder ``NAME.mocap/``: one document for capture, mark-up and reconstruction.

::

    NAME.mocap/
        project.json              the document (docs/project-format.md)
        markup.npz                the mark-up's arrays, rows keyed by source frame index
        history.npz               the mark-up's undo history (derived; may be deleted)
        frames/frame_000123.png   full-resolution frames, named by 0-based source index
        removed/frame_000045.png  frames taken out of the sequence, kept so undo can restore them
        cache/                    data derived from the frames (recomputed when they change)
        project.lock              who has the project open for writing
        project.v1.json           the version-1 document, kept when it was upgraded

Every file is written atomically (temporary file in the same folder, then rename), so a
crash leaves the old file or the new one. Keys this version does not know are kept.
"""

from __future__ import annotations

import bisect
import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..annotation.history import History
from ..annotation.markup import Markup
from ..atomic import atomic_write_bytes
from .errors import ProjectReadOnlyError
from .history_store import HISTORY_FILE, encode_history
from .lock import ProjectLock
from .markup_store import MARKUP_FILE, MarkupLimits, StoredMarkup, encode_markup
from ..reconstruction.settings import ReconstructionSettings
from ..stabilize.settings import StabilizeSettings
from .settings_codec import encode_settings
from .writer import BackgroundWriter, Snapshot
from ..video.source import SourceInfo

PROJECT_FILE = "project.json"
FRAMES_FOLDER = "frames"
REMOVED_FOLDER = "removed"
CACHE_FOLDER = "cache"
BACKUP_FILE = "project.v{version}.json"
FORMAT_NAME = "tui-mocap project"
FORMAT_VERSION = 2
FRAME_KEYS = {"index", "time", "file", "source_name"}
# The source's frame count bounds every frame index; a source that recorded none (0) is
# bounded by this (a day of video at 100 fps).
MAX_SOURCE_FRAMES = 10_000_000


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


@dataclass
class EditorState:
    """Where the mark-up editor was: reopening comes back to it. ``frame`` is a source index."""

    frame: int | None = None
    joint: str | None = None
    building: bool | None = None  # None: decide from the mark-up (a new one starts in build mode)
    choosing_parent: bool = False
    next_parent: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class Project:
    """A project in memory; ``frames`` is always in source order without duplicates.

    Changes are made here first; :meth:`save` writes them at once, or, after
    :meth:`start_autosave`, :meth:`touch` hands them to a background writer.
    """

    folder: Path
    source: SourceInfo
    frames: list[GrabbedFrame] = field(default_factory=list)
    mark_in: int | None = None
    mark_out: int | None = None
    removed: list[list[GrabbedFrame]] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)  # top-level keys of a newer version, kept on save
    markup: StoredMarkup | None = None
    settings: ReconstructionSettings = field(default_factory=ReconstructionSettings)
    stabilization: StabilizeSettings = field(default_factory=StabilizeSettings)
    editor: EditorState = field(default_factory=EditorState)
    image_size: tuple[int, int] | None = None  # (width, height) of the frames; None: the source's
    read_only: bool = False
    loaded_version: int = FORMAT_VERSION  # the version of the file read (1: upgraded on the first save)
    warnings: list[str] = field(default_factory=list)
    markup_revision: int = 0
    _markup_dirty: bool = False
    _history: Callable[[], bytes] | None = None
    _writer: BackgroundWriter | None = None
    _lock: ProjectLock | None = None
    _frames_cache: tuple[tuple, list[dict[str, Any]]] | None = None

    # ---- frames -------------------------------------------------------------------------------

    @property
    def indices(self) -> list[int]:
        return [frame.index for frame in self.frames]

    @property
    def width(self) -> int:
        return self.image_size[0] if self.image_size else self.source.width

    @property
    def height(self) -> int:
        return self.image_size[1] if self.image_size else self.source.height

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
        """Write the frame's PNG and record it; False (and nothing written) if present.
        An index outside the source is refused (ValueError): the project would not open again."""
        if self.has(index):
            return False
        last = (self.source.frame_count or MAX_SOURCE_FRAMES) - 1
        if not 0 <= index <= last:
            raise ValueError(f"frame {index} is outside the source's frames 0..{last}")
        self._refuse_if_read_only()
        write_frame_image(self.folder, index, image_bgr)
        return self.record(GrabbedFrame(index, self.source.time_of(index), source_name))

    def remove(self, indices: list[int]) -> list[GrabbedFrame]:
        """Take frames out of the sequence as one undoable step; their PNGs move to
        ``removed/`` rather than being deleted. Their mark-up stays (it is keyed by
        source frame), ready for the frames to come back."""
        wanted = set(indices)
        taken = [frame for frame in self.frames if frame.index in wanted]
        if not taken:
            return []
        self._refuse_if_read_only()
        (self.folder / REMOVED_FOLDER).mkdir(parents=True, exist_ok=True)
        for frame in taken:
            _move_if_present(self.folder / frame.file, self.folder / REMOVED_FOLDER / frame_filename(frame.index))
        self.frames = [frame for frame in self.frames if frame.index not in wanted]
        self.removed.append(taken)
        return taken

    def undo_remove(self) -> list[GrabbedFrame]:
        """Put back the frames of the last removal; returns those put back (empty if none).
        A frame grabbed again since it was removed is in the sequence already: its removed
        image is deleted rather than left in ``removed/`` for nothing (see
        :meth:`grabbed_again`, which a caller asks first to say so)."""
        if not self.removed:
            return []
        self._refuse_if_read_only()
        group = self.removed.pop()
        restored = []
        for frame in group:
            kept = self.folder / REMOVED_FOLDER / frame_filename(frame.index)
            if self.has(frame.index):
                kept.unlink(missing_ok=True)
                continue
            _move_if_present(kept, self.folder / frame.file)
            self.record(frame)
            restored.append(frame)
        return restored

    def grabbed_again(self) -> list[GrabbedFrame]:
        """The frames of the last removal that are in the sequence again (grabbed since):
        undoing the removal cannot put them back."""
        return [frame for frame in self.removed[-1] if self.has(frame.index)] if self.removed else []

    # ---- mark-up -------------------------------------------------------------------------------

    def markup_view(self) -> Markup | None:
        """The mark-up with one row per grabbed frame (a copy), selection in place; None
        when nothing was marked up yet. The settings are the project's own
        (:attr:`settings`), not the mark-up's."""
        if self.markup is None:
            return None
        indices = self.indices
        markup = self.markup.view(indices)
        if self.editor.frame in indices:
            markup.selected_frame = indices.index(self.editor.frame)
        if self.editor.joint in markup.skeleton.names:
            markup.selected_joint = markup.skeleton.names.index(self.editor.joint)
        markup.extra = dict(self.markup.extra)
        return markup

    def store_markup(self, markup: Markup, came_from: dict[str, str] | None = None) -> None:
        """Take an edited view (one row per grabbed frame) back into the document, with its
        selection; rows of frames not grabbed now are kept."""
        self._refuse_if_read_only()
        indices = self.indices
        if markup.frame_count != len(indices):
            raise ValueError(f"the mark-up has {markup.frame_count} rows for {len(indices)} grabbed frames")
        if self.markup is None:
            self.markup = StoredMarkup.empty(markup.skeleton)
        self.markup.merge(markup, indices, came_from)
        self.markup.extra = dict(markup.extra)
        self.select(markup)
        self.markup_revision += 1
        self._markup_dirty = True

    def select(self, markup: Markup) -> None:
        """Remember the editor's selection (not an edit of the mark-up)."""
        indices = self.indices
        if 0 <= markup.selected_frame < len(indices):
            self.editor.frame = indices[markup.selected_frame]
        if 0 <= markup.selected_joint < len(markup.skeleton.names):
            self.editor.joint = markup.skeleton.names[markup.selected_joint]

    def store_history(self, history: History, frame_indices: list[int]) -> None:
        """Save the undo history with the mark-up; encoded on the writer's thread."""
        snapshot = History(list(history.done), list(history.undone), history.limit)
        self._history = partial(encode_history, snapshot, list(frame_indices), self.markup_revision)

    def markup_limits(self) -> MarkupLimits:
        """What the mark-up of this project may hold: its source's frames, points near its image."""
        return MarkupLimits(self.source.frame_count or MAX_SOURCE_FRAMES, self.width, self.height)

    # ---- derived data --------------------------------------------------------------------------

    @property
    def cache_folder(self) -> Path:
        return self.folder / CACHE_FOLDER

    def frames_signature(self) -> str:
        """Changes whenever the grabbed frames or the source do: derived data stored in the
        cache records it and is recomputed when it no longer matches."""
        text = json.dumps([str(self.source.path), self.source.frame_count, self.width, self.height, self.indices])
        return hashlib.sha1(text.encode("utf-8")).hexdigest()

    # ---- the document -----------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        source = self.source
        data: dict[str, Any] = dict(self.extra)
        data.update({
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
            "image_size": {"width": self.width, "height": self.height},
            "marks": {"in": self.mark_in, "out": self.mark_out},
            "frames": self._frames_json(),
            "removed": [[frame.to_json() for frame in group] for group in self.removed],
            "markup": None if self.markup is None else {"file": MARKUP_FILE},
            "reconstruction": encode_settings(self.settings, self.stabilization),
            "editor": self.editor.to_dict(),
            "cache": {"folder": CACHE_FOLDER},
        })
        return data

    def _frames_json(self) -> list[dict[str, Any]]:
        """The frames list as JSON, rebuilt only when the frames change (an edit of the
        mark-up saves the document too, and 1000 frames take milliseconds to convert)."""
        key = tuple((id(frame), frame.index, frame.time, frame.source_name, len(frame.extra)) for frame in self.frames)
        if self._frames_cache is None or self._frames_cache[0] != key:
            self._frames_cache = (key, [frame.to_json() for frame in self.frames])
        return self._frames_cache[1]

    def _snapshot(self, document: bool = True) -> Snapshot:
        markup = None
        if self._markup_dirty and self.markup is not None:
            markup = (self.markup.copy(), self.markup_revision)
            self._markup_dirty = False
        history, self._history = self._history, None
        return Snapshot(self.to_json() if document else None, markup, history)

    def _write(self, snapshot: Snapshot) -> None:
        """Write a snapshot; the mark-up first, so project.json never names a missing file."""
        if self.read_only:
            raise ProjectReadOnlyError(f"{self.folder} is open read-only")
        backup = self.folder / BACKUP_FILE.format(version=self.loaded_version)
        if self.loaded_version != FORMAT_VERSION and not backup.exists() and (self.folder / PROJECT_FILE).exists():
            atomic_write_bytes(backup, (self.folder / PROJECT_FILE).read_bytes())
        if snapshot.markup is not None:
            stored, revision = snapshot.markup
            atomic_write_bytes(self.folder / MARKUP_FILE, encode_markup(stored, revision))
        if snapshot.history is not None:
            atomic_write_bytes(self.folder / HISTORY_FILE, snapshot.history())
        if snapshot.document is not None:
            text = json.dumps(snapshot.document, indent=1, ensure_ascii=False) + "\n"
            atomic_write_bytes(self.folder / PROJECT_FILE, text.encode("utf-8"))

    def save(self) -> Path:
        """Write everything now (waiting for the background writer if there is one)."""
        self._refuse_if_read_only()
        if self._writer is not None:
            self._writer.submit(self._snapshot())
            self._writer.flush()
        else:
            self._write(self._snapshot())
        return self.folder / PROJECT_FILE

    def start_autosave(self, on_written=None) -> None:
        """From now on :meth:`touch` saves in the background."""
        if self._writer is None and not self.read_only:
            self._writer = BackgroundWriter(self._write, on_written=on_written)

    def touch(self, document: bool = True) -> None:
        """Something changed: save it soon (or now, without autosave). Cheap on the
        caller's thread: only copies what changed."""
        if self.read_only:
            return
        if self._writer is None:
            self._write(self._snapshot(document))
        else:
            self._writer.submit(self._snapshot(document))

    def save_problem(self) -> OSError | None:
        """Why the last background save failed, if it did."""
        return self._writer.problem() if self._writer is not None else None

    def flush(self) -> None:
        if self._writer is not None:
            self._writer.flush()

    def hold_lock(self, command: str | None = None, take_over: bool = True) -> None:
        """Take ``project.lock`` (raises ProjectLockedError naming the holder). With
        ``take_over=False`` a stale or unreadable lock refuses too and is left as it is
        (a command that only reads the project changes none of its files)."""
        lock = ProjectLock(self.folder, command, take_over)
        self.folder.mkdir(parents=True, exist_ok=True)
        lock.acquire()
        self._lock = lock

    def close(self) -> None:
        """Write what is pending, stop the writer and give the lock back."""
        try:
            if self._writer is not None:
                writer, self._writer = self._writer, None
                writer.close()
        finally:
            if self._lock is not None:
                self._lock.release()
                self._lock = None

    def _refuse_if_read_only(self) -> None:
        if self.read_only:
            raise ProjectReadOnlyError(f"{self.folder} is open read-only: another session holds it")


def _move_if_present(source: Path, target: Path) -> None:
    if source.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(source, target)


def _relative(path: Path, folder: Path) -> str | None:
    try:
        return os.path.relpath(path.resolve(), folder.resolve())
    except ValueError:  # another drive on Windows
        return None


def absolute_source(source: SourceInfo) -> SourceInfo:
    return SourceInfo(source.path.resolve(), source.kind, source.width, source.height, source.frame_count, source.fps, source.codec)


def new_project(folder: Path, source: SourceInfo) -> Project:
    return Project(Path(folder), absolute_source(source))
