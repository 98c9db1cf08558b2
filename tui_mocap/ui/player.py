"""The skeleton player: hierarchy, inspector, 3D view, channel curves and transport."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Button, Tree

from ..joint_report import joint_report
from ..kinematics import positions
from ..motion import Motion
from ..playback import Playback
from ..recent import remember
from ..render import RENDERERS
from ..render.camera import PRESETS, Camera, fit
from ..render.scene import Scene, trail_points
from ..wording import counted
from .curves_view import ChannelCurves
from .channel_inspector import ChannelInspector
from .joint_tree import JointTree
from .keys import FittingFooter, KeysAction, ShellApp
from .names import SIDE_PANEL_BINDINGS, SidePanelActions
from .open_file import OpenFileScreen
from .skeleton_view import Pose, SkeletonView, viewport_for
from .transport import BUTTONS, Scrubber, TransportBar
from .vcr import VCR_BINDINGS, VcrActions

# Timers run a little slow and drop late ticks: asking for 32 a second gives about 30.
TICK_SECONDS = 1 / 32
SHORT_ROWS = 22
ORBIT_STEP = 15.0
PAN_STEP = 0.1
ZOOM_STEP = 1.25
TRAIL_SECONDS = 2.0
FIT_SAMPLE_FRAMES = 2000  # fitting looks at this many frames at most

CAMERA_BINDINGS: list[Binding] = [
    Binding("1", "camera('front')", "Front view", show=False),
    Binding("2", "camera('side')", "Side view", show=False),
    Binding("3", "camera('top')", "Top view", show=False),
    Binding("a", f"orbit({-ORBIT_STEP}, 0)", "Orbit left", show=False),
    Binding("d", f"orbit({ORBIT_STEP}, 0)", "Orbit right", show=False),
    Binding("w", f"orbit(0, {ORBIT_STEP})", "Orbit up", show=False),
    Binding("x", f"orbit(0, {-ORBIT_STEP})", "Orbit down", show=False),
    Binding("plus,equals_sign", f"zoom({ZOOM_STEP})", "Zoom in", show=False),
    Binding("minus", f"zoom({1 / ZOOM_STEP})", "Zoom out", show=False),
    Binding("A", f"pan({-PAN_STEP}, 0)", "Pan left", show=False),
    Binding("D", f"pan({PAN_STEP}, 0)", "Pan right", show=False),
    Binding("W", f"pan(0, {PAN_STEP})", "Pan up", show=False),
    Binding("X", f"pan(0, {-PAN_STEP})", "Pan down", show=False),
    Binding("0", "fit", "Fit to motion", show=False),
    Binding("f", "follow", "Follow", tooltip="Camera follows the root (on / off)"),
    Binding("t", "trail", "Root trail", show=False),
    Binding("v", "next_renderer", "Next renderer", show=False),
]
PLAYER_BINDINGS: list[Binding] = [
    Binding("o", "open", "Open", tooltip="Open a motion file..."),
    Binding("question_mark", "keys", "Keys", tooltip="Show every key of this screen"),
    Binding("q", "quit", "Quit", tooltip="Quit"),
]
# Help rows for what is not a screen binding: the tree's own keys, the mouse.
OTHER_HELP = [
    ("up / down", "move through the skeleton tree: selects the joint"),
    ("click joint", "select it (also in the tree)"),
    ("drag view", "orbit the camera"),
    ("wheel", "zoom"),
    ("click scrubber", "go to that frame (drag to scrub)"),
]
# Actions that have no key of their own but belong in the command palette.
EXTRA_COMMANDS: list[tuple[str, str]] = [
    ("Play forwards", "vcr_play(1)"),
    ("Play backwards", "vcr_play(-1)"),
    ("Pause", "vcr_pause"),
] + [(f"Renderer: {name}", f"renderer('{name}')") for name in RENDERERS]


class PlayerScreen(VcrActions, KeysAction, SidePanelActions, Screen[None]):
    """Key bindings live here, not on the App, so dialogs' text inputs get every letter."""

    BINDINGS = VCR_BINDINGS + CAMERA_BINDINGS + SIDE_PANEL_BINDINGS + PLAYER_BINDINGS
    HELP_EXTRA = OTHER_HELP
    EXTRA_COMMANDS = EXTRA_COMMANDS

    def __init__(self, motion: Motion, renderer: str = "braille", clock: Callable[[], float] = time.monotonic,
                 autoplay: bool = True, follow: bool = False, start_directory: Path | None = None,
                 points: np.ndarray | None = None) -> None:
        """``points`` are the motion's FK positions if the caller has them already."""
        super().__init__()
        self.clock = clock
        self.renderer = renderer
        self.follow = follow
        self.trail = False
        self.selected: int | None = None
        self.start_directory = start_directory or Path.cwd()
        self.camera = Camera()
        self.follow_offset = np.zeros(3)
        self._autoplay = autoplay
        self._inspector_text = ""
        self._plotted: tuple[int, int | None] | None = None  # (motion, point) the curves show
        self._set_motion(motion, points)

    # -- state
    def _set_motion(self, motion: Motion, points: np.ndarray | None = None) -> None:
        self.motion = motion
        # Every frame at once: playback only indexes.
        self.points = positions(motion) if points is None else points
        self.scene = Scene.build(motion.skeleton, self.points)
        previous = getattr(self, "playback", None)
        self.playback = Playback(motion.frame_count, motion.fps or 30.0, clock=self.clock)
        if previous is not None:
            # Another file plays on as the last one did: same speed and loop, playing or not.
            self.playback.speed, self.playback.loop = previous.speed, previous.loop
            if previous.playing:
                self.playback.play()
        self.selected = None
        self.camera = Camera(yaw=self.camera.yaw, pitch=self.camera.pitch)

    @property
    def frame(self) -> int:
        return self.playback.frame

    def compose(self) -> ComposeResult:
        with Horizontal(id="body"):
            with Vertical(id="side"):
                yield JointTree(self.motion.skeleton, id="joints")
                yield ChannelInspector(id="inspector")
            with Vertical(id="main"):
                yield SkeletonView(self.scene, self.renderer, id="view")
                yield ChannelCurves(id="curves")
        yield TransportBar(id="transport")
        yield FittingFooter()

    def on_resize(self, event: events.Resize) -> None:
        # Small terminals: the curves make way for the skeleton; the side panel follows the width.
        self.set_class(event.size.height < SHORT_ROWS, "short")
        self.apply_side_width()

    def on_mount(self) -> None:
        self.show_titles()
        self.query_one(JointTree).focus()
        self.query_one(ChannelCurves).set_renderer(self.renderer)
        self.set_interval(TICK_SECONDS, self.tick)
        self.call_after_refresh(self._first_frame)

    def _first_frame(self) -> None:
        self.fit_camera()
        if self._autoplay:
            self.playback.play()
        self.sync()
        self.show_warnings()

    def show_warnings(self) -> None:
        """What the reader tolerated in the file, as ``info`` and ``validate`` report it."""
        if self.motion.warnings:
            self.app.notify("; ".join(self.motion.warnings), title="Opened with warnings", severity="warning", timeout=8)

    def show_titles(self) -> None:
        """Border titles: the file and its rate, the skeleton's size, and the view's modes."""
        source = self.motion.source
        name = source.name if source else "procedural horse (demo)"
        skeleton = self.motion.skeleton
        self.query_one(JointTree).border_title = f"{counted(len(skeleton.joints), 'joint')}, {counted(len(skeleton.end_sites), 'End Site')}"
        view = self.query_one(SkeletonView)
        view.border_title = f"{name}  {self.motion.fps:.4g} fps"
        modes = [self.renderer] + (["follow"] if self.follow else []) + (["trail"] if self.trail else [])
        view.border_subtitle = "  ".join(modes)

    # -- drawing
    def view_camera(self) -> Camera:
        if self.follow and self.motion.frame_count:
            return self.camera.following(self.points[self.frame, 0] + self.follow_offset)
        return self.camera

    def sync(self) -> None:
        """Show the current frame everywhere."""
        frame = self.frame
        points = self.points[frame] if self.motion.frame_count else np.zeros((len(self.scene.parents), 3))
        trail = None
        if self.trail and self.motion.frame_count:
            trail = trail_points(self.points[:, 0], frame, max(int(TRAIL_SECONDS * (self.motion.fps or 30)), 2))
        self.query_one(SkeletonView).show(Pose(points, self.view_camera(), self.selected, trail, playing=self.playback.playing))
        self.query_one(TransportBar).show(self.playback)
        self._show_selection(points)

    def _show_inspector(self, text: str) -> None:
        if text != self._inspector_text:
            self._inspector_text = text
            self.query_one(ChannelInspector).show_text(text)

    def _show_selection(self, points: np.ndarray) -> None:
        curves = self.query_one(ChannelCurves)
        if self.selected is None:
            self._show_inspector("Select a joint:\nup/down in the tree,\nor click one in the view.")
        else:
            self._show_inspector("\n".join(joint_report(self.motion, points, self.selected, self.frame)))
        plotted = (id(self.motion), self.selected)
        if plotted == self._plotted:
            curves.show_frame(self.frame)
            return
        self._plotted = plotted
        skeleton = self.motion.skeleton
        if self.selected is None:
            curves.show((), np.zeros((0, 0)), self.frame, "channel curves of the selected joint")
        elif self.selected < len(skeleton.joints) and skeleton.joints[self.selected].channels:
            curves.show(skeleton.joints[self.selected].channels, self.motion.joint_values(self.selected), self.frame)
        else:
            curves.show((), np.zeros((0, 0)), self.frame, "this point has no channels")

    def tick(self) -> None:
        if not self.playback.playing:
            return
        before = self.frame
        self.playback.update()
        if self.frame != before or not self.playback.playing:
            self.sync()

    def fit_camera(self) -> None:
        view = self.query_one(SkeletonView)
        viewport = viewport_for(self.renderer, max(view.size.width, 1), max(view.size.height, 1))
        step = max(1, self.motion.frame_count // FIT_SAMPLE_FRAMES)
        sample = self.points[::step]
        if self.follow:
            # Fit the body around its root, so the view is as big as the animal, not its path.
            fitted = fit(self.camera, sample - sample[:, :1], viewport)
            self.follow_offset = np.array(fitted.target)
            self.camera = fitted
        else:
            self.camera = fit(self.camera, sample, viewport)

    # -- selection
    def select_point(self, point: int | None) -> None:
        if point == self.selected:
            return
        self.selected = point
        self.query_one(JointTree).show_point(point)
        self.sync()

    def on_tree_node_highlighted(self, event: Tree.NodeHighlighted) -> None:
        if event.node.data is not None:
            self.select_point(event.node.data)

    def on_skeleton_view_point_clicked(self, event: SkeletonView.PointClicked) -> None:
        if event.point is not None:
            self.select_point(event.point)

    def on_skeleton_view_orbited(self, event: SkeletonView.Orbited) -> None:
        self.action_orbit(event.d_yaw, -event.d_pitch)

    def on_skeleton_view_zoomed(self, event: SkeletonView.Zoomed) -> None:
        self.action_zoom(event.factor)

    def on_skeleton_view_resized(self, event: SkeletonView.Resized) -> None:
        # A new shape needs a new fit unless the user has zoomed or panned by hand.
        if self.camera.zoom == 1.0 and self.camera.pan == (0.0, 0.0):
            self.fit_camera()
        self.sync()

    def on_scrubber_seek(self, event: Scrubber.Seek) -> None:
        self.playback.seek(event.frame)
        self.sync()

    async def on_button_pressed(self, event: Button.Pressed) -> None:
        actions = {f"vcr-{button_id}": action for button_id, _, action, _ in BUTTONS}
        action = actions.get(event.button.id or "")
        if action:
            event.stop()
            await self.run_action(action)

    # -- VCR (the actions are the shared ones of ui/vcr.py)
    def vcr_playback(self) -> Playback:
        return self.playback

    def vcr_show(self) -> None:
        self.sync()

    # -- camera actions
    def _camera(self, camera: Camera) -> None:
        self.camera = camera
        self.sync()

    def action_camera(self, preset: str) -> None:
        if preset in PRESETS:
            self.camera = self.camera.preset(preset)
            self.fit_camera()
            self.sync()

    def action_orbit(self, d_yaw: float, d_pitch: float) -> None:
        self._camera(self.camera.orbit(d_yaw, d_pitch))

    def action_zoom(self, factor: float) -> None:
        self._camera(self.camera.zoomed(factor))

    def action_pan(self, dx: float, dy: float) -> None:
        self._camera(self.camera.panned(dx, dy))

    def action_fit(self) -> None:
        self.fit_camera()
        self.sync()

    def action_follow(self) -> None:
        self.follow = not self.follow
        self.show_titles()
        self.fit_camera()
        self.sync()
        self.app.notify("Camera follows the root" if self.follow else "Camera fixed on the whole motion", timeout=2)

    def action_trail(self) -> None:
        self.trail = not self.trail
        self.show_titles()
        self.sync()

    def action_renderer(self, name: str) -> None:
        if name in RENDERERS:
            self.renderer = name
            self.show_titles()
            self.query_one(SkeletonView).set_renderer(name)
            self.query_one(ChannelCurves).set_renderer(name)
            self.sync()

    def action_next_renderer(self) -> None:
        self.action_renderer(RENDERERS[(RENDERERS.index(self.renderer) + 1) % len(RENDERERS)])
        self.app.notify(f"Renderer: {self.renderer}", timeout=2)

    # -- files and help
    def action_open(self) -> None:
        directory = self.motion.source.parent if self.motion.source else self.start_directory
        self.app.push_screen(OpenFileScreen(directory), self.load_motion)

    def load_motion(self, motion: Motion | None) -> None:
        if motion is None:
            return
        self._set_motion(motion)
        self.query_one(JointTree).set_skeleton(motion.skeleton)
        self.query_one(SkeletonView).set_scene(self.scene)
        self.show_titles()
        self.fit_camera()
        self.sync()
        if motion.source is not None:
            remember(motion.source)
        note = f"{counted(motion.frame_count, 'frame')}, {counted(len(motion.skeleton.joints), 'joint')}"
        self.show_warnings()
        self.app.notify(note, title=motion.source.name if motion.source else "Opened", timeout=3)

    async def action_quit(self) -> None:
        # Nothing in the player can be lost: quit without asking.
        self.app.exit()


class PlayerApp(ShellApp):
    """``tui-mocap play FILE`` and ``tui-mocap demo``."""

    CSS_PATH = "player.tcss"
    TITLE = "tui-mocap"

    def __init__(self, motion: Motion, renderer: str = "braille", clock: Callable[[], float] = time.monotonic,
                 autoplay: bool = True, follow: bool = False, start_directory: Path | None = None,
                 points: np.ndarray | None = None) -> None:
        super().__init__()
        self.player = PlayerScreen(motion, renderer, clock, autoplay, follow, start_directory, points)

    def get_default_screen(self) -> Screen:
        return self.player


def run_player(motion: Motion, renderer: str = "braille", points: np.ndarray | None = None) -> int:
    """Run the app until the user quits; the demo follows its horse along the path."""
    if motion.source is not None:
        remember(motion.source)  # files opened from the command line are recent files too
    PlayerApp(motion, renderer=renderer, follow=motion.source is None, points=points).run()
    return 0


__all__ = ["PlayerApp", "PlayerScreen", "run_player"]
