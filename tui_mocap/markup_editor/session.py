"""One open mark-up: a thin controller over the project document.

The rows the editor shows are a view of the project's mark-up (one row per grabbed frame,
keyed in the document by source frame index). Every edit goes through
:class:`~tui_mocap.annotation.history.History` (so it can be undone), lands in the
document at once and reaches the disk from the project's background writer, with the undo
history, so undo survives reopening. The session holds opening, the editing machinery,
undo and saving; what the editor does lives by topic: what is shown in
:mod:`.shown_frame`, building the skeleton in :mod:`.skeleton_building`, edits of a point
or a frame in :mod:`.point_edits`, tracking in :mod:`.tracking_edits`. Their functions are
bound here as methods, so the screen talks to one object.

Errors the user can act on are raised as :class:`MarkupActionError` with a message to show.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..annotation.history import Edit, History, apply_edit
from ..annotation.markup import Markup, empty_markup
from ..annotation.skeleton_definition import JointSpec, SkeletonDefinition
from ..playback import frame_label
from ..project import HISTORY_FILE, Project, load_project, project_frame_time, read_history
from ..workflows import Resampled
from . import bvh_output, point_edits, prelabel_edits, shown_frame, skeleton_building, tracking_edits
from .action_error import MarkupActionError
from .editor_state import Drag, PendingSuggestion
from .images import FrameImages
from .skeleton_building import suggest_name, valid_name
from .viewport import ImageViewport

__all__ = ["MarkupActionError", "MarkupSession", "PendingSuggestion", "suggest_name", "valid_name"]

ROOT_NAME = "root"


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
        self._drag: Drag | None = None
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
            history = read_history(project.folder / HISTORY_FILE, project.indices, project.markup_revision, markup,
                                   project.markup_limits())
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

    # ---- the selection and the document ---------------------------------------------------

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

    @property
    def drag(self) -> Drag | None:
        """The joint being dragged with the mouse, if any."""
        return self._drag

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

    def move_cursor(self, view: ImageViewport, dx_pixels: int, dy_pixels: int) -> None:
        """Move by displayed pixels (the zoom decides how far that is in the source)."""
        step = view.source_per_pixel
        x, y = self.cursor
        self.cursor = (min(max(x + dx_pixels * step, 0.0), float(self.image_width)),
                       min(max(y + dy_pixels * step, 0.0), float(self.image_height)))

    # ---- what the editor does, by topic (the functions live in their modules) ----------------

    shown_points = shown_frame.shown_points
    overlay = shown_frame.overlay
    prompt = shown_frame.prompt
    joint_states = shown_frame.joint_states
    joint_details = shown_frame.joint_details
    joint_on_cell = shown_frame.joint_on_cell

    place = skeleton_building.place
    add_joint = skeleton_building.add_joint
    end_site = skeleton_building.end_site
    choose_parent = skeleton_building.choose_parent
    cancel_parent_choice = skeleton_building.cancel_parent_choice
    toggle_building = skeleton_building.toggle_building
    rename = skeleton_building.rename
    parent_choices = skeleton_building.parent_choices
    reparent = skeleton_building.reparent
    delete_joint = skeleton_building.delete_joint
    insert_joint = skeleton_building.insert_joint
    cycle_side = skeleton_building.cycle_side
    template_choices = skeleton_building.template_choices
    load_template = skeleton_building.load_template
    apply_template = skeleton_building.apply_template
    save_template = skeleton_building.save_template
    template_name_problem = skeleton_building.template_name_problem
    template_exists = skeleton_building.template_exists

    press = point_edits.press
    drag_start = point_edits.drag_start
    drag_to = point_edits.drag_to
    drag_end = point_edits.drag_end
    cycle_visibility = point_edits.cycle_visibility
    toggle_keyframe = point_edits.toggle_keyframe
    accept_suggestions = point_edits.accept_suggestions
    suggestion_share = point_edits.suggestion_share
    current_depth_sign = point_edits.current_depth_sign
    toggle_depth_sign = point_edits.toggle_depth_sign
    typed_depth = point_edits.typed_depth
    set_typed_depth = point_edits.set_typed_depth

    plan_tracking = tracking_edits.plan_tracking
    compute_tracking = tracking_edits.compute_tracking
    apply_tracking = tracking_edits.apply_tracking
    suggest_from_previous = tracking_edits.suggest_from_previous
    read_frame_for_tracking = tracking_edits.read_frame_for_tracking
    plan_prelabel = prelabel_edits.plan_prelabel
    compute_prelabel = prelabel_edits.compute_prelabel
    apply_prelabel = prelabel_edits.apply_prelabel
    frames_to_label = prelabel_edits.frames_to_label

    # ---- editing and undo -----------------------------------------------------------------------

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

    def _edit(self, make: Callable[[Markup], Edit]) -> None:
        """An edit of this frame: made on the frame as the user sees it, so pending
        suggestions go into the document with it, as one undo step."""
        self._refuse_if_read_only()
        taken = tracking_edits.pending_edit(self)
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

    # ---- reconstruction settings and the BVH (the functions live in bvh_output.py) ---------------

    @property
    def frame_time(self) -> float:
        """Seconds between grabbed frames (they may be every k-th frame of the source)."""
        return project_frame_time(self.project)

    reconstruction_settings = bvh_output.reconstruction_settings
    set_reconstruction_settings = bvh_output.set_reconstruction_settings
    camera_setting = bvh_output.camera_setting
    cycle_camera_setting = bvh_output.cycle_camera_setting
    default_bvh_path = bvh_output.default_bvh_path
    snapshot = bvh_output.snapshot
    camera_motion_needed = bvh_output.camera_motion_needed
    bvh_target = bvh_output.bvh_target
    compute_bvh = bvh_output.compute_bvh
    bvh_written = bvh_output.bvh_written
    write_bvh = bvh_output.write_bvh
    _flag_for_review = bvh_output.flag_for_review
