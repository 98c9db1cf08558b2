"""The mark-up screen: every key calls one method of the core's :class:`MarkupSession`,
then the widgets are redrawn from it."""

from __future__ import annotations

import time
from collections.abc import Callable

from textual import events, work
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Static, Tree
from textual.worker import get_current_worker

from ...annotation.sides import tree_markers
from ...errors import MotionFileError
from ...markup_editor.depth_check import ClipDepth, frame_pose, next_unsure, root_trail, shown_sign, solve_clip, solve_inputs, \
    solve_window
from ...markup_editor.session import MarkupActionError, MarkupSession
from ...markup_editor.timeline_cells import frame_states
from ...playback import Playback, frame_label
from ...tracking.cuts import Cut
from ...workflows import ProjectSnapshot
from ..keys import FittingFooter, KeysAction
from ..names import SidePanelActions
from ..vcr import VcrActions
from .bvh_actions import BvhActions
from .depth_check_view import DepthCheckView, ReconstructionSettingsPrompt
from .inspector import JointInspector
from .markup_keys import HELP_EXTRA, MARKUP_BINDINGS
from .markup_workers import CheckSolved, ClipSolved, ClipUnsolved, TrackingFinished, WindowSolved, solve_for_the_check, \
    track
from .markup_picture import MarkupPicture
from .overlay_view import OverlayActions
from .picture_actions import PictureActions
from .prelabel_actions import PrelabelActions
from .prompted_actions import PromptedActions
from .timeline import Timeline
from .tree import SkeletonTree

PLAY_TICK = 1 / 15
SOLVE_DELAY = 0.3  # s after the last edit before the whole clip is solved again
COMPACT_BELOW_ROWS = 30  # terminal rows under which the joint inspector is compact


def cut_message(cuts: tuple[Cut, ...], frame_count: int) -> str:
    """Tracking stopped at cuts or jumps in the footage: where, why, and what to do."""
    first = cuts[0]
    more = f" ({len(cuts) - 1} more later)" if len(cuts) > 1 else ""
    return (f"tracking stopped before {frame_label(first.frame, frame_count)}{more}: {first.reason}. "
            "Place the joints after the cut to track on from there.")


class MarkupScreen(PictureActions, PromptedActions, BvhActions, OverlayActions, PrelabelActions, VcrActions, KeysAction,
                   SidePanelActions, Screen):
    BINDINGS = MARKUP_BINDINGS
    _sides_told: str | None = None  # the last note about pairs without sides the 3D check gave
    HELP_EXTRA = HELP_EXTRA
    DEFAULT_CSS = """
    MarkupScreen #info, MarkupScreen #prompt { height: 1; background: $panel; color: $text; padding: 0 1; }
    MarkupScreen #prompt { color: $warning; height: auto; max-height: 2; }
    MarkupScreen #main { height: 1fr; }
    MarkupScreen #side { width: 28; height: 1fr; }
    MarkupScreen #tree { min-height: 5; }
    MarkupScreen #depth { min-height: 8; }
    """

    def __init__(self, session: MarkupSession, clock: Callable[[], float] = time.monotonic,
                 can_go_back: bool = False) -> None:
        super().__init__()
        self.session = session
        self.can_go_back = can_go_back
        fps = 1.0 / session.frame_time if session.frame_time > 0 else 30.0
        self.playback = Playback(frame_count=session.frame_count, fps=fps, clock=clock, frame=session.frame)
        self.tracking = False
        self.bvh_progress = ""  # while the BVH is written: what it is doing (following the camera, reconstructing)
        self._timer = None  # saves the selection a moment after it changed
        self._play_timer = None
        self._clip: ClipDepth | None = None  # the last solve (a window spliced into the whole clip's), for the 3D check
        self._solved_for: bytes | None = None
        self._solve_timer = None
        self._edited_for: bytes | None = None  # the marks the last window was solved for
        self._generation = 0  # edits so far: an answer for fewer is of marks gone
        self._whole_generation = -1  # the generation of the last whole-clip answer shown
        self._window_busy = self._window_wanted = False  # one window solve at a time; the latest marks next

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
        self._fit_height()
        self.redraw()

    def on_resize(self, event: events.Resize) -> None:
        self.apply_side_width()
        self._fit_height()

    def _fit_height(self) -> None:
        """On a short terminal (24 rows) the inspector says its six rows in four short ones,
        so the tree shows several joints and the 3D check a pose one can judge."""
        self.query_one(JointInspector).set_compact(self.size.height < COMPACT_BELOW_ROWS)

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
        mode = "  building" if session.building else ""
        # Beside the name, where a narrow terminal never cuts it: known before any edit is refused.
        read_only = "  read-only" if session.read_only else ""
        playing = f"  {self.playback.state_text()}" if self.playback.playing else ""
        tracking = "  tracking..." if self.tracking else ""
        tracking += f"  {self.bvh_progress}" if self.bvh_progress else ""
        tracking += self.learning_note()
        missing = "" if self.picture.has_image else f"  (cannot read {session.project.frames[session.frame].file})"
        # Kept in memory only until accepted or edited: the user should know nothing is saved yet.
        suggested = "  suggested from tracking: A accepts" if session.pending is not None else ""
        self.query_one("#info", Static).update(
            f"{session.project.folder.name}{read_only}  {session.frame_label()}{suggested}  zoom {view.zoom:g}x  "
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
        session = self.session
        # The sign the 3D check shows is the one flipped: no whole-clip solve on every key.
        self._say(self._attempt(lambda: session.toggle_depth_sign(self._shown_sign(session.frame, session.joint))))

    def action_cycle_side(self) -> None:
        self._say(self._attempt(self.session.cycle_side))

    def action_delete(self) -> None:
        self._say(self._attempt(self.session.delete_joint))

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
        track(self.session, self.post_message)

    def on_tracking_finished(self, message: TrackingFinished) -> None:
        self.tracking = False
        result = message.result
        if isinstance(result, MarkupActionError):
            self.notify(result.message, severity="warning")
            self._info()
            return
        self._say(self._attempt(lambda: self.session.apply_tracking(result)))
        if result.cuts:
            self.notify(cut_message(result.cuts, self.session.frame_count), severity="warning", timeout=10)

    def action_camera_setting(self) -> None:
        self._say(self._attempt(self.session.cycle_camera_setting, redraw=False))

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
        """Redraw this frame's 3D at once; after an edit, solve the frames around it now and
        the whole clip a moment later (an older whole-clip solve is cancelled)."""
        self._draw_depth_check()
        fingerprint = self._fingerprint()
        if fingerprint != self._edited_for:
            self._edited_for = fingerprint
            self._generation += 1
            self.workers.cancel_group(self, "depth-check")
            self._solve_window()
        if fingerprint != self._solved_for:
            if self._solve_timer is not None:
                self._solve_timer.stop()
            self._solve_timer = self.set_timer(SOLVE_DELAY, self._start_solve)

    def _fingerprint(self) -> bytes:
        project = self.session.project
        return solve_inputs(self.session.markup, project.settings, project.stabilization, project.indices)

    def _start_solve(self) -> None:
        self._solved_for = self._fingerprint()
        self._solve_in_background(self.session.snapshot(), self._generation)

    @work(thread=True, exclusive=True, group="depth-check")
    def _solve_in_background(self, snapshot: ProjectSnapshot, generation: int) -> None:
        worker = get_current_worker()
        solve_for_the_check(lambda: solve_clip(snapshot), generation, self.post_message, lambda: worker.is_cancelled)

    def _solve_window(self) -> None:
        if self._window_busy:
            self._window_wanted = True
            return
        self._window_busy, self._window_wanted = True, False
        self._solve_window_in_background(self.session.snapshot(), self.session.frame, self._clip, self._generation)

    @work(thread=True, group="depth-window")
    def _solve_window_in_background(self, snapshot: ProjectSnapshot, frame: int, last: ClipDepth | None,
                                    generation: int) -> None:
        # Always answered, even when stale: the answer frees the screen to solve the latest marks.
        solve_for_the_check(lambda: solve_window(snapshot, frame, last), generation, self.post_message, lambda: False,
                            WindowSolved)

    def on_window_solved(self, message: WindowSolved) -> None:
        self._window_busy = False
        if self._window_wanted:
            self._solve_window()
        elif message.clip is not None and message.generation == self._generation > self._whole_generation:
            self._take_solve(message)

    def on_clip_unsolved(self, message: ClipUnsolved) -> None:
        self.notify(message.text, severity="error", timeout=6)

    def on_clip_solved(self, message: ClipSolved) -> None:
        if message.generation == self._generation:
            self._whole_generation = message.generation
            self._take_solve(message)

    def _take_solve(self, message: CheckSolved) -> None:
        self._clip = clip = message.clip
        if clip is not None and clip.sides_note and clip.sides_note != self._sides_told:
            self._sides_told = clip.sides_note  # once per skeleton, not after every edit
            self.notify("3D check: " + clip.sides_note, severity="warning", timeout=8)
        if self.is_attached:
            self.query_one(DepthCheckView).show_path_note(message.subtitle if clip is not None else "", message.note,
                                                          message.span if clip is not None else "")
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
        if self._refused_before_asking():
            return
        def chosen(settings) -> None:
            if settings is not None:
                self._say(self._attempt(lambda: self.session.set_reconstruction_settings(settings)))

        indices = self.session.project.indices
        self.app.push_screen(ReconstructionSettingsPrompt(self.session.reconstruction_settings(), indices,
                                                          indices[self.session.frame]), chosen)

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
