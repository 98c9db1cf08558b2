"""Undo and redo for mark-up edits, as pure data.

An :class:`Edit` records, for each region of the mark-up it touches, the values before
and after. Edits that change the skeleton record the whole mark-up before and after.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..playback import frame_label
from .markup import Markup, PointSource, Visibility, with_skeleton
from .skeleton_definition import SkeletonDefinition
from .skeleton_edits import append_joint

ARRAY_FIELDS = ("points", "visibility", "source", "confidence", "review", "keyframes", "depth_signs", "typed_depth")


@dataclass(frozen=True)
class Patch:
    field: str
    index: tuple  # numpy index into the field's array
    before: object
    after: object


@dataclass(frozen=True)
class Edit:
    label: str  # what the user did, for "undo: move left knee"
    patches: tuple[Patch, ...] = ()
    markup_before: Markup | None = None  # skeleton edits replace the whole mark-up
    markup_after: Markup | None = None
    renamed: tuple[tuple[str, str], ...] = ()  # (new name, old name) of joints a skeleton edit renamed

    def came_from(self, forward: bool = True) -> dict[str, str]:
        """Which old joint each new joint takes its points from (renames only), for the
        rows of frames this edit did not see; undoing runs it the other way."""
        return {new: old for new, old in self.renamed} if forward else {old: new for new, old in self.renamed}


def _apply_patches(markup: Markup, patches: tuple[Patch, ...], use_after: bool) -> Markup:
    # Undone last to first: patches of one edit may overlap (a suggestion taken in with the
    # move that made it the user's), and the first patch's "before" is the true one.
    for patch in patches if use_after else reversed(patches):
        value = patch.after if use_after else patch.before
        getattr(markup, patch.field)[patch.index] = value
    return markup


def apply_edit(markup: Markup, edit: Edit, forward: bool = True) -> Markup:
    """Apply (or take back) an edit of patches in place, outside any history."""
    return _apply_patches(markup, edit.patches, use_after=forward)


def array_edit(markup: Markup, label: str, changes: dict[str, tuple[tuple, object]]) -> Edit:
    """An edit setting ``field[index] = value`` for each ``field: (index, value)``."""
    patches = []
    for name, (index, value) in changes.items():
        if name in ARRAY_FIELDS:
            target = getattr(markup, name)
            before = np.array(target[index], copy=True)
            after = np.broadcast_to(np.asarray(value, dtype=target.dtype), before.shape).copy()
            patches.append(Patch(name, index, before, after))
        else:
            raise KeyError(f"no mark-up field {name!r}")
    return Edit(label, tuple(patches))


def move_point(markup: Markup, frame: int, joint: int, xy: tuple[float, float],
               visibility: Visibility | None = None, label: str | None = None) -> Edit:
    """Place or move a point by hand: visible (unless occluded already), full confidence;
    ``label`` says what undo undoes (default "move NAME")."""
    current = Visibility(int(markup.visibility[frame, joint]))
    if visibility is None:
        visibility = Visibility.VISIBLE if current == Visibility.ABSENT else current
    name = markup.skeleton.names[joint]
    return array_edit(markup, label or f"move {name.replace('_', ' ')}", {
        "points": ((frame, joint), xy), "visibility": ((frame, joint), int(visibility)),
        "source": ((frame, joint), int(PointSource.USER)), "confidence": ((frame, joint), 1.0),
        "review": ((frame, joint), False),
    })


def set_visibility(markup: Markup, frame: int, joint: int, visibility: Visibility) -> Edit:
    changes: dict = {"visibility": ((frame, joint), int(visibility))}
    if visibility == Visibility.ABSENT:
        changes["points"] = ((frame, joint), (np.nan, np.nan))
        changes["source"] = ((frame, joint), int(PointSource.NONE))
    return array_edit(markup, f"mark {markup.skeleton.names[joint].replace('_', ' ')} {visibility.name.lower()}", changes)


def toggle_keyframe(markup: Markup, frame: int) -> Edit:
    return array_edit(markup, "toggle keyframe", {"keyframes": ((frame,), not bool(markup.keyframes[frame]))})


def toggle_depth_sign(markup: Markup, frame: int, joint: int, current_sign: int) -> Edit:
    """Flip the bone's sign from ``current_sign`` (what the reconstruction used) from this
    frame on; it holds until the user sets the sign again."""
    return array_edit(markup, f"flip depth of {markup.skeleton.names[joint].replace('_', ' ')}",
                      {"depth_signs": ((frame, joint), -1 if current_sign >= 0 else 1)})


def set_typed_depth(markup: Markup, frame: int, joint: int, depth: float | None) -> Edit:
    return array_edit(markup, f"type depth of {markup.skeleton.names[joint].replace('_', ' ')}",
                      {"typed_depth": ((frame, joint), np.nan if depth is None else depth)})


def fill_tracked(markup: Markup, frames: slice, points: np.ndarray, confidence: np.ndarray,
                 review: np.ndarray) -> Edit:
    """Store tracker output for a range of frames; points the user placed are left alone,
    points the tracker lost (NaN) are flagged for review. Points the tracker is unsure of
    (``review``: below its confidence threshold) become suggestions, which the
    reconstruction leaves out until the user accepts or moves them."""
    region = (frames, slice(None))
    user = markup.source[region] == PointSource.USER
    tracked = ~user & np.isfinite(points).all(axis=-1)
    keep_points = np.where(user[..., None], markup.points[region], np.where(tracked[..., None], points, markup.points[region]))
    source = np.where(review, int(PointSource.SUGGESTED), int(PointSource.TRACKED))
    return array_edit(markup, "track", {
        "points": (region, keep_points),
        "source": (region, np.where(tracked, source, markup.source[region])),
        "confidence": (region, np.where(tracked, confidence, markup.confidence[region])),
        # A point the tracker lost stays as it was but is flagged: the user should place it.
        "review": (region, np.where(user, markup.review[region], review | ~tracked)),
        "visibility": (region, np.where(tracked & (markup.visibility[region] == Visibility.ABSENT), int(Visibility.VISIBLE), markup.visibility[region])),
    })


def accept_suggestions(markup: Markup, frame: int) -> Edit:
    """The user vouches for the frame's tracking suggestions: they count from now on
    (tracked, with the tracker's confidence kept) and no longer ask for review."""
    suggested = markup.suggested[frame]
    return array_edit(markup, f"accept suggestions on {frame_label(frame, markup.frame_count)}", {
        "source": ((frame,), np.where(suggested, int(PointSource.TRACKED), markup.source[frame])),
        "review": ((frame,), markup.review[frame] & ~suggested),
    })


def place_new_joint(markup: Markup, name: str, frame: int, xy: tuple[float, float], parent: str | None = None) -> Edit:
    """Add a joint and place it on ``frame`` in one undoable step; without ``parent`` the
    previous joint is the parent."""
    after = with_skeleton(markup, append_joint(markup.skeleton, name, parent))
    joint = len(after.skeleton.joints) - 1
    after.points[frame, joint] = xy
    after.visibility[frame, joint] = Visibility.VISIBLE
    after.source[frame, joint] = PointSource.USER
    after.confidence[frame, joint] = 1.0
    after.selected_joint = joint
    return Edit(f"place {name.replace('_', ' ')}", markup_before=markup, markup_after=after)


def skeleton_edit(markup: Markup, label: str, skeleton: SkeletonDefinition, came_from: dict[str, str] | None = None) -> Edit:
    """An edit of the skeleton (add, rename, reparent, remove or insert a joint)."""
    renamed = tuple((new, old) for new, old in (came_from or {}).items() if new != old)
    return Edit(label, markup_before=markup, markup_after=with_skeleton(markup, skeleton, came_from), renamed=renamed)


@dataclass
class History:
    """Done edits (undoable) and undone ones (redoable); a new edit clears the redo list.

    >>> from .skeleton_definition import JointSpec
    >>> from .markup import empty_markup
    >>> m = empty_markup(SkeletonDefinition((JointSpec("a"),)), 2)
    >>> h = History()
    >>> m = h.do(m, move_point(m, 0, 0, (3.0, 4.0)))
    >>> m = h.undo(m); bool(np.isnan(m.points[0, 0, 0]))
    True
    >>> m = h.redo(m); m.points[0, 0].tolist()
    [3.0, 4.0]
    """

    done: list[Edit] = field(default_factory=list)
    undone: list[Edit] = field(default_factory=list)
    limit: int = 500

    def do(self, markup: Markup, edit: Edit) -> Markup:
        self.done.append(edit)
        del self.done[: -self.limit]
        self.undone.clear()
        return self._forward(markup, edit)

    def undo(self, markup: Markup) -> Markup:
        if not self.done:
            return markup
        edit = self.done.pop()
        self.undone.append(edit)
        if edit.markup_before is not None:
            return _keep_selection(edit.markup_before, markup)
        return _apply_patches(markup, edit.patches, use_after=False)

    def redo(self, markup: Markup) -> Markup:
        if not self.undone:
            return markup
        edit = self.undone.pop()
        self.done.append(edit)
        return self._forward(markup, edit)

    @staticmethod
    def _forward(markup: Markup, edit: Edit) -> Markup:
        if edit.markup_after is not None:
            return _keep_selection(edit.markup_after, markup)
        return _apply_patches(markup, edit.patches, use_after=True)

    @property
    def can_undo(self) -> bool:
        return bool(self.done)

    @property
    def can_redo(self) -> bool:
        return bool(self.undone)


def _keep_selection(stored: Markup, current: Markup) -> Markup:
    """A stored whole mark-up, keeping the frame the user is on."""
    return replace(stored, selected_frame=min(current.selected_frame, max(stored.frame_count - 1, 0)))
