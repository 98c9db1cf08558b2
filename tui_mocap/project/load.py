"""Reading a project folder: ``project.json`` (version 1 or 2) and ``markup.npz``, checked
field by field. Errors name the file, the line and column, and the JSON path
(``project.json:12:5: error: $.frames[3].index: expected a whole number ...``).

A version-1 document (everything in ``project.json``, the mark-up's rows by position) is
read into the same model, nothing lost; the first save writes version 2 and keeps the
old file as ``project.v1.json``.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from .. import jsonpath as J
from ..annotation.markup import markup_from_dict
from ..bounded_input import JsonInputError, human_size, loads_bounded_json, read_regular_file, regular_file_problem
from ..errors import MarkupError
from ..playback import frame_label
from ..video.source import FrameSource, SourceInfo
from .errors import ProjectError, whole_file_error
from .folder import folder_problems, linked_problem
from .history_store import HISTORY_FILE
from .lock import LOCK_FILE
from .markup_store import MARKUP_FILE, StoredMarkup, read_markup_file
from .model import (CACHE_FOLDER, FORMAT_NAME, FORMAT_VERSION, FRAME_KEYS, FRAMES_FOLDER, MAX_SOURCE_FRAMES, PROJECT_FILE,
                    REMOVED_FOLDER, EditorState, GrabbedFrame, Project, frame_filename, new_project)
from .settings_codec import decode_settings, upgrade_saved

V1_KEYS = {"format", "version", "source", "marks", "frames", "removed", "markup"}
V2_KEYS = V1_KEYS | {"image_size", "reconstruction", "editor", "cache"}
V1_EDITOR_KEY = "editor"  # inside a version-1 mark-up: rows' source frames and how to continue building
# A few MB hold 100,000 grabbed frames; more is not a project this tool wrote, and parsing it
# would cost seconds and hundreds of MB before saying so.
MAX_PROJECT_BYTES = 16 * 2**20


def is_project_folder(path: Path) -> bool:
    return path.is_dir() and (path / PROJECT_FILE).is_file()


def read_document(path: Path) -> tuple[dict[str, Any], str]:
    """The parsed ``project.json`` and its text; errors located."""
    if not os.path.lexists(path):
        raise whole_file_error(path, "no project.json here: not a tui-mocap project folder")
    problem = regular_file_problem(path, "project file")
    size = os.stat(path).st_size if problem is None else 0
    if size > MAX_PROJECT_BYTES:
        problem = (f"is {human_size(size)}, over the {human_size(MAX_PROJECT_BYTES)} a project file "
                   "may hold: not a project.json this tool wrote")
    if problem is not None:
        raise whole_file_error(path, problem)
    raw = read_regular_file(path, ProjectError, "project file")
    if len(raw) > MAX_PROJECT_BYTES:  # grew since the check
        raise whole_file_error(path, f"is over the {human_size(MAX_PROJECT_BYTES)} a project file may hold")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw.count(b"\n", 0, error.start) + 1
        column = error.start - (raw.rfind(b"\n", 0, error.start) + 1) + 1
        raise ProjectError(path, line, column, "not UTF-8 text (was it written by another program?)") from None
    try:
        data = loads_bounded_json(text, allow_non_finite=True)
    except json.JSONDecodeError as error:
        raise ProjectError(path, error.lineno, error.colno, f"invalid JSON: {error.msg}") from None
    except JsonInputError as error:  # deep nesting, huge numbers
        line = text.count("\n", 0, error.offset) + 1
        column = error.offset - (text.rfind("\n", 0, error.offset) + 1) + 1
        raise ProjectError(path, line, column, f"refused JSON: {error.message}") from None
    return data, text


def _located(path: Path, text: str, invalid: J.Invalid) -> ProjectError:
    line, column = J.locate(text, invalid.path)
    return ProjectError(path, line, column, f"{invalid.where}: {invalid.message}")


def load_project(folder: str | Path, read_only: bool = False) -> Project:
    """Read the project in ``folder``; a :class:`ProjectError` says what is wrong and where."""
    folder = Path(folder)
    path = folder / PROJECT_FILE
    outside = folder_problems(folder, [PROJECT_FILE], []) or linked_problem(folder, [PROJECT_FILE])
    if outside is not None:
        raise whole_file_error(*outside)
    data, text = read_document(path)
    try:
        project = _project_from_json(folder, data)
    except J.Invalid as invalid:
        raise _located(path, text, invalid) from None
    problem = folder_problems(folder, _files_read(project), [FRAMES_FOLDER, REMOVED_FOLDER, CACHE_FOLDER]) \
        or linked_problem(folder, [MARKUP_FILE, HISTORY_FILE, LOCK_FILE])
    if problem is not None:
        raise whole_file_error(*problem)
    if project.loaded_version == FORMAT_VERSION and isinstance(data.get("markup"), dict):
        project.markup, project.markup_revision = read_markup_file(folder / MARKUP_FILE, project.markup_limits())
    project.read_only = read_only
    return project


def _files_read(project: Project) -> list[str]:
    """Every file of the folder the tool may read or replace, relative to it (the cache's
    files too: a few derived arrays)."""
    removed = [f"{REMOVED_FOLDER}/{frame_filename(frame.index)}" for group in project.removed for frame in group]
    cache = project.folder / CACHE_FOLDER
    cached = sorted(f"{CACHE_FOLDER}/{entry}" for entry in os.listdir(cache)) \
        if os.path.isdir(cache) and not os.path.islink(cache) else []
    return [MARKUP_FILE, HISTORY_FILE, LOCK_FILE, *(frame.file for frame in project.frames), *removed, *cached]


def _frame(data: Any, path: list[J.Segment], last: int) -> GrabbedFrame:
    """One entry of ``frames`` (or of a removal): a source frame up to ``last``, its file
    the one its index names (a path is never taken from the document)."""
    data = J.obj(data, path)
    index = J.whole(data.get("index"), path + ["index"], 0, last)
    time = J.number(data.get("time", 0.0), path + ["time"], 0.0)
    file = J.text(data.get("file", f"{FRAMES_FOLDER}/{frame_filename(index)}"), path + ["file"])
    if file != f"{FRAMES_FOLDER}/{frame_filename(index)}":
        raise J.Invalid(path + ["file"], f'expected "{FRAMES_FOLDER}/{frame_filename(index)}" (a frame\'s file is named '
                        f"by its source index, inside the project), found {J.shown(file)}")
    name = J.text(data.get("source_name"), path + ["source_name"], optional=True)
    return GrabbedFrame(index, time, name, {k: v for k, v in data.items() if k not in FRAME_KEYS})


def _source(folder: Path, data: Any, path: list[J.Segment]) -> SourceInfo:
    data = J.obj(data, path)
    absolute = Path(J.text(data.get("path"), path + ["path"]))
    relative = J.text(data.get("relative_path"), path + ["relative_path"], optional=True)
    if not absolute.exists() and relative:
        moved = (folder / relative).resolve()
        if moved.exists():  # the two folders moved together
            absolute = moved
    kind = J.choice(data.get("kind"), path + ["kind"], ("video", "images"))
    width = J.whole(data.get("width"), path + ["width"], 1)
    height = J.whole(data.get("height"), path + ["height"], 1)
    count = J.whole(data.get("frame_count"), path + ["frame_count"], 0)
    fps = J.number(data.get("fps"), path + ["fps"], 0.0, above=True)
    codec = J.text(data.get("codec"), path + ["codec"], optional=True) or ""
    return SourceInfo(absolute, kind, width, height, count, fps, codec)


def _project_from_json(folder: Path, data: Any) -> Project:
    data = J.obj(data, [])
    if data.get("format") != FORMAT_NAME:
        raise J.Invalid(["format"], f'expected "{FORMAT_NAME}": not a tui-mocap project, found {J.shown(data.get("format"))}')
    version = J.whole(data.get("version"), ["version"], 1)
    if version > FORMAT_VERSION:
        raise J.Invalid(["version"], f"project version {version} is newer than this tui-mocap reads ({FORMAT_VERSION}); "
                        "update tui-mocap to open it")
    source = _source(folder, data.get("source"), ["source"])
    last = (source.frame_count or MAX_SOURCE_FRAMES) - 1
    marks = J.obj(data.get("marks") or {}, ["marks"])
    mark_in = J.whole(marks.get("in"), ["marks", "in"], 0, last, optional=True)
    mark_out = J.whole(marks.get("out"), ["marks", "out"], 0, last, optional=True)
    frames = [_frame(f, ["frames", n], last) for n, f in enumerate(J.array(data.get("frames", []), ["frames"]))]
    if version >= 2:
        _check_order(frames)
    removed = [[_frame(f, ["removed", g, n], last) for n, f in enumerate(J.array(group, ["removed", g]))]
               for g, group in enumerate(J.array(data.get("removed", []), ["removed"]))]
    known = V1_KEYS if version == 1 else V2_KEYS
    project = Project(folder, source, [], mark_in, mark_out, removed, {k: v for k, v in data.items() if k not in known},
                      loaded_version=version)
    if version >= 2:
        project.frames = frames  # sorted, each once: checked above
    else:
        for frame in sorted(frames, key=lambda f: f.index):
            project.record(frame)
    if version == 1:
        _migrate_v1_markup(project, data.get("markup"))
        return project
    size = data.get("image_size")
    if size is not None:
        size = J.obj(size, ["image_size"])
        project.image_size = (J.whole(size.get("width"), ["image_size", "width"], 1),
                              J.whole(size.get("height"), ["image_size", "height"], 1))
    block, notes = upgrade_saved(data.get("reconstruction"))
    project.settings, project.stabilization = decode_settings(block, ["reconstruction"], source.frame_count)
    project.warnings.extend(notes)
    project.editor = _editor(data.get("editor"), ["editor"], last)
    markup = data.get("markup")
    if markup is not None:
        markup = J.obj(markup, ["markup"])
        name = J.text(markup.get("file"), ["markup", "file"])
        if name != MARKUP_FILE:
            raise J.Invalid(["markup", "file"], f'expected "{MARKUP_FILE}" (the mark-up\'s file inside the project '
                            f"folder), found {J.shown(name)}")
    cache = data.get("cache")
    if cache is not None:
        name = J.text(J.obj(cache, ["cache"]).get("folder", CACHE_FOLDER), ["cache", "folder"])
        if name != CACHE_FOLDER:
            raise J.Invalid(["cache", "folder"], f'expected "{CACHE_FOLDER}" (derived data stays inside the project '
                            f"folder), found {J.shown(name)}")
    return project


def _check_order(frames: list[GrabbedFrame]) -> None:
    """``frames`` sorted by source index, each once (what every version-2 writer writes)."""
    for n in range(1, len(frames)):
        if frames[n].index <= frames[n - 1].index:
            what = "repeats" if frames[n].index == frames[n - 1].index else "comes after"
            raise J.Invalid(["frames", n, "index"], f"expected frames sorted by index without duplicates: "
                            f"frame {frames[n].index} {what} frame {frames[n - 1].index}")


def _editor(data: Any, path: list[J.Segment], last: int) -> EditorState:
    if data is None:
        return EditorState()
    data = J.obj(data, path)
    building = data.get("building")
    return EditorState(
        frame=J.whole(data.get("frame"), path + ["frame"], 0, last, optional=True),
        joint=J.text(data.get("joint"), path + ["joint"], optional=True),
        building=None if building is None else J.boolean(building, path + ["building"]),
        choosing_parent=J.boolean(data.get("choosing_parent", False), path + ["choosing_parent"]),
        next_parent=J.text(data.get("next_parent"), path + ["next_parent"], optional=True),
    )


def _segments(where: str) -> list[J.Segment]:
    """``"markup.frames[3].points"`` as path segments.

    >>> _segments("markup.frames[3].points")
    ['markup', 'frames', 3, 'points']
    """
    return [int(part[1:-1]) if part.startswith("[") else part for part in re.findall(r"\[\d+\]|[^.\[\]]+", where)]


def _migrate_v1_markup(project: Project, data: Any) -> None:
    """A version-1 mark-up (rows by position, editor state inside it) into the model."""
    if data is None:
        return
    J.obj(data, ["markup"])
    try:
        markup = markup_from_dict(data)
    except MarkupError as error:
        where, _, message = error.message.partition(": ")
        raise J.Invalid(_segments(where), message) from None
    except (TypeError, ValueError, AttributeError, KeyError, IndexError, OverflowError) as error:
        raise J.Invalid(["markup"], f"malformed mark-up ({error})") from None
    state = markup.extra.pop(V1_EDITOR_KEY, None)
    state = state if isinstance(state, dict) else {}
    indices = project.indices
    stored = state.get("frame_indices")
    if (isinstance(stored, list) and len(stored) == markup.frame_count
            and all(isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in stored)
            and len(set(stored)) == len(stored)):
        rows = [int(i) for i in stored]
    else:  # no record of the rows' frames: the first rows are the first frames, as version 1 read them
        rows = indices[: markup.frame_count]
        if markup.frame_count > len(indices):
            extra_rows = StoredMarkup.from_rows(markup, list(range(markup.frame_count)))
            lost = int(extra_rows.holds_something()[len(indices):].sum())
            if lost:
                project.warnings.append(f"{lost} mark-up rows of the version-1 project had no grabbed frame; they are "
                                        f"kept in {PROJECT_FILE.replace('.json', '.v1.json')} only")
            markup = _first_rows(markup, len(indices))
    block = markup.extra.pop("reconstruction", None)
    block = dict(block) if isinstance(block, dict) else {}
    side = block.get("side_on_frame")
    if side is not None and not (isinstance(side, int) and not isinstance(side, bool) and 0 <= side < len(rows)):
        raise J.Invalid(["markup", "reconstruction", "side_on_frame"],
                        f"expected a whole number from 0 to {len(rows) - 1} (a row of the mark-up) or null, found {J.shown(side)}")
    scale = block.get("scale")
    if scale is not None and (isinstance(scale, bool) or not isinstance(scale, (int, float)) or not np.isfinite(scale) or scale <= 0):
        raise J.Invalid(["markup", "reconstruction", "scale"], f"expected a number above 0 or null, found {J.shown(scale)}")
    source_count = project.source.frame_count
    if side is not None:
        # Version 1 kept the side-on frame as a row; the document keeps a source frame.
        block["side_on_frame"] = None if source_count and rows[side] >= source_count else rows[side]
    block["smoothing"] = block.get("smoothing") or 0
    block, notes = upgrade_saved(block)
    project.settings, project.stabilization = decode_settings(block, ["markup", "reconstruction"], source_count)
    project.warnings.extend(notes)
    project.markup = StoredMarkup.from_rows(markup, rows, markup.extra)
    project.markup_revision = 1
    project._markup_dirty = True
    selected = rows[markup.selected_frame] if 0 <= markup.selected_frame < len(rows) else None
    next_parent = state.get("next_parent")
    project.editor = EditorState(
        frame=selected, joint=markup.skeleton.names[markup.selected_joint],
        building=state["building"] if isinstance(state.get("building"), bool) else None,
        choosing_parent=state.get("choosing_parent") is True,
        next_parent=next_parent if isinstance(next_parent, str) and next_parent in markup.skeleton.names else None)


def _first_rows(markup, count: int):
    from dataclasses import replace

    from .markup_store import ROW_FIELDS

    return replace(markup, **{name: getattr(markup, name)[:count].copy() for name in ROW_FIELDS})


# ---- opening for writing ---------------------------------------------------------------------

def _abandoned_start(folder: Path) -> bool:
    """The folder holds only what an interrupted first grab leaves (a lock, frame PNGs,
    temporary files) and no project.json: starting again there loses nothing."""
    for entry in folder.iterdir():
        if entry.name == LOCK_FILE or (entry.name.startswith(".") and entry.name.endswith(".tmp")):
            continue
        if entry.name == FRAMES_FOLDER and entry.is_dir():
            if all(re.fullmatch(r"frame_\d+\.png|\..*\.tmp", image.name) for image in entry.iterdir()):
                continue
        return False
    return True


def open_or_create(folder: str | Path, source: SourceInfo, read_only: bool = False) -> Project:
    """The project in ``folder`` if it was made from ``source``, else a new empty one."""
    folder = Path(folder)
    if not (folder / PROJECT_FILE).exists():
        if folder.exists() and any(folder.iterdir()) and not _abandoned_start(folder):
            raise whole_file_error(folder, "folder exists, is not empty and holds no project.json; choose another folder")
        project = new_project(folder, source)
        project.read_only = read_only
        return project
    project = load_project(folder, read_only)
    if project.source.path.resolve() != source.path.resolve():
        raise whole_file_error(folder / PROJECT_FILE,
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


__all__ = ["HISTORY_FILE", "MARKUP_FILE", "default_project_folder", "is_project_folder", "load_project",
           "open_or_create", "read_document", "source_changes"]
