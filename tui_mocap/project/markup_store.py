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
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..annotation.markup import Markup, PointSource, Visibility, empty_markup, with_skeleton
from ..annotation.skeleton_definition import SkeletonDefinition
from ..annotation.skeleton_json import definition_from_dict, definition_to_dict
from ..errors import SkeletonFileError
from .errors import whole_file_error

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


MAX_TEXT_CHARS = 4 * 2**20  # the skeleton and the extra keys: far above any real skeleton
POINT_MARGIN = 10  # points may stray off the image (a tracked joint leaving it), up to this many image sizes


@dataclass(frozen=True)
class MarkupLimits:
    """What the project allows its mark-up: source frames below ``frame_limit`` and points
    near its image of ``width`` x ``height`` pixels (:data:`POINT_MARGIN` image sizes around it)."""

    frame_limit: int
    width: int
    height: int

    def point_bounds(self) -> tuple[float, float, float, float]:
        """(x low, x high, y low, y high) of an acceptable point.

        >>> MarkupLimits(540, 960, 540).point_bounds()
        (-9600.0, 10560.0, -5400.0, 5940.0)
        """
        return (-POINT_MARGIN * float(self.width), (POINT_MARGIN + 1) * float(self.width),
                -POINT_MARGIN * float(self.height), (POINT_MARGIN + 1) * float(self.height))


def read_markup_file(path: Path, limits: MarkupLimits) -> tuple[StoredMarkup, int]:
    """Read and check ``markup.npz`` whole before use; returns the rows and the revision
    written with them. Every array's shape is checked against the project's frames and the
    skeleton's joints before it is read, its dtype and its values after. Errors name the file
    and the array at fault (``$.points``), with no line: an array has none."""
    import os

    from .archive import ArchiveProblem, SafeArchive

    if not os.path.lexists(path):
        raise whole_file_error(path, "$: the project lists a mark-up but this file is missing")
    try:
        with SafeArchive(path, "mark-up file") as archive:
            return _read_markup_archive(archive, limits)
    except ArchiveProblem as problem:
        raise whole_file_error(path, f"{problem.where}: {problem.message}") from None


def _read_markup_archive(archive, limits: MarkupLimits) -> tuple[StoredMarkup, int]:
    from .archive import ArchiveProblem as Fail

    if archive.scalar_text("format", 64) != MARKUP_FORMAT:
        raise Fail("$.format", f"expected {MARKUP_FORMAT!r}: this is not a tui-mocap mark-up")
    version = archive.scalar_whole("version")
    if version > MARKUP_FORMAT_VERSION:
        raise Fail("$.version", f"version {version} is newer than this tui-mocap reads ({MARKUP_FORMAT_VERSION})")
    revision = archive.scalar_whole("revision") if "revision" in archive else 0
    if revision < 0:
        raise Fail("$.revision", f"expected a whole number from 0, found {revision}")
    skeleton = _skeleton(archive.scalar_text("skeleton", MAX_TEXT_CHARS), archive.path)
    index = _frame_index(archive, limits.frame_limit)
    rows, joints = index.size, len(skeleton.joints)
    markup = empty_markup(skeleton, rows)
    for name in ROW_FIELDS:
        shape = {"points": (rows, joints, 2), "keyframes": (rows,)}.get(name, (rows, joints))
        header = archive.header(name)
        kinds = "b" if _DTYPES[name] is np.bool_ else ("biuf" if _DTYPES[name] in (np.float64, np.float32) else "biu")
        if header.shape != shape or header.dtype.kind not in kinds:
            expected = {"b": "true/false", "biu": "whole numbers"}.get(kinds, "numbers")
            raise Fail(f"$.{name}", f"expected {expected} shaped {shape}, found {header.describe()}")
        getattr(markup, name)[:] = check_ranges(name, archive.array(name), limits)
    markup.points[markup.visibility == Visibility.ABSENT] = np.nan
    markup.source[(markup.source != PointSource.NONE) & ~markup.present] = PointSource.NONE
    extra: dict[str, Any] = {}
    if "extra" in archive:
        try:
            extra = json.loads(archive.scalar_text("extra", MAX_TEXT_CHARS))
        except (ValueError, RecursionError):
            raise Fail("$.extra", "expected JSON text") from None
        if not isinstance(extra, dict):
            raise Fail("$.extra", "expected a JSON object")
    return StoredMarkup(markup, index, extra), revision


def _skeleton(text: str, path: Path) -> SkeletonDefinition:
    from .archive import ArchiveProblem as Fail

    try:
        return definition_from_dict(json.loads(text), path)
    except (ValueError, RecursionError) as error:
        raise Fail("$.skeleton", f"expected SKELETON.json text ({str(error)[:120]})") from None
    except SkeletonFileError as error:
        raise Fail("$.skeleton", error.message) from None
    except (TypeError, AttributeError, KeyError):
        raise Fail("$.skeleton", "expected SKELETON.json text (a JSON object of joints)") from None


def _frame_index(archive, frame_limit: int) -> np.ndarray:
    """``frame_index``: source frames below ``frame_limit``, increasing, each once (so at
    most ``frame_limit`` rows: the shape is checked before the array is read)."""
    from .archive import ArchiveProblem as Fail

    header = archive.header("frame_index")
    if len(header.shape) != 1 or header.dtype.kind not in "iu":
        raise Fail("$.frame_index", f"expected a list of whole numbers (source frame indices), found {header.describe()}")
    if header.shape[0] > frame_limit:
        raise Fail("$.frame_index", f"{header.shape[0]} rows for a source of {frame_limit} frames")
    index = archive.array("frame_index")
    if index.size and (index.min() < 0 or index.max() >= frame_limit):
        bad = int(index.min()) if index.min() < 0 else int(index.max())
        raise Fail("$.frame_index", f"expected source frames from 0 to {frame_limit - 1}, found {bad}")
    if (np.diff(index) <= 0).any():
        at = int(np.flatnonzero(np.diff(index) <= 0)[0]) + 1
        raise Fail("$.frame_index", f"expected source frame indices increasing, each once; "
                   f"row {at} is {int(index[at])} after {int(index[at - 1])}")
    return index.astype(np.int64)


_CODE_RANGES = {"visibility": (0, 2), "source": (0, int(PointSource.SUGGESTED)), "depth_signs": (-1, 1)}


def check_ranges(name: str, value: np.ndarray, limits: MarkupLimits) -> np.ndarray:
    """``value`` when every element is in the range ``name`` allows; else the first that is not."""
    from .archive import ArchiveProblem as Fail

    def first(bad: np.ndarray) -> str:
        at = tuple(int(i) for i in np.argwhere(bad)[0])
        return f"found {value[at].item()!r} at {list(at)}"

    if name in _CODE_RANGES:
        low, high = _CODE_RANGES[name]
        bad = (value < low) | (value > high)
        if bad.any():
            raise Fail(f"$.{name}", f"expected values from {low} to {high}, {first(bad)}")
    elif name == "points":
        x_low, x_high, y_low, y_high = limits.point_bounds()
        with np.errstate(invalid="ignore"):
            bad = np.isinf(value) | (value[..., :1] < x_low) | (value[..., :1] > x_high) \
                | (value[..., 1:] < y_low) | (value[..., 1:] > y_high)
        if bad.any():
            raise Fail("$.points", f"expected pixels of the {limits.width}x{limits.height} image (or within "
                       f"{POINT_MARGIN} image sizes of it; NaN where absent), {first(bad)}")
    elif name == "confidence":
        bad = ~((value >= 0) & (value <= 1))
        if bad.any():
            raise Fail("$.confidence", f"expected numbers from 0 to 1, {first(bad)}")
    elif name == "typed_depth":
        bad = np.isinf(value)
        if bad.any():
            raise Fail("$.typed_depth", f"expected finite depths (NaN where not set), {first(bad)}")
    return value
