"""``history.npz``: the mark-up's undo history, so undo reaches past a reopening.

The history belongs to one state of the mark-up: it is written with the mark-up's
revision and the source frames of the editor's rows, and read back only when both still
match (a mark-up changed by another tool, or frames grabbed or removed since, start a
fresh history). The file is derived: deleting it loses the undo steps, nothing else.
"""

from __future__ import annotations

import io
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..annotation.history import ARRAY_FIELDS, Edit, History, Patch
from ..annotation.markup import Markup, empty_markup
from ..annotation.skeleton_json import definition_from_dict, definition_to_dict
from ..errors import SkeletonFileError
from .markup_store import ROW_FIELDS, MarkupLimits, check_ranges

HISTORY_FILE = "history.npz"
HISTORY_FORMAT = "tui-mocap undo history"
PERSISTED_EDITS = 200  # the most recent; older undo steps are not kept across a reopening
PERSISTED_BYTES = 16 * 2**20  # ... and no more than this of arrays (a skeleton edit holds two whole mark-ups)
HEADER_CHARS = 8 * 2**20  # the JSON header: labels, patch indices and skeletons of those edits


def _edit_bytes(edit: Edit) -> int:
    size = sum(np.asarray(p.before).nbytes + np.asarray(p.after).nbytes for p in edit.patches)
    for markup in (edit.markup_before, edit.markup_after):
        if markup is not None:
            size += sum(np.asarray(getattr(markup, name)).nbytes for name in ARRAY_FIELDS)
    return size


def _within_budget(edits: list[Edit], budget: int, newest_last: bool = True) -> list[Edit]:
    """The edits nearest the present that fit ``budget`` bytes (undo needs them in order)."""
    kept: list[Edit] = []
    for edit in reversed(edits) if newest_last else edits:
        budget -= _edit_bytes(edit)
        if budget < 0:
            break
        kept.append(edit)
    return kept[::-1] if newest_last else kept


def _index_to_json(index: tuple) -> list:
    """A numpy index as JSON.

    >>> _index_to_json((3, slice(None), slice(2, 5)))
    [3, ['slice', None, None, None], ['slice', 2, 5, None]]
    """
    return [["slice", part.start, part.stop, part.step] if isinstance(part, slice) else int(part) for part in index]


def _index_from_json(parts: list) -> tuple:
    return tuple(slice(*part[1:]) if isinstance(part, list) else int(part) for part in parts)


def encode_history(history: History, frame_indices: list[int], revision: int) -> bytes:
    arrays: dict[str, np.ndarray] = {}
    edits = []

    def put_markup(prefix: str, markup: Markup) -> dict:
        for name in ARRAY_FIELDS:
            arrays[f"{prefix}.{name}"] = np.asarray(getattr(markup, name))
        return {"skeleton": definition_to_dict(markup.skeleton), "selected_joint": markup.selected_joint}

    done = _within_budget(history.done[-PERSISTED_EDITS:], PERSISTED_BYTES)
    undone = _within_budget(history.undone[-PERSISTED_EDITS:], PERSISTED_BYTES // 4)  # the last undone is redone first
    for number, edit in enumerate(done + undone):
        entry: dict[str, Any] = {"label": edit.label, "patches": [], "renamed": [list(pair) for pair in edit.renamed]}
        for p, patch in enumerate(edit.patches):
            arrays[f"e{number}.p{p}.before"] = np.asarray(patch.before)
            arrays[f"e{number}.p{p}.after"] = np.asarray(patch.after)
            entry["patches"].append({"field": patch.field, "index": _index_to_json(patch.index)})
        if edit.markup_before is not None and edit.markup_after is not None:
            entry["markup_before"] = put_markup(f"e{number}.before", edit.markup_before)
            entry["markup_after"] = put_markup(f"e{number}.after", edit.markup_after)
        edits.append(entry)
    header = {"format": HISTORY_FORMAT, "revision": revision, "frame_indices": [int(i) for i in frame_indices],
              "done": len(done), "edits": edits}
    buffer = io.BytesIO()
    np.savez(buffer, header=np.array(json.dumps(header)), **arrays)
    return buffer.getvalue()


def _copy(markup: Markup) -> Markup:
    return replace(markup, **{name: np.array(getattr(markup, name), copy=True) for name in ARRAY_FIELDS})


def replays_cleanly(history: History, markup: Markup, limits: MarkupLimits) -> bool:
    """Every undo and redo of ``history`` applies to ``markup`` (a copy of it) and leaves a
    mark-up the loader would accept: a stored history cannot index past the arrays, change
    their shapes or put 1e300 into the points the next save writes."""
    from .archive import ArchiveProblem

    state, trial = _copy(markup), History(list(history.done), list(history.undone), history.limit)
    rows = markup.frame_count
    try:
        for step in [trial.undo] * len(trial.done) + [trial.redo] * (len(history.done) + len(history.undone)):
            state = _copy(step(state))
            joints = len(state.skeleton.joints)
            for name in ROW_FIELDS:
                shape = {"points": (rows, joints, 2), "keyframes": (rows,)}.get(name, (rows, joints))
                if np.shape(getattr(state, name)) != shape:
                    return False
                check_ranges(name, np.asarray(getattr(state, name)), limits)
    except (ArchiveProblem, IndexError, ValueError, TypeError, AttributeError, OverflowError):
        return False
    return True


def read_history(path: Path, frame_indices: list[int], revision: int, markup: Markup | None = None,
                 limits: MarkupLimits | None = None) -> History:
    """The stored history if it fits this mark-up, else an empty one (never an error:
    the history is a convenience, the mark-up is the user's work). Given the ``markup`` it
    belongs to and the project's ``limits``, it is replayed on a copy first
    (:func:`replays_cleanly`)."""
    history = _read_history(path, frame_indices, revision)
    if markup is not None and limits is not None and (history.done or history.undone) \
            and not replays_cleanly(history, markup, limits):
        return History()
    return history


def _read_history(path: Path, frame_indices: list[int], revision: int) -> History:
    from .archive import ArchiveProblem, SafeArchive

    try:
        with SafeArchive(path, "undo history file") as archive:
            header = json.loads(archive.scalar_text("header", HEADER_CHARS))
            if (not isinstance(header, dict) or header.get("format") != HISTORY_FORMAT
                    or header.get("revision") != revision or header.get("frame_indices") != [int(i) for i in frame_indices]):
                return History()
            budget = 2 * PERSISTED_BYTES  # what encode_history keeps, with room; more is not ours
            arrays = {}
            for name in archive.names:
                array = archive.array(name, budget)
                budget -= array.nbytes
                arrays[name] = array

        def get_markup(prefix: str, data: dict) -> Markup:
            skeleton = definition_from_dict(data["skeleton"], path)
            markup = empty_markup(skeleton, len(frame_indices))
            for name in ARRAY_FIELDS:
                getattr(markup, name)[...] = arrays[f"{prefix}.{name}"]
            # Earlier versions kept the settings with each mark-up; the project keeps them now.
            return replace(markup, selected_joint=int(data["selected_joint"]))

        edits = []
        for number, entry in enumerate(header["edits"]):
            patches = []
            for p, data in enumerate(entry["patches"]):
                if data["field"] not in ARRAY_FIELDS:
                    continue  # a setting's patch of an earlier version: settings are no undo step now
                patches.append(Patch(data["field"], _index_from_json(data["index"]),
                                     arrays[f"e{number}.p{p}.before"], arrays[f"e{number}.p{p}.after"]))
            before = get_markup(f"e{number}.before", entry["markup_before"]) if "markup_before" in entry else None
            after = get_markup(f"e{number}.after", entry["markup_after"]) if "markup_after" in entry else None
            renamed = tuple((str(new), str(old)) for new, old in entry.get("renamed", []))
            edits.append(Edit(str(entry["label"]), tuple(patches), before, after, renamed))
        done = int(header["done"])
        return History(done=edits[:done], undone=edits[done:])
    except (ArchiveProblem, OSError, ValueError, KeyError, TypeError, IndexError, EOFError, RecursionError,
            AttributeError, SkeletonFileError):
        return History()
