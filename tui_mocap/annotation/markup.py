"""The 2D mark-up of a clip: where every joint is on every frame, and how sure we are.

Points are source-image pixels (floats, rows growing downwards), ``(frames, joints, 2)``,
NaN where a joint is absent. The JSON form (docs/markup-json.md) is what a project stores
under its ``"markup"`` key.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import IntEnum
from pathlib import Path

import numpy as np

from ..errors import MarkupError, SkeletonFileError
from .skeleton_definition import SkeletonDefinition
from .skeleton_json import definition_from_dict, definition_to_dict

MARKUP_VERSION = 1


class Visibility(IntEnum):
    ABSENT = 0  # not in the picture (or not placed yet): no point
    VISIBLE = 1  # seen where it is
    OCCLUDED = 2  # hidden; the point is a guess by the user or the tracker


VISIBILITY_LETTERS = "avo"  # JSON letter of each Visibility value


class PointSource(IntEnum):
    NONE = 0
    USER = 1  # placed or moved by the user
    TRACKED = 2  # filled by the tracker, sure enough (or accepted by the user)
    SUGGESTED = 3  # filled by the tracker below its confidence threshold: shown, not used until accepted


SOURCE_LETTERS = " uts"  # JSON letter of each PointSource value


@dataclass
class Markup:
    skeleton: SkeletonDefinition
    points: np.ndarray  # (frames, joints, 2) float64, NaN where absent
    visibility: np.ndarray  # (frames, joints) int8 Visibility
    source: np.ndarray  # (frames, joints) int8 PointSource
    confidence: np.ndarray  # (frames, joints) float32 0..1 (1 for the user's points)
    review: np.ndarray  # (frames, joints) bool: the user should look at this point
    keyframes: np.ndarray  # (frames,) bool: frames the user marked as keyframes
    depth_signs: np.ndarray  # (frames, joints) int8 bone sign set by the user, 0 where not set
    typed_depth: np.ndarray  # (frames, joints) float64 depth from the parent (length units), NaN where not set
    selected_frame: int = 0
    selected_joint: int = 0
    # Keys of a newer version, kept on save; and, read from a version-1 project, its
    # "reconstruction" block (the project's settings hold it from then on).
    extra: dict = field(default_factory=dict)

    @property
    def frame_count(self) -> int:
        return int(self.points.shape[0])

    @property
    def present(self) -> np.ndarray:
        """(frames, joints) the joint has a point on that frame."""
        return (self.visibility != Visibility.ABSENT) & np.isfinite(self.points).all(axis=-1)

    @property
    def present_points(self) -> np.ndarray:
        """(frames, joints, 2) the points, NaN where the joint has none."""
        return np.where(self.present[..., None], self.points, np.nan)

    @property
    def suggested(self) -> np.ndarray:
        """(frames, joints) the point is a tracking suggestion the user has not accepted."""
        return self.present & (self.source == PointSource.SUGGESTED)

    @property
    def used(self) -> np.ndarray:
        """(frames, joints) the point counts: present and not a mere suggestion. The
        reconstruction takes these; suggestions are treated as absent there."""
        return self.present & (self.source != PointSource.SUGGESTED)

    def frame_done(self) -> np.ndarray:
        """(frames,) every joint has a point."""
        return self.present.all(axis=1)

    def frame_needs_review(self) -> np.ndarray:
        """(frames,) some point on the frame needs the user's eye."""
        return self.review.any(axis=1)


def suggestion_share(markup: Markup) -> float:
    """The share of the points that are suggestions not yet accepted (0 with no points).

    >>> from .skeleton_definition import JointSpec
    >>> m = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 2)
    >>> m.points[:] = 1.0; m.visibility[:] = Visibility.VISIBLE; m.source[:] = PointSource.TRACKED
    >>> m.source[1, 1] = PointSource.SUGGESTED
    >>> suggestion_share(m), int(m.used.sum())
    (0.25, 3)
    """
    points = int(markup.present.sum())
    return int(markup.suggested.sum()) / points if points else 0.0


def empty_markup(skeleton: SkeletonDefinition, frame_count: int) -> Markup:
    """A mark-up with no points yet.

    >>> from .skeleton_definition import JointSpec
    >>> m = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 3)
    >>> m.points.shape, bool(m.frame_done().any())
    ((3, 2, 2), False)
    """
    joints = len(skeleton.joints)
    return Markup(
        skeleton=skeleton,
        points=np.full((frame_count, joints, 2), np.nan),
        visibility=np.zeros((frame_count, joints), np.int8),
        source=np.zeros((frame_count, joints), np.int8),
        confidence=np.zeros((frame_count, joints), np.float32),
        review=np.zeros((frame_count, joints), bool),
        keyframes=np.zeros(frame_count, bool),
        depth_signs=np.zeros((frame_count, joints), np.int8),
        typed_depth=np.full((frame_count, joints), np.nan),
    )


def with_skeleton(markup: Markup, skeleton: SkeletonDefinition, came_from: dict[str, str] | None = None) -> Markup:
    """The mark-up re-expressed for an edited skeleton: each new joint takes the columns of
    the old joint of the same name (or ``came_from[new_name]`` after a rename); new joints
    start absent, removed joints' points are dropped."""
    came_from = came_from or {}
    old_names = markup.skeleton.names
    fresh = empty_markup(skeleton, markup.frame_count)
    new_columns, old_columns = [], []
    for new_index, name in enumerate(skeleton.names):
        old_name = came_from.get(name, name)
        if old_name in old_names:
            new_columns.append(new_index)
            old_columns.append(old_names.index(old_name))
    for name in ("points", "visibility", "source", "confidence", "review", "depth_signs", "typed_depth"):
        getattr(fresh, name)[:, new_columns] = getattr(markup, name)[:, old_columns]
    selected = markup.skeleton.names[markup.selected_joint] if markup.selected_joint < len(old_names) else None
    joint = skeleton.names.index(selected) if selected in skeleton.names else 0
    return replace(fresh, keyframes=markup.keyframes.copy(), selected_frame=markup.selected_frame, selected_joint=joint,
                   extra=dict(markup.extra))


# ---- JSON ------------------------------------------------------------------------------

def _round(value: float) -> float:
    return round(float(value), 3)


def markup_to_dict(markup: Markup) -> dict:
    """The JSON-ready form (see docs/markup-json.md); a ``"reconstruction"`` block read
    with it is in ``extra`` and written back as it was."""
    frames = []
    present = markup.present
    for f in range(markup.frame_count):
        points = [[_round(x), _round(y)] if present[f, j] else None for j, (x, y) in enumerate(markup.points[f].tolist())]
        entry: dict = {
            "points": points,
            "visibility": "".join(VISIBILITY_LETTERS[v] for v in markup.visibility[f].tolist()),
        }
        if (markup.source[f] != PointSource.NONE).any():
            entry["source"] = "".join(SOURCE_LETTERS[s] for s in markup.source[f].tolist())
            entry["confidence"] = [round(float(c), 3) for c in markup.confidence[f].tolist()]
        if markup.keyframes[f]:
            entry["keyframe"] = True
        if markup.review[f].any():
            entry["review"] = [markup.skeleton.names[j] for j in np.flatnonzero(markup.review[f])]
        signs = {markup.skeleton.names[j]: int(markup.depth_signs[f, j]) for j in np.flatnonzero(markup.depth_signs[f])}
        if signs:
            entry["depth_signs"] = signs
        typed = {markup.skeleton.names[j]: float(markup.typed_depth[f, j]) for j in np.flatnonzero(np.isfinite(markup.typed_depth[f]))}
        if typed:
            entry["typed_depth"] = typed
        frames.append(entry)
    data = dict(markup.extra)
    data.update({
        "version": MARKUP_VERSION,
        "skeleton": definition_to_dict(markup.skeleton),
        "frames": frames,
        "selected": {"frame": markup.selected_frame, "joint": markup.skeleton.names[markup.selected_joint]},
    })
    return data


def markup_from_dict(data: object, path: str | Path = "project.json") -> Markup:
    """Read the ``"markup"`` object of a project; errors name the JSON path of the problem.

    >>> m = markup_from_dict({"skeleton": {"joints": [{"name": "a", "parent": None}]},
    ...                       "frames": [{"points": [[1.5, 2.0]], "visibility": "v"}]})
    >>> m.points.tolist(), m.visibility.tolist()
    ([[[1.5, 2.0]]], [[1]])
    """

    def fail(where: str, message: str) -> MarkupError:
        return MarkupError(path, 0, 0, f"markup{where}: {message}")

    if not isinstance(data, dict):
        raise fail("", "expected an object")
    version = data.get("version", MARKUP_VERSION)
    if not isinstance(version, int) or version > MARKUP_VERSION:
        raise fail(".version", f"version {version!r} is newer than this program reads ({MARKUP_VERSION})")
    try:
        skeleton = definition_from_dict(data.get("skeleton"), path)
    except SkeletonFileError as error:  # it has no line inside project.json: name the JSON path instead
        raise fail(".skeleton", error.message) from None
    frames = data.get("frames")
    if not isinstance(frames, list):
        raise fail(".frames", "expected a list with one object per frame")
    markup = empty_markup(skeleton, len(frames))
    names = skeleton.names
    joints = len(names)
    for f, entry in enumerate(frames):
        where = f".frames[{f}]"
        if not isinstance(entry, dict):
            raise fail(where, "expected an object with points and visibility")
        points = entry.get("points", [None] * joints)
        if not isinstance(points, list) or len(points) != joints:
            raise fail(where + ".points", f"expected a list of {joints} points ([x, y] or null)")
        for j, point in enumerate(points):
            if point is None:
                continue
            if (not isinstance(point, list) or len(point) != 2
                    or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in point)):
                raise fail(f"{where}.points[{j}]", f"expected [x, y] or null for joint {names[j]!r}, found {point!r}")
            markup.points[f, j] = point
        visibility = entry.get("visibility", "".join("a" if p is None else "v" for p in points))
        if not isinstance(visibility, str) or len(visibility) != joints or set(visibility) - set(VISIBILITY_LETTERS):
            raise fail(where + ".visibility", f"expected {joints} letters of v (visible), o (occluded), a (absent)")
        markup.visibility[f] = [VISIBILITY_LETTERS.index(c) for c in visibility]
        source = entry.get("source")
        if source is not None:
            if not isinstance(source, str) or len(source) != joints or set(source) - set(SOURCE_LETTERS):
                raise fail(where + ".source", f"expected {joints} letters of u (user), t (tracked), s (suggested) or space")
            markup.source[f] = [SOURCE_LETTERS.index(c) for c in source]
        confidence = entry.get("confidence")
        if confidence is not None:
            if not isinstance(confidence, list) or len(confidence) != joints:
                raise fail(where + ".confidence", f"expected {joints} numbers")
            markup.confidence[f] = confidence
        markup.keyframes[f] = bool(entry.get("keyframe", False))
        for key, target in (("review", markup.review),):
            for name in entry.get(key, []):
                if name not in names:
                    raise fail(f"{where}.{key}", f"unknown joint {name!r}")
                target[f, names.index(name)] = True
        for name, sign in entry.get("depth_signs", {}).items():
            if name not in names or sign not in (-1, 1):
                raise fail(f"{where}.depth_signs", f"expected joint: 1 or -1, found {name!r}: {sign!r}")
            markup.depth_signs[f, names.index(name)] = sign
        for name, depth in entry.get("typed_depth", {}).items():
            if name not in names or not isinstance(depth, (int, float)):
                raise fail(f"{where}.typed_depth", f"expected joint: number, found {name!r}: {depth!r}")
            markup.typed_depth[f, names.index(name)] = depth
    markup.points[markup.visibility == Visibility.ABSENT] = np.nan
    selected = data.get("selected", {}) or {}
    markup.selected_frame = min(max(int(selected.get("frame", 0)), 0), max(len(frames) - 1, 0))
    markup.selected_joint = names.index(selected["joint"]) if selected.get("joint") in names else 0
    known = {"version", "skeleton", "frames", "selected"}
    markup.extra = {k: v for k, v in data.items() if k not in known}
    return markup

