"""One open mark-up: a thin controller over the project document.

The rows the editor shows are a view of the project's mark-up (one row per grabbed frame,
keyed in the document by source frame index). Every edit goes through
:class:`~tui_mocap.annotation.history.History` (so it can be undone), lands in the
document at once and reaches the disk from the project's background writer, with the undo
history, so undo survives reopening. Pictures come from a small cache, tracking from
:mod:`.tracking_plan`.

Errors the user can act on are raised as :class:`MarkupActionError` with a message to show.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..annotation.history import (
    Edit, History, accept_suggestions, apply_edit, array_edit, fill_tracked, move_point, set_typed_depth, set_visibility,
    skeleton_edit, toggle_depth_sign, toggle_keyframe,
)
from ..annotation.markup import Markup, PointSource, Visibility, empty_markup, suggestion_share, with_skeleton
from ..annotation.assist import track_previous
from ..annotation.sides import cycled_side, side_message
from ..annotation.skeleton_definition import JointSpec, SkeletonDefinition, placement_prompt
from ..annotation.skeleton_edits import append_joint, insert_joint, remove_joint, rename_joint, reparent_joint
from ..annotation.templates import load_template, save_user_template, template_names
from ..errors import MotionFileError
from ..formats import save
from ..playback import frame_label
from ..wording import suggestions_left_out
from ..reconstruction import ReconstructionError, reconstruct_markup
from ..reconstruction.resample import Resampled, at_source_rate
from ..project import HISTORY_FILE, PROJECT_FILE, Project, load_project, project_frame_time, read_history
from .images import FrameImages
from ..tracking.cuts import cuts_in
from .overlay import SkeletonOverlay
from .tracking_plan import TrackingPlan, TrackingResult, plan_tracking, run_tracking
from .viewport import Viewport

ROOT_NAME = "root"
GRAB_RADIUS_CELLS = 1.5  # a mouse press this close to a joint grabs it instead of placing
CUT_CONTEXT = 3  # frames each side that say whether stepping onto a frame crosses a cut


@dataclass(frozen=True)
class PendingSuggestion:
    """Points tracked onto an empty frame as the user stepped there. They are shown as
    suggestions and live in memory only: stepping never writes. Accepting them, or any
    edit of the frame, takes them into the document (one undo step with the edit)."""

    frame: int
    joints: int  # the skeleton's size when tracked: a skeleton edit makes them stale
    points: np.ndarray  # (joints, 2) NaN where the tracker lost the point
    confidence: np.ndarray  # (joints,)
    review: np.ndarray  # (joints,) below the tracker's confidence threshold
    carried: np.ndarray  # (joints,) the joint had a point on the previous frame

    @property
    def shown(self) -> np.ndarray:
        return np.isfinite(self.points).all(axis=-1)


class MarkupActionError(Exception):
    """An action the user asked for cannot be done; the message says why and what to do."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


def suggest_name(definition: SkeletonDefinition, parent: str | None) -> str:
    """A name for a new joint, unique in the skeleton; the user can rename it.

    >>> d = SkeletonDefinition((JointSpec("root"), JointSpec("joint_2", "root")))
    >>> suggest_name(d, "joint_2")
    'joint_3'
    """
    taken = set(definition.names)
    number = len(definition.joints) + 1
    while f"joint_{number}" in taken:
        number += 1
    return f"joint_{number}"


def valid_name(name: str) -> str:
    """Joint names become BVH names: no spaces (they are turned into underscores)."""
    cleaned = "_".join(name.split())
    if not cleaned:
        raise MarkupActionError("a joint needs a name")
    return cleaned


def _descendants(definition: SkeletonDefinition, index: int) -> set[int]:
    parents = definition.parents
    below = {index}
    for joint in range(len(parents)):  # parents come before children
        if parents[joint] in below:
            below.add(joint)
    return below


class MarkupSession:
    """The mark-up of one project and everything the editor does to it."""

    def __init__(self, project: Project, markup: Markup, history: History | None = None) -> None:
        self.project = project
        self.markup = markup
        self.history = history or History()
        self._indices = project.indices  # the source frame of each row
        state = project.editor
        self.building: bool = self._is_new() if state.building is None else state.building
        self.choosing_parent: bool = state.choosing_parent
        self.next_parent: str | None = state.next_parent if state.next_parent in markup.skeleton.names else None
        self.cursor: tuple[float, float] = self._start_cursor()
        self.images = FrameImages(self._frame_path)
        self._drag: tuple[int, int, np.ndarray, np.ndarray] | None = None  # frame, joint, start, now
        self._pending: PendingSuggestion | None = None
        self._dropped: dict[tuple[int, int], np.ndarray] = {}  # points made absent by v, for the next v
        self.written: Resampled | None = None  # the last BVH written: source frames, which were interpolated

    # ---- opening ------------------------------------------------------------------------

    @classmethod
    def open(cls, folder: str | Path, read_only: bool = False) -> MarkupSession:
        """The mark-up of the project in ``folder``, holding its lock unless read-only
        (:class:`~tui_mocap.project.ProjectLockedError` names who holds it)."""
        project = load_project(folder, read_only)
        if not read_only:
            project.hold_lock(f"tui-mocap markup {folder}")
        try:
            return cls.for_project(project)
        except MarkupActionError:
            project.close()
            raise

    @classmethod
    def for_project(cls, project: Project) -> MarkupSession:
        """The mark-up of the project's grabbed frames; saving goes to the background."""
        if not project.frames:
            raise MarkupActionError("the project has no frames yet: grab some in the capture screen first")
        markup = project.markup_view()
        history = None
        if markup is None:
            markup = empty_markup(SkeletonDefinition((JointSpec(ROOT_NAME),)), len(project.frames))
        else:
            history = read_history(project.folder / HISTORY_FILE, project.indices, project.markup_revision)
        project.start_autosave()
        return cls(project, markup, history)

    @property
    def read_only(self) -> bool:
        return self.project.read_only

    def _is_new(self) -> bool:
        return len(self.markup.skeleton.joints) == 1 and not self.markup.present.any()

    def _start_cursor(self) -> tuple[float, float]:
        point = self.markup.points[self.frame, self.joint] if self.markup.frame_count else np.array([np.nan, np.nan])
        if np.isfinite(point).all():
            return float(point[0]), float(point[1])
        return self.image_width / 2, self.image_height / 2

    # ---- what is shown -------------------------------------------------------------------

    @property
    def frame(self) -> int:
        return self.markup.selected_frame

    @property
    def joint(self) -> int:
        return self.markup.selected_joint

    @property
    def frame_count(self) -> int:
        return self.markup.frame_count

    @property
    def skeleton(self) -> SkeletonDefinition:
        return self.markup.skeleton

    @property
    def joint_name(self) -> str:
        return self.skeleton.names[self.joint]

    @property
    def image_width(self) -> int:
        return self.project.width

    @property
    def image_height(self) -> int:
        return self.project.height

    def frame_label(self) -> str:
        return frame_label(self.frame, self.frame_count)

    def image(self, frame: int | None = None) -> np.ndarray | None:
        """The frame's picture (BGR), or None when its file cannot be read."""
        return self.images(self.frame if frame is None else frame)

    def _frame_path(self, frame: int) -> Path:
        return self.project.folder / self.project.frames[frame].file

    @property
    def pending(self) -> PendingSuggestion | None:
        """Suggestions tracked onto this frame, not in the document yet (None: none)."""
        pending = self._pending
        if pending is None or pending.frame != self.frame or pending.joints != len(self.skeleton.joints):
            return None
        return pending

    def shown_points(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """This frame's points as drawn: ``(points (joints, 2) NaN where none, suggested
        (joints,), confidence (joints,))``, with the pending suggestions where the document
        has no point, and a dragged joint where the mouse is."""
        f, markup = self.frame, self.markup
        present = markup.present[f]
        points = np.where(present[:, None], markup.points[f], np.nan)
        suggested = markup.suggested[f].copy()
        confidence = markup.confidence[f].astype(np.float64)
        pending = self.pending
        if pending is not None:
            extra = pending.shown & ~present
            points[extra] = pending.points[extra]
            suggested |= extra
            confidence = np.where(extra, pending.confidence, confidence)
        if self._drag is not None and self._drag[0] == f:
            points[self._drag[1]] = self._drag[3]
            suggested[self._drag[1]] = False
        return points, suggested, confidence

    def overlay(self, with_cursor: bool = True) -> SkeletonOverlay:
        f = self.frame
        markup = self.markup
        points, suggested, _ = self.shown_points()
        shown = np.isfinite(points).all(axis=-1)
        carried = None
        if not shown.all():
            earlier = np.flatnonzero(markup.present[:f].any(axis=1))
            if earlier.size:
                carried = np.where(markup.present[earlier[-1]][:, None], markup.points[earlier[-1]], np.nan)
        occluded = (markup.visibility[f] == Visibility.OCCLUDED) & markup.present[f]
        return SkeletonOverlay(points, self.skeleton.parents, occluded, markup.review[f], self.joint,
                               self.cursor if with_cursor else None, carried, suggested)

    def prompt(self) -> str:
        """What the user is asked to do next."""
        if self.choosing_parent:
            return "pick the parent of the next joint"
        name = self.joint_name
        _, suggested, confidence = self.shown_points()
        if suggested[self.joint]:
            return (f"suggested: {name.replace('_', ' ')} (tracked, {confidence[self.joint]:.2f} sure): "
                    "A accepts this frame's suggestions; enter or a drag moves it")
        if not self.markup.present[self.frame, self.joint]:
            return placement_prompt(name)
        if self.building:
            return f"place: a new joint (parent {self._parent_for_new().replace('_', ' ')}); e: End Site here"
        if not self._placed_here()[self.joint]:
            return f"check: {name.replace('_', ' ')} (tracked; enter places it at the cursor)"
        missing = self._next_absent(self.joint)
        if missing is not None:
            return "next: " + placement_prompt(self.skeleton.names[missing])
        return f"move: {name.replace('_', ' ')}"

    def joint_states(self) -> list[str]:
        """Each joint's state on this frame for the skeleton tree: visible, occluded,
        absent, or suggested (by tracking, not accepted yet)."""
        f, markup = self.frame, self.markup
        _, suggested, _ = self.shown_points()
        return ["suggested" if suggested[j] else
                Visibility(int(v)).name.lower() if markup.present[f, j] or v == Visibility.ABSENT else "absent"
                for j, v in enumerate(markup.visibility[f].tolist())]

    def joint_details(self) -> dict[str, str]:
        """What the inspector shows for the selected joint on this frame."""
        f, j, markup = self.frame, self.joint, self.markup
        spec = self.skeleton.joints[j]
        points, suggested, confidence = self.shown_points()
        point = points[j]
        present = bool(np.isfinite(point).all())
        source = PointSource(int(markup.source[f, j]))
        sign = self._sign_set_by_user(j)
        state = Visibility(int(markup.visibility[f, j])).name.lower()
        by = {PointSource.NONE: "-", PointSource.USER: "you", PointSource.TRACKED: "tracker",
              PointSource.SUGGESTED: "tracker"}[source]
        if suggested[j]:
            state, by = f"suggested (tracked, {confidence[j]:.2f} sure)", "-"
        return {
            "joint": spec.name,
            "parent": spec.parent or "(root)",
            "x": f"{point[0]:.2f}" if present else "-",
            "y": f"{point[1]:.2f}" if present else "-",
            "state": state,
            "by": by,
            "confidence": f"{confidence[j]:.2f}" if present else "-",
            "review": "yes" if markup.review[f, j] else "no",
            "depth": {0: "auto", 1: "towards camera", -1: "away"}[sign] if spec.parent else "-",
            "typed_depth": f"{markup.typed_depth[f, j]:g}" if spec.parent and np.isfinite(markup.typed_depth[f, j]) else "-",
            "length": "-" if spec.length is None else f"{spec.length:g}",
        }

    # ---- selection and the cursor (not edits: no undo, saved lazily) ------------------------

    def select_frame(self, frame: int) -> None:
        self.markup.selected_frame = min(max(int(frame), 0), self.frame_count - 1)
        if self._pending is not None and self._pending.frame != self.frame:
            self._pending = None  # never written: leaving the frame lets the suggestions go
        self._cursor_to_joint()

    def select_joint(self, joint: int) -> None:
        self.markup.selected_joint = min(max(int(joint), 0), len(self.skeleton.joints) - 1)
        self._cursor_to_joint()

    def select_joint_named(self, name: str) -> None:
        self.select_joint(self.skeleton.index(name))

    def _cursor_to_joint(self) -> None:
        point = self.shown_points()[0][self.joint]
        if np.isfinite(point).all():
            self.cursor = (float(point[0]), float(point[1]))

    def move_cursor(self, view: Viewport, dx_pixels: int, dy_pixels: int) -> None:
        """Move by displayed pixels (the zoom decides how far that is in the source)."""
        step = view.source_per_pixel
        x, y = self.cursor
        self.cursor = (min(max(x + dx_pixels * step, 0.0), float(self.image_width)),
                       min(max(y + dy_pixels * step, 0.0), float(self.image_height)))

    def joint_near(self, view: Viewport, x: float, y: float) -> int | None:
        """The joint drawn within grabbing distance of source point (x, y), if any."""
        points = self.shown_points()[0]
        present = np.isfinite(points).all(axis=-1)
        if not present.any():
            return None
        distance = np.hypot(points[:, 0] - x, points[:, 1] - y) * view.scale / 2  # in cells (2 pixels each)
        distance[~present] = np.inf
        nearest = int(np.argmin(distance))
        return nearest if distance[nearest] <= GRAB_RADIUS_CELLS else None

    # ---- placing ---------------------------------------------------------------------------

    def place(self, x: float | None = None, y: float | None = None) -> str:
        """Place at (x, y) (default: the cursor): the selected joint when it has no point on
        this frame or when not building, otherwise a new joint. Returns what was done."""
        x, y = self.cursor if x is None or y is None else (x, y)
        self.cursor = (float(x), float(y))
        if self.building and self.markup.present[self.frame, self.joint]:
            return self.add_joint(x, y)
        was_absent = not self._placed_here()[self.joint]
        name = self.joint_name
        frame, joint = self.frame, self.joint
        self._edit(lambda markup: move_point(markup, frame, joint, (float(x), float(y))))
        if was_absent and not self.building:
            following = self._next_absent(self.joint)
            if following is not None:
                self.select_joint(following)
        return f"placed {name.replace('_', ' ')}"

    def _parent_for_new(self) -> str:
        if self.next_parent is not None:
            return self.next_parent
        return self.joint_name

    def add_joint(self, x: float, y: float, name: str | None = None) -> str:
        """The seed's rule: the new joint's parent is the previous joint (the one just
        placed), or after an End Site the parent the user picked."""
        if self.choosing_parent:
            raise MarkupActionError("after an End Site, pick the parent of the next joint first")
        parent = self._parent_for_new()
        definition = self.skeleton
        name = valid_name(name) if name else suggest_name(definition, parent)
        if name in definition.names:
            raise MarkupActionError(f"there is already a joint called {name!r}")
        grown = append_joint(definition, name, parent)
        after = with_skeleton(self.markup, grown)
        joint = grown.index(name)
        placed = move_point(after, self.frame, joint, (float(x), float(y)))
        for patch in placed.patches:
            getattr(after, patch.field)[patch.index] = patch.after
        after.selected_joint = joint
        self.next_parent = None
        self._pending = None  # tracked for the old skeleton
        self._do(Edit(f"add {name.replace('_', ' ')}", markup_before=self.markup, markup_after=after))
        self.markup.selected_joint = joint
        return f"added {name} (parent {parent})"

    def end_site(self) -> list[str]:
        """The previous joint ends its chain (an End Site has no children): the next
        joint's parent will be picked from the returned list, the root first."""
        if not self.building:
            raise MarkupActionError("End Sites belong to building the skeleton: press b to build")
        ended = self.joint_name
        if len(self.skeleton.joints) < 2:
            raise MarkupActionError("the root cannot be an End Site: add a joint first")
        self.choosing_parent = True
        self._save()
        return [name for name in self.skeleton.names if name != ended]

    def choose_parent(self, name: str) -> None:
        if name not in self.skeleton.names:
            raise MarkupActionError(f"no joint called {name!r}")
        self.next_parent = name
        self.choosing_parent = False
        self._save()

    def cancel_parent_choice(self) -> None:
        self.choosing_parent = False
        self._save()

    def toggle_building(self) -> bool:
        self.building = not self.building
        self.choosing_parent = False
        self.next_parent = None
        self._save()
        return self.building

    def _next_absent(self, after: int) -> int | None:
        """The first joint after ``after`` (in placing order, wrapping) that the user has not
        placed on this frame: tracked or suggested points still want the user's eye."""
        present = self._placed_here()
        count = len(present)
        for step in range(1, count):
            joint = (after + step) % count
            if not present[joint]:
                return joint
        return None

    def _placed_here(self) -> np.ndarray:
        """(joints,) the user placed (or moved) the joint on this frame."""
        f = self.frame
        return self.markup.present[f] & (self.markup.source[f] == PointSource.USER)

    # ---- dragging: one undo step for the whole drag ---------------------------------------

    def drag_start(self, joint: int) -> None:
        """Grab a drawn joint (placed, tracked or suggested); the document changes only
        when it is let go somewhere else."""
        self.select_joint(joint)
        start = self.shown_points()[0][joint].copy()
        self._drag = (self.frame, joint, start, start.copy())

    def drag_to(self, x: float, y: float) -> None:
        if self._drag is None:
            return
        frame, joint, start, _ = self._drag
        self._drag = (frame, joint, start, np.array([x, y], np.float64))
        self.cursor = (float(x), float(y))

    def drag_end(self) -> str | None:
        """A moved point becomes the user's (a suggestion so moved is accepted)."""
        if self._drag is None:
            return None
        frame, joint, start, end = self._drag
        self._drag = None
        if np.allclose(start, end, equal_nan=True):
            return None
        self._edit(lambda markup: move_point(markup, frame, joint, (float(end[0]), float(end[1]))))
        return f"moved {self.skeleton.names[joint].replace('_', ' ')}"

    # ---- per-point and per-frame edits -------------------------------------------------------

    def cycle_visibility(self) -> str:
        """visible -> occluded -> absent -> visible. Absent drops the point; the next press
        puts it back where it was (or, with nothing to go back to, at the cursor). A
        suggestion keeps being one: only accepting or moving it makes it count."""
        f, j = self.frame, self.joint
        said: list[str] = []

        def cycle(markup: Markup) -> Edit:
            current = Visibility(int(markup.visibility[f, j])) if markup.present[f, j] else Visibility.ABSENT
            following = {Visibility.VISIBLE: Visibility.OCCLUDED, Visibility.OCCLUDED: Visibility.ABSENT,
                         Visibility.ABSENT: Visibility.VISIBLE}[current]
            if following == Visibility.ABSENT:
                self._dropped[(f, j)] = markup.points[f, j].copy()
            if following == Visibility.VISIBLE:
                dropped = self._dropped.pop((f, j), None)
                x, y = self.cursor if dropped is None else (float(dropped[0]), float(dropped[1]))
                self.cursor = (x, y)
                said.append(f"{self.joint_name}: visible" + (" at the cursor" if dropped is None else ""))
                return move_point(markup, f, j, (x, y), Visibility.VISIBLE)
            said.append(f"{self.joint_name}: {following.name.lower()}")
            return set_visibility(markup, f, j, following)

        self._edit(cycle)
        return said[-1]

    def toggle_keyframe(self) -> bool:
        frame = self.frame
        self._edit(lambda markup: toggle_keyframe(markup, frame))
        return bool(self.markup.keyframes[self.frame])

    def current_depth_sign(self, joint: int) -> int:
        """The sign the reconstruction uses for the bone into ``joint`` on this frame (the
        live 3D check's, when it has one: no whole-clip solve on every key)."""
        if self.depth_sign_hint is not None:
            hinted = self.depth_sign_hint(self.frame, joint)
            if hinted:
                return hinted
        try:
            return int(reconstruct_markup(self.markup, self.frame_time).signs[self.frame, joint]) or 1
        except (ReconstructionError, ValueError):
            return self._sign_set_by_user(joint) or 1

    def _sign_set_by_user(self, joint: int) -> int:
        """The sign the user last set for this bone at or before this frame (0: none);
        a sign holds until the user sets it again."""
        chosen = self.markup.depth_signs[: self.frame + 1, joint]
        chosen = chosen[chosen != 0]
        return int(chosen[-1]) if chosen.size else 0

    depth_sign_hint = None  # (frame, joint) -> the sign shown now, 0 if unknown; set by the 3D check

    def reconstruction_settings(self):
        from ..reconstruction.settings import markup_settings

        return markup_settings(self.markup)

    def set_reconstruction_settings(self, settings) -> str:
        """Keep ``settings`` (ReconstructionSettings) with the project."""
        from ..reconstruction.settings import store_markup_settings

        store_markup_settings(self.markup, settings)
        self._save(markup_changed=True)  # the document takes its settings with the mark-up
        return "reconstruction settings saved: " + (settings.camera if settings.fov_degrees is None else
                                                     f"pinhole camera, {settings.fov_degrees:g} degree field of view")

    def toggle_depth_sign(self) -> str:
        spec = self.skeleton.joints[self.joint]
        if spec.parent is None:
            raise MarkupActionError("the root has no bone: select a joint with a parent to flip its depth")
        current = self.current_depth_sign(self.joint)
        frame, joint = self.frame, self.joint
        self._edit(lambda markup: toggle_depth_sign(markup, frame, joint, current))
        towards = self.markup.depth_signs[self.frame, self.joint] > 0
        return f"bone {spec.parent} -> {spec.name}: {'towards' if towards else 'away from'} the camera from {self.frame_label()}"

    def typed_depth(self) -> float | None:
        """The depth the user typed for the selected bone on this frame, if any."""
        value = float(self.markup.typed_depth[self.frame, self.joint])
        return value if np.isfinite(value) else None

    def set_typed_depth(self, text: str) -> str:
        """Type the selected bone's depth on this frame: the child's depth minus its parent's,
        in the skeleton's length units, positive towards the camera; empty text clears it."""
        spec = self.skeleton.joints[self.joint]
        if spec.parent is None:
            raise MarkupActionError("the root has no bone: select a joint with a parent to type its depth")
        text = text.strip()
        depth: float | None
        if text in ("", "auto"):
            depth = None
        else:
            try:
                depth = float(text)
            except ValueError:
                raise MarkupActionError(f"a depth is a number (or empty to clear), not {text!r}") from None
            if not np.isfinite(depth):
                raise MarkupActionError(f"a depth must be finite, not {text!r}")
        frame, joint = self.frame, self.joint
        self._edit(lambda markup: set_typed_depth(markup, frame, joint, depth))
        bone = f"bone {spec.parent} -> {spec.name}"
        if depth is None:
            return f"{bone}: depth from the reconstruction again on {self.frame_label()}"
        return f"{bone}: depth {depth:g} on {self.frame_label()}"

    # ---- skeleton edits ------------------------------------------------------------------------

    def _skeleton_change(self, label: str, definition_change, came_from: dict[str, str] | None = None) -> None:
        try:
            definition = definition_change(self.skeleton)
        except (ValueError, KeyError) as error:
            raise MarkupActionError(str(error).strip("'\"")) from None
        self._pending = None  # tracked for the old skeleton
        self._do(skeleton_edit(self.markup, label, definition, came_from))
        self._dropped.clear()  # keyed by joint number, which a skeleton edit may change

    def rename(self, new_name: str) -> str:
        old = self.joint_name
        new = valid_name(new_name)
        if new == old:
            return f"{old} keeps its name"
        if new in self.skeleton.names:
            raise MarkupActionError(f"there is already a joint called {new!r}")
        self._skeleton_change(f"rename {old} to {new}", lambda d: rename_joint(d, old, new), {new: old})
        self.select_joint_named(new)
        if self.next_parent == old:
            self.next_parent = new
        return f"renamed {old} to {new}"

    def parent_choices(self) -> list[str]:
        """Joints that can become the selected joint's parent (not itself nor below it)."""
        below = _descendants(self.skeleton, self.joint)
        return [name for index, name in enumerate(self.skeleton.names) if index not in below]

    def reparent(self, parent: str) -> str:
        name = self.joint_name
        if self.skeleton.joints[self.joint].parent is None:
            raise MarkupActionError("the root has no parent; reparent its children instead")
        self._skeleton_change(f"reparent {name} to {parent}", lambda d: reparent_joint(d, name, parent))
        self.select_joint_named(name)
        return f"{name} now hangs from {parent}"

    def delete_joint(self) -> str:
        name = self.joint_name
        if len(self.skeleton.joints) == 1:
            raise MarkupActionError("the skeleton needs at least one joint")
        parent = self.skeleton.joints[self.joint].parent
        self._skeleton_change(f"delete {name}", lambda d: remove_joint(d, name))
        self.select_joint_named(parent if parent in self.skeleton.names else self.skeleton.names[0])
        if self.next_parent == name:
            self.next_parent = None
        return f"deleted {name}; its children now hang from its parent"

    def cycle_side(self) -> str:
        """The side key: the selected joint's written side goes none, left, right (an
        undoable skeleton edit; :func:`~..annotation.sides.cycled_side`)."""
        name = self.joint_name
        self._skeleton_change(f"side of {name}", lambda d: cycled_side(d, name))
        return side_message(self.skeleton, name)

    def insert_joint(self, name: str | None = None) -> str:
        """A new joint between the selected joint and its parent; it is selected, to be placed."""
        child = self.joint_name
        if self.skeleton.joints[self.joint].parent is None:
            raise MarkupActionError("nothing can be inserted above the root: select a joint with a parent")
        name = valid_name(name) if name else suggest_name(self.skeleton, child)
        if name in self.skeleton.names:
            raise MarkupActionError(f"there is already a joint called {name!r}")
        self._skeleton_change(f"insert {name} above {child}", lambda d: insert_joint(d, name, child))
        self.select_joint_named(name)
        return f"inserted {name} above {child}: place it"

    # ---- templates -----------------------------------------------------------------------------

    def template_choices(self) -> list[str]:
        """Built-in templates, then the user's saved skeletons."""
        return template_names()

    def load_template(self, name: str) -> SkeletonDefinition:
        try:
            return load_template(name)
        except KeyError as error:
            raise MarkupActionError(str(error).strip("'\"")) from None
        except MotionFileError as error:
            raise MarkupActionError(str(error)) from None

    def apply_template(self, name: str) -> str:
        """Replace the skeleton with a template; joints of the same name keep their points.
        Placement then follows the template's order ("place: left fore knee")."""
        template = self.load_template(name)
        self._skeleton_change(f"use template {name}", lambda d: template)
        self.building = False
        self.choosing_parent = False
        self.next_parent = None
        first = self._next_absent(len(template.joints) - 1)
        self.select_joint(first if first is not None else 0)
        self._save()
        return f"template {name}: {len(template.joints)} joints; " + self.prompt()

    def save_template(self, name: str) -> Path:
        try:
            return save_user_template(self.skeleton, valid_name(name))
        except ValueError as error:
            raise MarkupActionError(str(error)) from None
        except OSError as error:
            raise MarkupActionError(f"cannot save the template: {error.strerror or error}") from None

    # ---- undo ----------------------------------------------------------------------------------

    def undo(self) -> str:
        if not self.history.can_undo:
            raise MarkupActionError("nothing to undo")
        edit = self.history.done[-1]
        self._refuse_if_read_only()
        self._pending = None
        self.markup = self.history.undo(self.markup)
        self._after_change(edit.came_from(forward=False))
        return f"undid: {edit.label}"

    def redo(self) -> str:
        if not self.history.can_redo:
            raise MarkupActionError("nothing to redo")
        edit = self.history.undone[-1]
        self._refuse_if_read_only()
        self._pending = None
        self.markup = self.history.redo(self.markup)
        self._after_change(edit.came_from())
        return f"redid: {edit.label}"

    def _refuse_if_read_only(self) -> None:
        if self.project.read_only:
            raise MarkupActionError("this project is open read-only (another session holds it): nothing can change")

    def _do(self, edit: Edit) -> None:
        self._refuse_if_read_only()
        self.markup = self.history.do(self.markup, edit)
        self._after_change(edit.came_from())

    def _pending_edit(self) -> Edit | None:
        """The pending suggestions as an edit of the document: the sure ones tracked, the
        unsure ones suggestions, lost ones flagged for review."""
        pending = self.pending
        if pending is None:
            return None
        f = pending.frame
        edit = fill_tracked(self.markup, slice(f, f + 1), pending.points[None], pending.confidence[None].astype(np.float32),
                            pending.review[None])
        carried = np.zeros(self.markup.present.shape, bool)
        carried[f] = pending.carried
        return replace(_flags_only_for(edit, carried), label=f"track frame {f + 1}")

    def _edit(self, make: Callable[[Markup], Edit]) -> None:
        """An edit of this frame: made on the frame as the user sees it, so pending
        suggestions go into the document with it, as one undo step."""
        self._refuse_if_read_only()
        taken = self._pending_edit()
        if taken is None:
            self._do(make(self.markup))
            return
        apply_edit(self.markup, taken)
        try:
            edit = make(self.markup)
        finally:
            apply_edit(self.markup, taken, forward=False)
        self._pending = None
        self._do(replace(edit, patches=taken.patches + edit.patches))

    def accept_suggestions(self) -> int:
        """Accept this frame's tracking suggestions (pending or in the document): they
        count for the reconstruction from now on. Returns how many were accepted."""
        _, suggested, _ = self.shown_points()
        count = int(suggested.sum())
        if count == 0:
            raise MarkupActionError("no tracking suggestions on this frame to accept")
        frame = self.frame
        self._edit(lambda markup: accept_suggestions(markup, frame))
        return count

    def suggestion_share(self) -> float:
        """The share of the mark-up's points that are suggestions not yet accepted."""
        return suggestion_share(self.markup)

    def _after_change(self, came_from: dict[str, str] | None = None) -> None:
        self.markup.selected_joint = min(self.markup.selected_joint, len(self.skeleton.joints) - 1)
        if self.next_parent not in self.skeleton.names:
            self.next_parent = None
        self._save(markup_changed=True, came_from=came_from)

    # ---- saving ---------------------------------------------------------------------------------

    def _save(self, markup_changed: bool = False, came_from: dict[str, str] | None = None) -> None:
        """Into the document at once; to disk from the project's writer a moment later."""
        if self.project.read_only:
            return
        if self.project.indices != self._indices:
            raise MarkupActionError("the project's frames changed under this mark-up: go back and open it again")
        editor = self.project.editor
        editor.building, editor.choosing_parent, editor.next_parent = self.building, self.choosing_parent, self.next_parent
        if markup_changed:
            self.project.store_markup(self.markup, came_from)
            self.project.store_history(self.history, self._indices)
        else:
            self.project.select(self.markup)
        self.project.touch()
        problem = self.project.save_problem()
        if problem is not None:
            raise MarkupActionError(f"could not save {self.project.folder}: {problem.strerror or problem}; "
                                    "your edits are kept in memory and saved again as soon as it works")

    def save_selection(self) -> None:
        """Selecting frames and joints is not an edit, but reopening should come back to it."""
        self._save()

    def flush(self) -> None:
        """Leaving the screen: everything on disk before anything else happens."""
        if self.project.read_only:
            return
        try:
            self._save()
            self.project.flush()
        except OSError as error:
            raise MarkupActionError(f"could not save {self.project.folder}: {error.strerror or error}") from None

    # ---- tracking --------------------------------------------------------------------------------

    def plan_tracking(self) -> TrackingPlan:
        plan = plan_tracking(self.markup)
        if not plan.spans:
            raise MarkupActionError("nothing to track from: place joints on a frame first (other frames are then filled)")
        return plan

    def _read_frame(self, frame: int) -> np.ndarray:
        """A frame for the tracker; read afresh (no shared cache) so it is safe in a thread."""
        image = self.images.read_fresh(frame)
        if image is None:
            raise MarkupActionError(f"cannot read {self.project.frames[frame].file}: the tracker needs every frame's image")
        return image

    def compute_tracking(self, plan: TrackingPlan) -> TrackingResult:
        """The slow part of tracking; it only reads, so it may run off the UI thread."""
        return run_tracking(plan, self._read_frame)

    def apply_tracking(self, result: TrackingResult) -> str:
        """Store tracked points (one undo step); the user's own points are never replaced."""
        if result.points.shape[:2] != self.markup.points.shape[:2]:
            raise MarkupActionError("the skeleton or the frames changed while tracking ran: track again")
        self._pending = None  # tracking fills this frame too
        edit = fill_tracked(self.markup, slice(None), result.points, result.confidence.astype(np.float32), result.review)
        reached = plan_tracking(self.markup).points_from if result.tracked_into is None else result.tracked_into
        self._do(_flags_only_for(edit, reached))
        tracked = int(np.isfinite(result.points).all(axis=-1).sum())
        flagged = np.flatnonzero(result.review.any(axis=1))
        note = f"; {flagged.size} frames to review (low confidence), first {frame_label(int(flagged[0]), self.frame_count)}" \
            if flagged.size else ""
        return f"tracked {tracked} points{note}"

    def suggest_from_previous(self) -> str | None:
        """Entering an empty frame right after a marked one: the skeleton is tracked one
        step from the previous frame and shown as suggestions. Nothing is written (stepping
        never writes) until the user accepts them or edits the frame."""
        f = self.frame
        if f == 0 or self.markup.present[f].any() or not self.markup.present[f - 1].any() or self.pending is not None:
            return None
        around = range(max(0, f - CUT_CONTEXT), min(self.frame_count, f + CUT_CONTEXT + 1))
        cut = next((cut for cut in cuts_in(self._read_frame, around) if cut.frame == f), None)
        if cut is not None:  # tracked across a cut, the skeleton would land on garbage
            return f"not carried over from the previous frame: {cut.reason}; place the joints here"
        track = track_previous(self.markup, self._read_frame, f)
        self._pending = PendingSuggestion(f, len(self.skeleton.joints), track.points[1].copy(), track.confidence[1].copy(),
                                          track.review[1].copy(), self.markup.present[f - 1].copy())
        self._cursor_to_joint()
        return None

    # ---- output ---------------------------------------------------------------------------------

    @property
    def frame_time(self) -> float:
        """Seconds between grabbed frames (they may be every k-th frame of the source)."""
        return project_frame_time(self.project)

    def default_bvh_path(self) -> Path:
        folder = self.project.folder
        stem = folder.name[: -len(".mocap")] if folder.name.endswith(".mocap") else folder.name
        return folder / f"{stem or 'motion'}.bvh"

    def camera_motion_needed(self) -> bool:
        """Whether writing the BVH must first follow the camera through the source (slow)."""
        from ..stabilize.project_link import camera_motion_pending

        return camera_motion_pending(self.project, self._marked_points())

    def _marked_points(self) -> np.ndarray:
        return self.markup.present_points

    def camera_setting(self) -> str:
        from ..stabilize.project_link import stabilize_choice

        return {None: "automatic", True: "on", False: "off"}[stabilize_choice(self.project)]

    def cycle_camera_setting(self) -> str:
        """Taking the camera's motion out before reconstruction: automatic, on, off, in turn."""
        from ..stabilize.project_link import set_stabilize_choice, stabilize_choice

        following = {None: True, True: False, False: None}[stabilize_choice(self.project)]
        set_stabilize_choice(self.project, following)
        self._save()
        explained = {"automatic": "when the source is a video whose background can be followed",
                     "on": "the BVH is refused if the background cannot be followed",
                     "off": "the points are used as filmed"}
        setting = self.camera_setting()
        return f"camera motion taken out before reconstruction: {setting} ({explained[setting]})"

    def write_bvh(self, path: str | Path | None = None, progress=None) -> tuple[Path, list[str]]:
        """Reconstruct the 3D motion and write it; returns the file and the warnings. The
        camera's motion is taken out first as the project's setting says (``progress``
        reports following the camera through the source when it is not cached)."""
        from ..stabilize.camera_motion import CameraMotionError
        from ..stabilize.project_link import stabilized_points

        path = Path(path) if path is not None else self.default_bvh_path()
        if len(self.skeleton.joints) < 2:
            raise MarkupActionError("a BVH needs a skeleton of at least two joints: add joints first")
        try:
            steady = stabilized_points(self.project, self._marked_points(), progress=progress)
        except CameraMotionError as error:
            raise MarkupActionError(f"cannot take the camera's motion out: {error.message} "
                                    "(C sets it to automatic or off)") from None
        try:
            result = reconstruct_markup(self.markup, self.frame_time, steady.points if steady.applied else None)
        except ReconstructionError as error:
            raise MarkupActionError(f"cannot reconstruct yet: {error}") from None
        result.warnings[:0] = steady.notes
        left_out = suggestions_left_out(suggestion_share(self.markup))
        if left_out is not None:
            result.warnings.insert(0, left_out)
        # Irregular grabs are written at the source's rate, the frames between interpolated.
        timed = at_source_rate(result.motion, self.project.indices, self.project.source.fps)
        try:
            save(timed.motion, path)
        except OSError as error:
            raise MarkupActionError(f"cannot write {path}: {error.strerror or error}") from None
        self.written = timed
        self._flag_for_review(result.near_plane | result.clamped)
        return path, timed.notes + list(result.warnings)

    def _flag_for_review(self, doubtful: np.ndarray) -> None:
        """Bones near the image plane (the depth sign is a guess there) and bones drawn
        longer than they are go on the timeline as frames to review (one undo step)."""
        doubtful = doubtful & self.markup.present & ~self.markup.review
        if doubtful.any():
            self._do(array_edit(self.markup, "flag doubtful depths for review",
                                {"review": ((slice(None), slice(None)), self.markup.review | doubtful)}))


def _flags_only_for(edit: Edit, tracked_from: np.ndarray) -> Edit:
    """The tracking edit flagging lost points for review only where there was something to
    track (``tracked_from (frames, joints)``): a joint never placed is not "lost"."""
    patches = []
    for patch in edit.patches:
        if patch.field == "review":
            after = np.array(patch.after, copy=True)
            keep = ~np.broadcast_to(tracked_from[patch.index], after.shape)
            after[keep] = np.asarray(patch.before)[keep]
            patch = replace(patch, after=after)
        patches.append(patch)
    return replace(edit, patches=tuple(patches))
