"""One open mark-up: a project folder, its mark-up, the edit history and the editor's state.

Every edit goes through :class:`~tui_mocap.annotation.history.History` (so it can be
undone) and is saved at once into ``project.json["markup"]`` (atomically, by the project).
The editor's own state that a user expects back after reopening (the selected frame and
joint, where a skeleton being built continues) is stored in the same object.

Errors the user can act on are raised as :class:`MarkupActionError` with a message to show.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

from ..annotation.history import (
    ARRAY_FIELDS, Edit, History, array_edit, fill_tracked, move_point, set_typed_depth, set_visibility, skeleton_edit, toggle_depth_sign,
    toggle_keyframe,
)
from ..annotation.project import MARKUP_KEY, grabbed_frame_time
from ..annotation.markup import Markup, PointSource, Visibility, empty_markup, markup_from_dict, markup_to_dict, with_skeleton
from ..annotation.assist import track_from_previous
from ..annotation.skeleton_definition import JointSpec, SkeletonDefinition, placement_prompt
from ..annotation.skeleton_edits import append_joint, insert_joint, remove_joint, rename_joint, reparent_joint
from ..annotation.templates import load_template, save_user_template, template_names
from ..errors import MotionFileError
from ..formats import save
from ..playback import frame_label
from ..reconstruction import ReconstructionError, reconstruct_markup
from ..project import PROJECT_FILE, Project, load_project
from .overlay import SkeletonOverlay
from .tracking_plan import TrackingPlan, TrackingResult, plan_tracking, run_tracking
from .viewport import Viewport

EDITOR_KEY = "editor"  # inside the mark-up: how to continue building, which source frames the rows are
ROOT_NAME = "root"
IMAGE_CACHE_SIZE = 8
GRAB_RADIUS_CELLS = 1.5  # a mouse press this close to a joint grabs it instead of placing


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

    def __init__(self, project: Project, markup: Markup) -> None:
        self.project = project
        self.markup = markup
        self.history = History()
        state = markup.extra.get(EDITOR_KEY, {}) if isinstance(markup.extra.get(EDITOR_KEY), dict) else {}
        self.building: bool = bool(state.get("building", self._is_new()))
        self.choosing_parent: bool = bool(state.get("choosing_parent", False))
        self.next_parent: str | None = state.get("next_parent") if state.get("next_parent") in markup.skeleton.names else None
        self.cursor: tuple[float, float] = self._start_cursor()
        self._images: OrderedDict[int, np.ndarray | None] = OrderedDict()
        self._drag: tuple[int, int, np.ndarray] | None = None

    # ---- opening ------------------------------------------------------------------------

    @classmethod
    def open(cls, folder: str | Path) -> MarkupSession:
        return cls.for_project(load_project(folder))

    @classmethod
    def for_project(cls, project: Project) -> MarkupSession:
        if not project.frames:
            raise MarkupActionError("the project has no frames yet: grab some in the capture screen first")
        stored = project.extra.get(MARKUP_KEY)
        if stored is None:
            markup = empty_markup(SkeletonDefinition((JointSpec(ROOT_NAME),)), len(project.frames))
        else:
            markup = _aligned_to_frames(markup_from_dict(stored, project.folder / PROJECT_FILE), project.indices)
        return cls(project, markup)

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
        return self.project.source.width

    @property
    def image_height(self) -> int:
        return self.project.source.height

    def frame_label(self) -> str:
        return frame_label(self.frame, self.frame_count)

    def image(self, frame: int | None = None) -> np.ndarray | None:
        """The frame's picture (BGR), or None when its file cannot be read."""
        frame = self.frame if frame is None else frame
        if frame in self._images:
            self._images.move_to_end(frame)
            return self._images[frame]
        image = cv2.imread(str(self._frame_path(frame)), cv2.IMREAD_COLOR)
        self._images[frame] = image
        while len(self._images) > IMAGE_CACHE_SIZE:
            self._images.popitem(last=False)
        return image

    def _frame_path(self, frame: int) -> Path:
        return self.project.folder / self.project.frames[frame].file

    def overlay(self, with_cursor: bool = True) -> SkeletonOverlay:
        f = self.frame
        markup = self.markup
        present = markup.present[f]
        points = np.where(present[:, None], markup.points[f], np.nan)
        carried = None
        if not present.all():
            earlier = np.flatnonzero(markup.present[:f].any(axis=1))
            if earlier.size:
                carried = np.where(markup.present[earlier[-1]][:, None], markup.points[earlier[-1]], np.nan)
        return SkeletonOverlay(points, self.skeleton.parents, markup.visibility[f] == Visibility.OCCLUDED,
                               markup.review[f], self.joint, self.cursor if with_cursor else None, carried)

    def prompt(self) -> str:
        """What the user is asked to do next."""
        if self.choosing_parent:
            return "pick the parent of the next joint"
        name = self.joint_name
        if not self.markup.present[self.frame, self.joint]:
            return placement_prompt(name)
        if self.building:
            return f"place: a new joint (parent {self._parent_for_new().replace('_', ' ')}); e: End Site here"
        missing = self._next_absent(self.joint)
        if missing is not None:
            return "next: " + placement_prompt(self.skeleton.names[missing])
        return f"move: {name.replace('_', ' ')}"

    def joint_states(self) -> list[str]:
        """Each joint's state on this frame for the skeleton tree: visible, occluded or absent."""
        f, markup = self.frame, self.markup
        return [Visibility(int(v)).name.lower() if markup.present[f, j] or v == Visibility.ABSENT else "absent"
                for j, v in enumerate(markup.visibility[f].tolist())]

    def joint_details(self) -> dict[str, str]:
        """What the inspector shows for the selected joint on this frame."""
        f, j, markup = self.frame, self.joint, self.markup
        spec = self.skeleton.joints[j]
        point = markup.points[f, j]
        present = bool(markup.present[f, j])
        source = PointSource(int(markup.source[f, j]))
        sign = self._sign_set_by_user(j)
        return {
            "joint": spec.name,
            "parent": spec.parent or "(root)",
            "x": f"{point[0]:.2f}" if present else "-",
            "y": f"{point[1]:.2f}" if present else "-",
            "state": Visibility(int(markup.visibility[f, j])).name.lower(),
            "by": {PointSource.NONE: "-", PointSource.USER: "you", PointSource.TRACKED: "tracker"}[source],
            "confidence": f"{markup.confidence[f, j]:.2f}" if present else "-",
            "review": "yes" if markup.review[f, j] else "no",
            "depth": {0: "auto", 1: "towards camera", -1: "away"}[sign] if spec.parent else "-",
            "length": "-" if spec.length is None else f"{spec.length:g}",
        }

    # ---- selection and the cursor (not edits: no undo, saved lazily) ------------------------

    def select_frame(self, frame: int) -> None:
        self.markup.selected_frame = min(max(int(frame), 0), self.frame_count - 1)
        self._cursor_to_joint()

    def select_joint(self, joint: int) -> None:
        self.markup.selected_joint = min(max(int(joint), 0), len(self.skeleton.joints) - 1)
        self._cursor_to_joint()

    def select_joint_named(self, name: str) -> None:
        self.select_joint(self.skeleton.index(name))

    def _cursor_to_joint(self) -> None:
        point = self.markup.points[self.frame, self.joint]
        if self.markup.present[self.frame, self.joint]:
            self.cursor = (float(point[0]), float(point[1]))

    def move_cursor(self, view: Viewport, dx_pixels: int, dy_pixels: int) -> None:
        """Move by displayed pixels (the zoom decides how far that is in the source)."""
        step = view.source_per_pixel
        x, y = self.cursor
        self.cursor = (min(max(x + dx_pixels * step, 0.0), float(self.image_width)),
                       min(max(y + dy_pixels * step, 0.0), float(self.image_height)))

    def joint_near(self, view: Viewport, x: float, y: float) -> int | None:
        """The joint drawn within grabbing distance of source point (x, y), if any."""
        present = self.markup.present[self.frame]
        if not present.any():
            return None
        points = self.markup.points[self.frame]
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
        was_absent = not self.markup.present[self.frame, self.joint]
        name = self.joint_name
        self._do(move_point(self.markup, self.frame, self.joint, (float(x), float(y))))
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
        """The first joint after ``after`` (in placing order, wrapping) with no point on this frame."""
        present = self.markup.present[self.frame]
        count = len(present)
        for step in range(1, count):
            joint = (after + step) % count
            if not present[joint]:
                return joint
        return None

    # ---- dragging: one undo step for the whole drag ---------------------------------------

    def drag_start(self, joint: int) -> None:
        self.select_joint(joint)
        self._drag = (self.frame, joint, self.markup.points[self.frame, joint].copy())

    def drag_to(self, x: float, y: float) -> None:
        if self._drag is None:
            return
        frame, joint, _ = self._drag
        self.markup.points[frame, joint] = (x, y)
        self.cursor = (float(x), float(y))

    def drag_end(self) -> str | None:
        if self._drag is None:
            return None
        frame, joint, start = self._drag
        self._drag = None
        end = self.markup.points[frame, joint].copy()
        self.markup.points[frame, joint] = start
        if np.allclose(start, end, equal_nan=True):
            return None
        self._do(move_point(self.markup, frame, joint, (float(end[0]), float(end[1]))))
        return f"moved {self.skeleton.names[joint].replace('_', ' ')}"

    # ---- per-point and per-frame edits -------------------------------------------------------

    def cycle_visibility(self) -> str:
        """visible -> occluded -> absent -> visible (absent drops the point; undo brings it back)."""
        f, j = self.frame, self.joint
        current = Visibility(int(self.markup.visibility[f, j]))
        following = {Visibility.VISIBLE: Visibility.OCCLUDED, Visibility.OCCLUDED: Visibility.ABSENT,
                     Visibility.ABSENT: Visibility.VISIBLE}[current]
        if following == Visibility.VISIBLE and not np.isfinite(self.markup.points[f, j]).all():
            raise MarkupActionError(f"{self.joint_name} has no point here: place it (enter or click) to make it visible")
        self._do(set_visibility(self.markup, f, j, following))
        return f"{self.joint_name}: {following.name.lower()}"

    def toggle_keyframe(self) -> bool:
        self._do(toggle_keyframe(self.markup, self.frame))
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
        self._save()
        return "reconstruction settings saved: " + (settings.camera if settings.fov_degrees is None else
                                                     f"pinhole camera, {settings.fov_degrees:g} degree field of view")

    def toggle_depth_sign(self) -> str:
        spec = self.skeleton.joints[self.joint]
        if spec.parent is None:
            raise MarkupActionError("the root has no bone: select a joint with a parent to flip its depth")
        current = self.current_depth_sign(self.joint)
        self._do(toggle_depth_sign(self.markup, self.frame, self.joint, current))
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
        self._do(set_typed_depth(self.markup, self.frame, self.joint, depth))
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
        self._do(skeleton_edit(self.markup, label, definition, came_from))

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
        label = self.history.done[-1].label
        self.markup = self.history.undo(self.markup)
        self._after_change()
        return f"undid: {label}"

    def redo(self) -> str:
        if not self.history.can_redo:
            raise MarkupActionError("nothing to redo")
        label = self.history.undone[-1].label
        self.markup = self.history.redo(self.markup)
        self._after_change()
        return f"redid: {label}"

    def _do(self, edit: Edit) -> None:
        self.markup = self.history.do(self.markup, edit)
        self._after_change()

    def _after_change(self) -> None:
        self.markup.selected_joint = min(self.markup.selected_joint, len(self.skeleton.joints) - 1)
        if self.next_parent not in self.skeleton.names:
            self.next_parent = None
        self._save()

    # ---- saving ---------------------------------------------------------------------------------

    def _save(self) -> None:
        """Autosave: the project writes project.json atomically."""
        self.markup.extra[EDITOR_KEY] = {
            "frame_indices": self.project.indices,
            "building": self.building,
            "choosing_parent": self.choosing_parent,
            "next_parent": self.next_parent,
        }
        self.project.extra[MARKUP_KEY] = markup_to_dict(self.markup)
        try:
            self.project.save()
        except OSError as error:
            raise MarkupActionError(f"could not save {self.project.folder / PROJECT_FILE}: {error.strerror or error}; "
                                    "your edits are kept in memory, free some space and edit again to save") from None

    def save_selection(self) -> None:
        """Selecting frames and joints is not an edit, but reopening should come back to it."""
        self._save()

    # ---- tracking --------------------------------------------------------------------------------

    def plan_tracking(self) -> TrackingPlan:
        plan = plan_tracking(self.markup)
        if not plan.spans:
            raise MarkupActionError("nothing to track from: place joints on a frame first (other frames are then filled)")
        return plan

    def _read_frame(self, frame: int) -> np.ndarray:
        """A frame for the tracker; read afresh (no shared cache) so it is safe in a thread."""
        image = cv2.imread(str(self._frame_path(frame)), cv2.IMREAD_COLOR)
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
        edit = fill_tracked(self.markup, slice(None), result.points, result.confidence.astype(np.float32), result.review)
        self._do(_flags_only_for(edit, plan_tracking(self.markup).points_from))
        tracked = int(np.isfinite(result.points).all(axis=-1).sum())
        flagged = np.flatnonzero(result.review.any(axis=1))
        note = f"; {flagged.size} frames to review (low confidence), first {frame_label(int(flagged[0]), self.frame_count)}" \
            if flagged.size else ""
        return f"tracked {tracked} points{note}"

    def carry_forward(self) -> str | None:
        """Entering an empty frame right after a marked one: the skeleton comes along,
        tracked one step from the previous frame (and undoable like any edit)."""
        f = self.frame
        if f == 0 or self.markup.present[f].any() or not self.markup.present[f - 1].any():
            return None
        edit = track_from_previous(self.markup, self._read_frame, f)
        carried = np.zeros(self.markup.present.shape, bool)
        carried[f] = self.markup.present[f - 1]
        self._do(_flags_only_for(edit, carried))
        self._cursor_to_joint()
        return "skeleton carried over from the previous frame"

    # ---- output ---------------------------------------------------------------------------------

    @property
    def frame_time(self) -> float:
        """Seconds between grabbed frames (they may be every k-th frame of the source)."""
        return grabbed_frame_time([frame.time for frame in self.project.frames], self.project.source.fps)

    def default_bvh_path(self) -> Path:
        folder = self.project.folder
        stem = folder.name[: -len(".mocap")] if folder.name.endswith(".mocap") else folder.name
        return folder / f"{stem or 'motion'}.bvh"

    def write_bvh(self, path: str | Path | None = None) -> tuple[Path, list[str]]:
        """Reconstruct the 3D motion and write it; returns the file and the warnings."""
        path = Path(path) if path is not None else self.default_bvh_path()
        if len(self.skeleton.joints) < 2:
            raise MarkupActionError("a BVH needs a skeleton of at least two joints: add joints first")
        try:
            result = reconstruct_markup(self.markup, self.frame_time)
        except ReconstructionError as error:
            raise MarkupActionError(f"cannot reconstruct yet: {error}") from None
        try:
            save(result.motion, path)
        except OSError as error:
            raise MarkupActionError(f"cannot write {path}: {error.strerror or error}") from None
        self._flag_for_review(result.near_plane | result.clamped)
        return path, list(result.warnings)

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


def _aligned_to_frames(markup: Markup, indices: list[int]) -> Markup:
    """The mark-up with one row per project frame, matched by source frame index, so frames
    grabbed or removed in the capture screen after mark-up began keep their points."""
    state = markup.extra.get(EDITOR_KEY)
    stored = state.get("frame_indices") if isinstance(state, dict) else None
    if not isinstance(stored, list) or len(stored) != markup.frame_count:
        if markup.frame_count == len(indices):
            return markup
        stored = list(range(markup.frame_count))  # no record: assume the first rows are the first frames
    if stored == indices:
        return markup
    aligned = empty_markup(markup.skeleton, len(indices))
    row_of = {int(index): row for row, index in enumerate(stored)}
    for new_row, index in enumerate(indices):
        old_row = row_of.get(index)
        if old_row is None:
            continue
        for name in ARRAY_FIELDS:
            getattr(aligned, name)[new_row] = getattr(markup, name)[old_row]
    selected_index = stored[markup.selected_frame] if markup.selected_frame < len(stored) else None
    selected = indices.index(selected_index) if selected_index in indices else 0
    return replace(aligned, scale=markup.scale, side_on_frame=None, smoothing=markup.smoothing,
                   selected_frame=selected, selected_joint=markup.selected_joint, extra=dict(markup.extra))
