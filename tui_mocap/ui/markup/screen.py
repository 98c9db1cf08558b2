"""The mark-up screen: every key calls one method of the core's :class:`MarkupSession`,
then the widgets are redrawn from it."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

from textual import events, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Static, Tree

from ...annotation.sides import SIDE_KEY, tree_markers
from ...errors import MotionFileError
from ...markup_editor.depth_check import ClipDepth, frame_pose, next_unsure, root_trail, shown_sign, solve_clip
from ...markup_editor.session import MarkupActionError, MarkupSession
from ...markup_editor.timeline import frame_states
from ...playback import Playback, frame_label
from ...progress import progress_line
from ...tracking.cuts import Cut
from ..keys import FittingFooter, KeysAction
from ..names import SIDE_PANEL_BINDINGS, SidePanelActions
from ..vcr import VCR_BINDINGS_BESIDE_A_CURSOR, VcrActions
from .depth_view import DepthCheckView, ReconstructionSettingsPrompt
from .dialogs import ChoicePrompt, NamePrompt
from .inspector import JointInspector
from .picture import MarkupPicture
from .timeline import Timeline
from .tree import SkeletonTree

PLAY_TICK = 1 / 15

# The arrows move the placing cursor here, so frames step with , and . (< and > by ten).
_FOOTER_STEPS = {"vcr_step(-1)": "Prev", "vcr_step(1)": "Next"}
_VCR_SHOWN = [replace(b, show=True, description=_FOOTER_STEPS[b.action]) for b in VCR_BINDINGS_BESIDE_A_CURSOR
              if b.action in _FOOTER_STEPS]
_VCR_QUIET = [replace(b, show=False) for b in VCR_BINDINGS_BESIDE_A_CURSOR if b.action not in _FOOTER_STEPS]

# Every key is a priority binding, as on the capture screen: a priority binding acts as soon as
# its key arrives while the others wait in the screen's queue, so `j` then `right` `enter`
# arriving in one read (over SSH, key repeat) would otherwise move and place the joint
# selected before `j`.
MARKUP_BINDINGS: list[Binding] = [replace(b, priority=True) for b in [
    # Shown in the Footer, most needed first: it shows as many as read in full at its width.
    Binding("enter", "place", "Place", tooltip="Place the selected joint (or, building, a new one) at the cursor"),
    Binding("j", "joint(1)", "Joint", tooltip="Select the next joint"),
    *_VCR_SHOWN,
    Binding("z", "zoom(1)", "Zoom", tooltip="Zoom in around the cursor (up to 8x)"),
    Binding("u,ctrl+z", "undo", "Undo", key_display="u", tooltip="Undo the last edit"),
    Binding("question_mark", "keys", "Keys", key_display="?", tooltip="Show every key of this screen"),
    Binding("q", "quit_markup", "Quit", tooltip="Quit (everything is already saved)"),
    Binding("v", "visibility", "Visible", tooltip="Visibility of the joint here: visible, occluded, absent"),
    Binding("t", "track", "Track", tooltip="Track: fill every frame from the points you placed"),
    Binding("d", "depth_sign", "Depth", tooltip="Flip the depth sign of the selected bone (towards / away from the camera)"),
    Binding("w", "write_bvh", "BVH", tooltip="Write the BVH file (3D reconstruction of every frame)"),
    Binding(SIDE_KEY, "cycle_side", "Side", key_display=SIDE_KEY,
            tooltip="Side of the selected joint (and the joints below it): left, right, none -- left and right for the depth"),
    # Not in the Footer; all are in ? and the command palette.
    *_VCR_QUIET,
    *SIDE_PANEL_BINDINGS,
    Binding("left", "cursor(-1, 0)", "Cursor left", show=False),
    Binding("right", "cursor(1, 0)", "Cursor right", show=False),
    Binding("up", "cursor(0, -1)", "Cursor up", show=False),
    Binding("down", "cursor(0, 1)", "Cursor down", show=False),
    Binding("shift+left", "cursor(-10, 0)", "Cursor left 10", show=False),
    Binding("shift+right", "cursor(10, 0)", "Cursor right 10", show=False),
    Binding("shift+up", "cursor(0, -10)", "Cursor up 10", show=False),
    Binding("shift+down", "cursor(0, 10)", "Cursor down 10", show=False),
    Binding("ctrl+left", "pan(-8, 0)", "Pan left", show=False),
    Binding("ctrl+right", "pan(8, 0)", "Pan right", show=False),
    Binding("ctrl+up", "pan(0, -8)", "Pan up", show=False),
    Binding("ctrl+down", "pan(0, 8)", "Pan down", show=False),
    Binding("Z", "zoom(-1)", "Zoom out", key_display="Z", show=False),
    Binding("J", "joint(-1)", "Previous joint", key_display="J", show=False),
    Binding("b", "build", "Build", show=False, tooltip="Build the skeleton: placing adds a joint (on / off)"),
    Binding("e", "end_site", "End Site", show=False, tooltip="End Site: the last joint ends a chain; pick the next parent"),
    Binding("k", "keyframe", "Keyframe", show=False, tooltip="Mark this frame as a keyframe (on / off)"),
    Binding("A", "accept", "Accept", key_display="A", show=False,
            tooltip="Accept this frame's tracking suggestions (dim points): the reconstruction uses them from now on"),
    Binding("n", "rename", "Rename", show=False, tooltip="Rename the selected joint"),
    Binding("D", "typed_depth", "Type depth", show=False,
            tooltip="Type the selected bone's depth on this frame (length units, + towards the camera)"),
    Binding("p", "reparent", "Reparent", show=False, tooltip="Give the selected joint another parent"),
    Binding("i", "insert", "Insert", show=False, tooltip="Insert a joint between the selected joint and its parent"),
    Binding("x,delete", "delete", "Delete", key_display="x", show=False, tooltip="Delete the selected joint"),
    Binding("T", "template", "Template", key_display="T", show=False, tooltip="Use a skeleton template (horse, dog, biped, yours)"),
    Binding("C", "camera_setting", "Camera motion", key_display="C", show=False,
            tooltip="Take the hand-held camera's motion out before reconstruction: automatic, on, off"),
    Binding("S", "save_template", "Save template", key_display="S", show=False, tooltip="Save this skeleton as a template"),
    Binding("ctrl+y,U", "redo", "Redo", key_display="^y", show=False, tooltip="Redo what was undone"),
    Binding("escape", "back", "Back", show=False, tooltip="Back to the capture screen"),
    # The palette finds a command by its tooltip: each names its action in the words a user
    # would type for it (orbit, top view, check depth).
    Binding("c", "next_unsure", "Check depth", show=False,
            tooltip="Check depth: the next bone whose depth sign is uncertain (3D check), frame by frame like a spell checker"),
    Binding("o", "orbit_check(30)", "Orbit 3D", show=False, tooltip="Orbit the 3D check's view"),
    Binding("O", "top_check", "Top / 3/4", key_display="O", show=False, tooltip="3D check from the top view or three-quarter view"),
    Binding("R", "reconstruction_settings", "Settings", key_display="R", show=False,
            tooltip="Reconstruction settings: scale, side-on frame, smoothing, camera and field of view"),
]]
SOLVE_DELAY = 0.3  # s after the last edit before the whole clip is solved again


def cut_message(cuts: tuple[Cut, ...], frame_count: int) -> str:
    """Tracking stopped at cuts or jumps in the footage: where, why, and what to do."""
    first = cuts[0]
    more = f" ({len(cuts) - 1} more later)" if len(cuts) > 1 else ""
    return (f"tracking stopped before {frame_label(first.frame, frame_count)}{more}: {first.reason}. "
            "Place the joints after the cut to track on from there.")


HELP_EXTRA = [
    ("click", "place the selected joint there (building: add a joint)"),
    ("drag joint", "move a placed joint"),
    ("wheel", "zoom around the mouse"),
    ("click timeline", "go to that frame"),
    ("click tree", "select that joint"),
]


class MarkupScreen(VcrActions, KeysAction, SidePanelActions, Screen):
    BINDINGS = MARKUP_BINDINGS
    _sides_told: str | None = None  # the last note about pairs without sides the 3D check gave
    HELP_EXTRA = HELP_EXTRA
    DEFAULT_CSS = """
    MarkupScreen #info, MarkupScreen #prompt { height: 1; background: $panel; color: $text; padding: 0 1; }
    MarkupScreen #prompt { color: $warning; }
    MarkupScreen #main { height: 1fr; }
    MarkupScreen #side { width: 28; height: 1fr; }
    """

    def __init__(self, session: MarkupSession, clock: Callable[[], float] = time.monotonic,
                 can_go_back: bool = False) -> None:
        super().__init__()
        self.session = session
        self.can_go_back = can_go_back
        fps = 1.0 / session.frame_time if session.frame_time > 0 else 30.0
        self.playback = Playback(frame_count=session.frame_count, fps=fps, clock=clock, frame=session.frame)
        self.tracking = False
        self.following_camera = ""  # progress while the camera's motion is computed for the BVH
        self._timer = None  # saves the selection a moment after it changed
        self._play_timer = None
        self._clip: ClipDepth | None = None  # the last whole-clip solve, for the 3D check
        self._solved_for: bytes | None = None
        self._solve_timer = None
        session.depth_sign_hint = self._shown_sign

    # ---- layout ------------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        yield Static("", id="info")
        with Horizontal(id="main"):
            yield MarkupPicture(self.session.image_width, self.session.image_height, id="picture")
            with Vertical(id="side"):
                yield SkeletonTree(id="tree")
                yield JointInspector(id="inspector")
                yield DepthCheckView(id="depth")
        yield Static("", id="prompt")
        yield Timeline(id="timeline")
        yield FittingFooter()

    def on_mount(self) -> None:
        self.redraw()

    def on_resize(self, event: events.Resize) -> None:
        self.apply_side_width()

    @property
    def picture(self) -> MarkupPicture:
        return self.query_one(MarkupPicture)

    def redraw(self, picture_only: bool = False) -> None:
        session = self.session
        picture = self.picture
        picture.set_view(picture.view.following(*session.cursor))
        picture.show_frame(session.image(), session.overlay())
        self._info()
        if picture_only:
            return
        markup = session.markup
        f = session.frame
        self.query_one(SkeletonTree).show(session.skeleton.names, session.skeleton.parents.tolist(), session.joint_states(),
                                          markup.review[f].tolist(), session.joint, tree_markers(session.skeleton))
        self.query_one(JointInspector).show(session.joint_details())
        self._show_depth_check()
        self.query_one(Timeline).show(frame_states(markup.present, markup.keyframes, markup.review), f)
        self.query_one("#prompt", Static).update(session.prompt())

    def _info(self) -> None:
        session = self.session
        view = self.picture.view
        x, y = session.cursor
        mode = ("  building" if session.building else "") + ("  read-only" if session.read_only else "")
        playing = f"  {self.playback.state_text()}" if self.playback.playing else ""
        tracking = "  tracking..." if self.tracking else ""
        tracking += f"  {self.following_camera}" if self.following_camera else ""
        missing = "" if self.picture.has_image else f"  (cannot read {session.project.frames[session.frame].file})"
        # Kept in memory only until accepted or edited: the user should know nothing is saved yet.
        suggested = "  suggested from tracking: A accepts" if session.pending is not None else ""
        self.query_one("#info", Static).update(
            f"{session.project.folder.name}  {session.frame_label()}{suggested}  zoom {view.zoom:g}x  "
            f"cursor {x:.1f}, {y:.1f}{mode}{playing}{tracking}{missing}")

    def _attempt(self, action: Callable[[], object], redraw: bool = True) -> object:
        """Run a core action; what goes wrong is told in a notification."""
        try:
            result = action()
        except MarkupActionError as error:
            self.notify(error.message, severity="warning")
            result = None
        except MotionFileError as error:
            self.notify(str(error), severity="error")
            result = None
        if redraw:
            self.redraw()
        return result

    def _say(self, message: object) -> None:
        if isinstance(message, str) and message:
            self.notify(message, timeout=3)

    # ---- placing -------------------------------------------------------------------------------

    def action_place(self) -> None:
        self._attempt(self.session.place)

    def action_cursor(self, dx: int, dy: int) -> None:
        self.session.move_cursor(self.picture.view, dx, dy)
        self.redraw(picture_only=True)

    def action_pan(self, dx: int, dy: int) -> None:
        self.picture.set_view(self.picture.view.panned(dx, dy))
        self._info()

    def action_zoom(self, steps: int) -> None:
        self._zoom(steps, *self.session.cursor)

    def _zoom(self, steps: int, x: float, y: float) -> None:
        view = self.picture.view
        zoom = view.zoom * 2 if steps > 0 else view.zoom / 2
        self.picture.set_view(view.zoomed(zoom, x, y))
        self._info()

    def on_markup_picture_pressed(self, event: MarkupPicture.Pressed) -> None:
        session = self.session
        grabbed = session.joint_near(self.picture.view, event.x, event.y)
        if grabbed is not None:
            session.drag_start(grabbed)
            self.redraw()
        else:
            self._attempt(lambda: session.place(event.x, event.y))

    def on_markup_picture_dragged(self, event: MarkupPicture.Dragged) -> None:
        self.session.drag_to(event.x, event.y)
        self.redraw(picture_only=True)

    def on_markup_picture_released(self, event: MarkupPicture.Released) -> None:
        self._attempt(self.session.drag_end)

    def on_markup_picture_zoom(self, event: MarkupPicture.Zoom) -> None:
        self._zoom(event.steps, event.x, event.y)

    def on_markup_picture_resized(self, event: MarkupPicture.Resized) -> None:
        self.redraw(picture_only=True)

    # ---- joints ----------------------------------------------------------------------------------

    def action_joint(self, step: int) -> None:
        count = len(self.session.skeleton.joints)
        self.session.select_joint((self.session.joint + step) % count)
        self.redraw()

    def on_tree_node_selected(self, event: Tree.NodeSelected) -> None:
        if event.node.data is not None and event.node.data != self.session.joint:
            self.session.select_joint(event.node.data)
            self.redraw()

    def action_build(self) -> None:
        building = self.session.toggle_building()
        self.notify("building the skeleton: enter or a click adds a joint" if building else "building done")
        self.redraw()

    def action_end_site(self) -> None:
        choices = self._attempt(self.session.end_site)
        if choices:
            self.app.push_screen(ChoicePrompt(f"{self.session.joint_name} is an End Site. The next joint hangs from:", choices),
                                 self._parent_chosen)

    def _parent_chosen(self, name: str | None) -> None:
        if name is None:
            self.session.cancel_parent_choice()
            self.redraw()
            return
        self._attempt(lambda: self.session.choose_parent(name))

    def action_visibility(self) -> None:
        self._say(self._attempt(self.session.cycle_visibility))

    def action_accept(self) -> None:
        count = self._attempt(self.session.accept_suggestions)
        if isinstance(count, int):
            self.notify(f"accepted {count} tracking suggestion{'s' if count != 1 else ''} on {self.session.frame_label()}: "
                        "the reconstruction uses them now", timeout=3)

    def action_keyframe(self) -> None:
        on = self._attempt(self.session.toggle_keyframe)
        if on is not None:
            self.notify(f"{self.session.frame_label()} is {'a keyframe' if on else 'no longer a keyframe'}", timeout=3)

    def action_depth_sign(self) -> None:
        self._say(self._attempt(self.session.toggle_depth_sign))

    def action_typed_depth(self) -> None:
        session = self.session
        current = session.typed_depth()
        question = (f"Depth of {session.joint_name} from its parent on {session.frame_label()}, in bone-length units, "
                    "+ towards the camera (empty: from the reconstruction):")
        self.app.push_screen(NamePrompt(question, "" if current is None else f"{current:g}"),
                             lambda text: text is not None and self._say(self._attempt(lambda: session.set_typed_depth(text))))

    def action_rename(self) -> None:
        self.app.push_screen(NamePrompt(f"Rename {self.session.joint_name} to:", self.session.joint_name),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.rename(name))))

    def action_reparent(self) -> None:
        choices = self.session.parent_choices()
        if self.session.skeleton.joints[self.session.joint].parent is None or not choices:
            self.notify("the root has no parent; reparent its children instead", severity="warning")
            return
        self.app.push_screen(ChoicePrompt(f"New parent of {self.session.joint_name}:", choices,
                                          self.session.skeleton.joints[self.session.joint].parent),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.reparent(name))))

    def action_insert(self) -> None:
        from ...markup_editor.session import suggest_name

        suggestion = suggest_name(self.session.skeleton, self.session.joint_name)
        self.app.push_screen(NamePrompt(f"Name of the joint to insert above {self.session.joint_name}:", suggestion),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.insert_joint(name))))

    def action_cycle_side(self) -> None:
        self._say(self._attempt(self.session.cycle_side))

    def action_delete(self) -> None:
        self._say(self._attempt(self.session.delete_joint))

    def action_template(self) -> None:
        self.app.push_screen(ChoicePrompt("Skeleton template (joints with the same names keep their points):",
                                          self.session.template_choices()),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.apply_template(name))))

    def action_save_template(self) -> None:
        suggestion = self.session.skeleton.name or self.session.project.folder.stem
        self.app.push_screen(NamePrompt("Save this skeleton as the template:", suggestion), self._template_named)

    def _template_named(self, name: str | None) -> None:
        if name is None:
            return
        path = self._attempt(lambda: self.session.save_template(name), redraw=False)
        if path is not None:
            self.notify(f"saved template {path}", timeout=4)

    # ---- tracking and output --------------------------------------------------------------------

    def action_track(self) -> None:
        if self.tracking:
            self.notify("tracking is already running", severity="warning")
            return
        self.tracking = True
        self._info()
        self._track_in_background()

    @work(thread=True, exclusive=True, group="tracking")
    def _track_in_background(self) -> None:
        try:
            plan = self.session.plan_tracking()
            result: object = self.session.compute_tracking(plan)
        except MarkupActionError as error:
            result = error
        self.app.call_from_thread(self._tracking_done, result)

    def _tracking_done(self, result: object) -> None:
        self.tracking = False
        if isinstance(result, MarkupActionError):
            self.notify(result.message, severity="warning")
            self._info()
            return
        self._say(self._attempt(lambda: self.session.apply_tracking(result)))
        if result.cuts:
            self.notify(cut_message(result.cuts, self.session.frame_count), severity="warning", timeout=10)

    def action_camera_setting(self) -> None:
        self._say(self._attempt(self.session.cycle_camera_setting, redraw=False))

    def action_write_bvh(self) -> None:
        if self.following_camera:
            self.notify("following the camera through the source; the BVH is written when it is done", severity="warning")
            return
        if self.session.camera_motion_needed():
            # Following the camera reads every source frame of the grabbed range: in a thread, with progress.
            self.following_camera = "following the camera..."
            self._info()
            self._write_in_background()
            return
        self._wrote(self._attempt(self.session.write_bvh, redraw=False))

    @work(thread=True, exclusive=True, group="camera")
    def _write_in_background(self) -> None:
        last = [-1]

        def report(done: int, total: int, _: str) -> None:
            if done == total or done - last[0] >= 10:
                last[0] = done
                self.app.call_from_thread(self._following, progress_line(done, total, "frames: following the camera", width=12))

        try:
            result: object = self.session.write_bvh(progress=report)
        except (MarkupActionError, MotionFileError) as error:
            result = error
        self.app.call_from_thread(self._written_in_background, result)

    def _following(self, text: str) -> None:
        self.following_camera = text
        self._info()

    def _written_in_background(self, result: object) -> None:
        self.following_camera = ""
        self._info()
        self._solved_for = None  # the camera motion may be cached now: the root's path can be steadied
        self._show_depth_check()
        if isinstance(result, MarkupActionError):
            self.notify(result.message, severity="warning")
        elif isinstance(result, MotionFileError):
            self.notify(str(result), severity="error")
        else:
            self._wrote(result)

    def _wrote(self, written: object) -> None:
        if written is None:
            return
        path, warnings = written
        self.notify(f"wrote {path}" + (f"\n{len(warnings)} warnings: " + "; ".join(warnings) if warnings else ""),
                    timeout=6)

    def action_undo(self) -> None:
        self._say(self._attempt(self.session.undo))

    def action_redo(self) -> None:
        self._say(self._attempt(self.session.redo))

    # ---- frames (the VCR vocabulary) -------------------------------------------------------------

    def _go_to(self, frame: int) -> None:
        if frame != self.session.frame:
            self.session.select_frame(frame)
            self._selection_changed()
        self.redraw()

    def _selection_changed(self) -> None:
        """Selection is not an edit; it is saved a moment later, so stepping stays quick."""
        if self._timer is not None:
            self._timer.stop()
        self._timer = self.set_timer(0.5, self._save_selection)

    def _save_selection(self) -> None:
        self._attempt(self.session.save_selection, redraw=False)

    def on_timeline_seek(self, event: Timeline.Seek) -> None:
        self.playback.seek(event.frame)
        self._go_to(event.frame)

    # The VCR actions are the shared ones of ui/vcr.py; the session holds the frame.
    def vcr_playback(self) -> Playback:
        if not self.playback.playing:
            self.playback.frame = self.session.frame
        return self.playback

    def vcr_show(self) -> None:
        if self.playback.frame != self.session.frame:
            self.session.select_frame(self.playback.frame)
            self._selection_changed()
        self._playing_changed()
        self.redraw()

    def vcr_goto_frame(self) -> tuple[int, int]:
        return self.session.frame, self.session.frame_count

    def action_vcr_step(self, frames: int) -> None:
        super().action_vcr_step(frames)
        if frames == 1:
            self._say(self._attempt(self.session.suggest_from_previous))

    def _playing_changed(self) -> None:
        if self.playback.playing and self._play_timer is None:
            self._play_timer = self.set_interval(PLAY_TICK, self._tick)
        elif not self.playback.playing and self._play_timer is not None:
            self._play_timer.stop()
            self._play_timer = None
            self._selection_changed()
        self._info()

    def _tick(self) -> None:
        frame = self.playback.update()
        if frame != self.session.frame:
            self.session.select_frame(frame)
            self.redraw()
        if not self.playback.playing:
            self._playing_changed()

    # ---- leaving ----------------------------------------------------------------------------------

    # ---- the live 3D check ------------------------------------------------------------------------

    def _show_depth_check(self) -> None:
        """Redraw this frame's 3D at once; solve the whole clip again a moment after an edit."""
        self._draw_depth_check()
        if self._fingerprint() != self._solved_for:
            if self._solve_timer is not None:
                self._solve_timer.stop()
            self._solve_timer = self.set_timer(SOLVE_DELAY, self._start_solve)

    def _fingerprint(self) -> bytes:
        m = self.session.markup
        project = self.session.project
        # source: accepting a suggestion changes only it, and brings the point into the solve.
        return b"".join([m.points.tobytes(), m.visibility.tobytes(), m.source.tobytes(), m.depth_signs.tobytes(),
                         m.typed_depth.tobytes(),
                         "/".join(m.skeleton.names).encode(), repr(m.skeleton.given_sides).encode(),
                         repr(self.session.reconstruction_settings()).encode(),
                         repr((project.settings, project.indices)).encode()])

    def _start_solve(self) -> None:
        import copy

        self._solved_for = self._fingerprint()
        self._solve_in_background(copy.deepcopy(self.session.markup), self.session.frame_time)

    @work(thread=True, exclusive=True, group="depth-check")
    def _solve_in_background(self, markup, frame_time: float) -> None:
        from ...stabilize.project_link import cached_stabilized_points

        # The camera's motion only from the cache: following it reads the whole source,
        # which writing the BVH does with a progress bar.
        steady = cached_stabilized_points(self.session.project, markup.present_points)
        try:
            clip = solve_clip(markup, frame_time, steady.points if steady.applied else None)
        except Exception as error:  # a failed check must not end the session the user is marking up
            self.app.call_from_thread(self.notify, f"3D check: could not solve the clip ({type(error).__name__}: {error})",
                                      severity="error", timeout=6)
            clip = None
        if steady.applied:
            subtitle = "root path steadied"
        elif steady.pending:
            subtitle = "path as filmed: camera not followed yet"
        else:
            subtitle = "root path as filmed"
        note = "; ".join(steady.notes) + ("; writing the BVH (w) follows the camera" if steady.pending else "")
        self.app.call_from_thread(self._clip_solved, clip, subtitle, note)

    def _clip_solved(self, clip: ClipDepth | None, subtitle: str = "", note: str = "") -> None:
        self._clip = clip
        if clip is not None and clip.sides_note and clip.sides_note != self._sides_told:
            self._sides_told = clip.sides_note  # once per skeleton, not after every edit
            self.notify("3D check: " + clip.sides_note, severity="warning", timeout=8)
        if self.is_attached:
            self.query_one(DepthCheckView).show_path_note(subtitle if clip is not None else "", note)
            self._draw_depth_check()

    def _draw_depth_check(self) -> None:
        session = self.session
        joints = len(session.skeleton.joints)
        self.query_one(DepthCheckView).show(frame_pose(session.markup, session.frame, self._clip), session.skeleton.parents,
                                            session.joint, root_trail(self._clip, session.frame, joints))

    def _shown_sign(self, frame: int, joint: int) -> int:
        return shown_sign(self.session.markup, frame, joint, self._clip)

    def action_next_unsure(self) -> None:
        session = self.session
        found = next_unsure(self._clip, session.markup, session.frame, session.joint)
        if found is None:
            self.notify("the 3D check is still solving the clip" if self._clip is None else
                        "no uncertain depth signs left", timeout=3)
            return
        frame, joint = found
        session.select_joint(joint)
        self._go_to(frame)
        spec = session.skeleton.joints[joint]
        self.notify(f"uncertain: bone {spec.parent} -> {spec.name} on {session.frame_label()} (d flips it)", timeout=3)

    def action_orbit_check(self, degrees: float) -> None:
        self.query_one(DepthCheckView).orbit(degrees)

    def action_top_check(self) -> None:
        self.notify("3D check: " + self.query_one(DepthCheckView).toggle_top(), timeout=2)

    def action_reconstruction_settings(self) -> None:
        def chosen(settings) -> None:
            if settings is not None:
                self._say(self._attempt(lambda: self.session.set_reconstruction_settings(settings)))

        self.app.push_screen(ReconstructionSettingsPrompt(self.session.reconstruction_settings()), chosen)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "back":
            return self.can_go_back
        return True

    def action_back(self) -> None:
        self._attempt(self.session.flush, redraw=False)
        self.app.pop_screen()

    def action_quit_markup(self) -> None:
        """Every edit is already saved (or being saved), so quitting never asks."""
        self._attempt(self.session.flush, redraw=False)
        self.app.exit(0)

    def on_unmount(self) -> None:
        try:
            self.session.flush()
        except MarkupActionError:
            pass  # the screen is gone; the project's close reports a failed save
