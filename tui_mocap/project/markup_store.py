"""The mark-up as the project stores it: rows keyed by *source frame index*.

A row belongs to a source frame, not to a position in the list of grabbed frames, so
grabbing or removing frames never moves a point to another frame, and the points of a
removed frame wait for the frame to come back. The editor works on a *view*: one row per
grabbed frame, in order (:meth:`StoredMarkup.view`); its edits go back with
:meth:`StoredMarkup.merge`.

On disk the rows live in ``markup.npz`` (docs/project-format.md): numpy arrays, written
atomically in one file, so a crash leaves the previous mark-up or the new one.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..annotation.markup import Markup, PointSource, Visibility, empty_markup, with_skeleton
from ..annotation.skeleton_definition import SkeletonDefinition
from ..annotation.skeleton_json import definition_from_dict, definition_to_dict
from ..errors import SkeletonFileError
from .errors import ProjectError

MARKUP_FILE = "markup.npz"
MARKUP_FORMAT = "tui-mocap markup"
MARKUP_FORMAT_VERSION = 2  # 2: source 3, a tracking suggestion (version 1 files read as they are)
JOINT_FIELDS = ("points", "visibility", "source", "confidence", "review", "depth_signs", "typed_depth")
ROW_FIELDS = JOINT_FIELDS + ("keyframes",)
_DTYPES = {"points": np.float64, "visibility": np.int8, "source": np.int8, "confidence": np.float32,
           "review": np.bool_, "depth_signs": np.int8, "typed_depth": np.float64, "keyframes": np.bool_}


@dataclass
class StoredMarkup:
    """Every marked row of the project; ``rows`` row ``r`` is source frame ``frame_index[r]``
    (sorted, unique). The settings fields of ``rows`` are unused: they live in the project."""

    rows: Markup
    frame_index: np.ndarray  # (rows,) int64
    extra: dict[str, Any] = field(default_factory=dict)  # keys of a newer mark-up, kept on save

    @property
    def skeleton(self) -> SkeletonDefinition:
        return self.rows.skeleton

    @classmethod
    def empty(cls, skeleton: SkeletonDefinition) -> StoredMarkup:
        return cls(empty_markup(skeleton, 0), np.zeros(0, np.int64))

    @classmethod
    def from_rows(cls, markup: Markup, frame_index: list[int] | np.ndarray, extra: dict | None = None) -> StoredMarkup:
        """Rows given in any order (duplicates: the last wins), kept sorted by source index."""
        index = np.asarray(frame_index, np.int64)
        order = np.argsort(index, kind="stable")
        keep = np.ones(order.size, bool)
        keep[:-1] = index[order][1:] != index[order][:-1]
        order = order[keep]
        rows = empty_markup(markup.skeleton, order.size)
        for name in ROW_FIELDS:
            getattr(rows, name)[:] = getattr(markup, name)[order]
        return cls(rows, index[order], dict(extra or {}))

    def holds_something(self) -> np.ndarray:
        """(rows,) the row holds anything the user (or the tracker) put there."""
        r = self.rows
        return (r.present.any(axis=1) | r.keyframes | r.review.any(axis=1) | (r.depth_signs != 0).any(axis=1)
                | np.isfinite(r.typed_depth).any(axis=1))

    def view(self, indices: list[int]) -> Markup:
        """A mark-up with one row per source frame of ``indices`` (a copy; rows never
        marked are empty)."""
        wanted = np.asarray(indices, np.int64)
        markup = empty_markup(self.skeleton, wanted.size)
        if self.frame_index.size and wanted.size:
            at = np.clip(np.searchsorted(self.frame_index, wanted), 0, self.frame_index.size - 1)
            found = self.frame_index[at] == wanted
            for name in ROW_FIELDS:
                getattr(markup, name)[found] = getattr(self.rows, name)[at[found]]
        return markup

    def merge(self, markup: Markup, indices: list[int], came_from: dict[str, str] | None = None) -> None:
        """Take the rows of a view back (``markup`` row ``r`` is source frame ``indices[r]``).
        Rows of other source frames stay; after a skeleton edit they are re-expressed for
        the new skeleton by joint name (``came_from[new] = old`` after a rename)."""
        wanted = np.asarray(indices, np.int64)
        same_skeleton = markup.skeleton == self.skeleton
        if same_skeleton and self.frame_index.size:
            at = np.clip(np.searchsorted(self.frame_index, wanted), 0, self.frame_index.size - 1)
            if wanted.size == 0 or bool((self.frame_index[at] == wanted).all()):
                for name in ROW_FIELDS:  # the usual case: every row is there already
                    getattr(self.rows, name)[at] = getattr(markup, name)
                return
        others = ~np.isin(self.frame_index, wanted)
        kept = self.holds_something() & others
        hidden = empty_markup(self.skeleton, int(kept.sum()))
        for name in ROW_FIELDS:
            getattr(hidden, name)[:] = getattr(self.rows, name)[kept]
        if not same_skeleton:
            hidden = with_skeleton(hidden, markup.skeleton, came_from)
        joined = empty_markup(markup.skeleton, hidden.frame_count + wanted.size)
        for name in ROW_FIELDS:
            getattr(joined, name)[:] = np.concatenate([getattr(hidden, name), getattr(markup, name)])
        merged = StoredMarkup.from_rows(joined, np.concatenate([self.frame_index[kept], wanted]), self.extra)
        self.rows, self.frame_index = merged.rows, merged.frame_index

    def copy(self) -> StoredMarkup:
        rows = replace(self.rows, **{name: getattr(self.rows, name).copy() for name in ROW_FIELDS})
        return StoredMarkup(rows, self.frame_index.copy(), json.loads(json.dumps(self.extra)))


# ---- markup.npz ------------------------------------------------------------------------------

def encode_markup(stored: StoredMarkup, revision: int) -> bytes:
    """The bytes of ``markup.npz`` (uncompressed: writing must stay quick)."""
    buffer = io.BytesIO()
    arrays = {name: np.ascontiguousarray(getattr(stored.rows, name), _DTYPES[name]) for name in ROW_FIELDS}
    np.savez(buffer, format=np.array(MARKUP_FORMAT), version=np.array(MARKUP_FORMAT_VERSION, np.int64),
             revision=np.array(revision, np.int64), frame_index=stored.frame_index.astype(np.int64),
             skeleton=np.array(json.dumps(definition_to_dict(stored.skeleton), ensure_ascii=False)),
             extra=np.array(json.dumps(stored.extra, ensure_ascii=False)), **arrays)
    return buffer.getvalue()


def read_markup_file(path: Path) -> tuple[StoredMarkup, int]:
    """Read and check ``markup.npz``; returns the rows and the revision written with them.
    Errors name the file and the array at fault (``$.points``)."""

    def fail(where: str, message: str) -> ProjectError:
        return ProjectError(path, 0, 0, f"{where}: {message}")

    try:
        with np.load(path, allow_pickle=False) as archive:
            data = {name: archive[name] for name in archive.files}
    except FileNotFoundError:
        raise fail("$", "the project lists a mark-up but this file is missing") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as error:
        raise fail("$", f"not a readable mark-up file ({error})") from None
    for name in ("format", "version", "frame_index", "skeleton") + ROW_FIELDS:
        if name not in data:
            raise fail(f"$.{name}", "missing")
    if data["format"].shape != () or str(data["format"]) != MARKUP_FORMAT:
        raise fail("$.format", f"expected {MARKUP_FORMAT!r}: this is not a tui-mocap mark-up")
    version = data["version"]
    if version.shape != () or version.dtype.kind not in "iu":
        raise fail("$.version", "expected a whole number")
    if int(version) > MARKUP_FORMAT_VERSION:
        raise fail("$.version", f"version {int(version)} is newer than this tui-mocap reads ({MARKUP_FORMAT_VERSION})")
    try:
        skeleton = definition_from_dict(json.loads(str(data["skeleton"])), path)
    except (ValueError, RecursionError) as error:
        raise fail("$.skeleton", f"expected SKELETON.json text ({error})") from None
    except SkeletonFileError as error:
        raise fail("$.skeleton", error.message) from None
    index = data["frame_index"]
    if index.ndim != 1 or index.dtype.kind not in "iu":
        raise fail("$.frame_index", "expected a list of whole numbers (source frame indices)")
    if index.size and (index.min() < 0 or (np.diff(index) <= 0).any()):
        raise fail("$.frame_index", "expected source frame indices from 0, increasing, each once")
    rows, joints = index.size, len(skeleton.joints)
    markup = empty_markup(skeleton, rows)
    for name in ROW_FIELDS:
        value = data[name]
        shape = {"points": (rows, joints, 2), "keyframes": (rows,)}.get(name, (rows, joints))
        if value.shape != shape or value.dtype.kind not in ("b" if _DTYPES[name] is np.bool_ else "biuf"):
            raise fail(f"$.{name}", f"expected {'true/false' if _DTYPES[name] is np.bool_ else 'numbers'} "
                       f"shaped {shape}, found {value.dtype} shaped {value.shape}")
        getattr(markup, name)[:] = value
    for name, low, high in (("visibility", 0, 2), ("source", 0, int(PointSource.SUGGESTED)), ("depth_signs", -1, 1)):
        value = getattr(markup, name)
        if value.size and (value.min() < low or value.max() > high):
            raise fail(f"$.{name}", f"expected values from {low} to {high}")
    markup.points[markup.visibility == Visibility.ABSENT] = np.nan
    markup.source[(markup.source != PointSource.NONE) & ~markup.present] = PointSource.NONE
    markup.confidence[:] = np.nan_to_num(np.clip(markup.confidence, 0, 1))
    extra: dict[str, Any] = {}
    if "extra" in data:
        try:
            extra = json.loads(str(data["extra"]))
        except (ValueError, RecursionError):
            raise fail("$.extra", "expected JSON text") from None
        if not isinstance(extra, dict):
            raise fail("$.extra", "expected a JSON object")
    revision = int(data["revision"]) if "revision" in data and data["revision"].shape == () else 0
    return StoredMarkup(markup, index.astype(np.int64), extra), revision
