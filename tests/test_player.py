"""The player driven by keys, buttons and the mouse, with a clock the tests move by hand."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from textual import events

from tui_mocap import save
from tui_mocap.synthetic import trotting_horse
from tui_mocap.ui.joint_tree import JointTree
from tui_mocap.ui.keys import title_of
from tui_mocap.ui.player import PlayerApp, PlayerScreen
from tui_mocap.ui.skeleton_view import SkeletonView
from tui_mocap.ui.transport import Scrubber, frame_at

FRAMES, FPS = 96, 30.0  # the demo horse


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Harness:
    """An app on the demo horse, its screen, its clock and the notifications it showed."""

    def __init__(self, **options: object) -> None:
        self.clock = Clock()
        self.app = PlayerApp(trotting_horse(), clock=self.clock, autoplay=False, **options)
        self.notes: list[tuple[str, str]] = []
        original = self.app.notify

        def notify(message: str, *, title: str = "", severity: str = "information", **rest: object) -> None:
            self.notes.append((severity, message))
            original(message, title=title, severity=severity, **rest)

        self.app.notify = notify  # type: ignore[method-assign]

    @property
    def screen(self) -> PlayerScreen:
        return self.app.player

    def advance(self, seconds: float) -> int:
        """Move the clock and let the player look at it, as its timer does."""
        self.clock.now += seconds
        self.screen.tick()
        return self.screen.frame

    def status(self) -> str:
        return str(self.app.player.query_one("#status").render())


@pytest.fixture(autouse=True)
def private_recent_list(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    store = tmp_path / "config" / "recent.json"
    monkeypatch.setenv("TUI_MOCAP_RECENT", str(store))
    return store


async def test_space_plays_in_real_time_and_pauses() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("space")
        assert h.screen.playback.playing
        assert h.advance(1.0) == 30  # one second at 30 fps
        assert h.advance(0.5) == 45
        await pilot.press("space")
        assert not h.screen.playback.playing
        assert h.advance(10.0) == 45  # paused: the clock no longer moves the frame
        await pilot.pause()
        assert "Frame 46/96" in h.status() and "paused" in h.status()


async def test_steps_move_exact_frames_and_wrap_when_looping() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("right")
        assert h.screen.frame == 1
        await pilot.press("shift+right")
        assert h.screen.frame == 11
        await pilot.press("left", "shift+left")
        assert h.screen.frame == 0
        await pilot.press("left")
        assert h.screen.frame == FRAMES - 1  # looping: one back from the first is the last
        await pilot.press("right")
        assert h.screen.frame == 0
        await pilot.pause()
        assert "Frame 1/96" in h.status()


async def test_first_and_last_by_every_key() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        for last_key, first_key in (("G", "g"), ("end", "home")):
            await pilot.press(last_key)
            assert h.screen.frame == FRAMES - 1
            await pilot.press(first_key)
            assert h.screen.frame == 0


async def test_reverse_plays_backwards_and_wraps() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("shift+right", "space")
        h.advance(0.2)
        assert h.screen.frame == 16
        await pilot.press("r")
        assert h.screen.playback.direction == -1
        assert h.advance(0.5) == 1
        assert h.advance(0.1) == FRAMES - 2  # wrapped past the first frame
        await pilot.pause()
        assert "rev" in h.status() and "playing" in h.status()


async def test_speed_steps_scale_the_clock() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("right_square_bracket", "right_square_bracket")
        assert h.screen.playback.speed == 2.0
        await pilot.press("space")
        assert h.advance(1.0) == 60
        await pilot.press("left_square_bracket", "left_square_bracket", "left_square_bracket")
        assert h.screen.playback.speed == 0.5
        assert h.advance(1.0) == 75
        for _ in range(10):
            await pilot.press("left_square_bracket")
        assert h.screen.playback.speed == 0.1  # the slowest
        await pilot.pause()
        assert "0.1x" in h.status()


async def test_without_loop_playback_stops_on_the_last_frame() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("l")
        assert not h.screen.playback.loop
        await pilot.press("G", "left", "left", "space")
        assert h.advance(10.0) == FRAMES - 1
        assert not h.screen.playback.playing
        await pilot.press("space")  # playing again from the end starts over
        assert h.screen.frame == 0 and h.screen.playback.playing
        await pilot.press("s")  # stop rewinds
        assert h.screen.frame == 0 and not h.screen.playback.playing
        await pilot.pause()
        assert "once" in h.status()


async def test_go_to_frame_counts_from_one_and_refuses_nonsense() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("colon")
        await pilot.press("9", "9", "9", "enter")  # replaces the selected current frame; beyond the last
        assert "frame 999 is outside 1..96" in str(h.app.screen.query_one("#problem").render())
        await pilot.press("backspace", "backspace", "backspace", "4", "2", "enter")
        await pilot.pause()
        assert h.screen.frame == 41
        assert "Frame 42/96" in h.status()
        await pilot.press("colon", "escape")
        await pilot.pause()
        assert h.screen.frame == 41 and h.app.screen is h.screen


async def test_buttons_run_the_same_actions() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()  # let the first layout finish, or the first click lands nowhere
        await pilot.click("#vcr-forward")
        await pilot.click("#vcr-forward")
        assert h.screen.frame == 2
        await pilot.click("#vcr-back")
        assert h.screen.frame == 1
        await pilot.click("#vcr-last")
        assert h.screen.frame == FRAMES - 1
        await pilot.click("#vcr-first")
        assert h.screen.frame == 0
        await pilot.click("#vcr-play-backward")
        assert h.screen.playback.playing and h.screen.playback.direction == -1
        await pilot.click("#vcr-play-forward")
        assert h.screen.playback.direction == 1
        await pilot.click("#vcr-pause")
        assert not h.screen.playback.playing
        await pilot.click("#vcr-faster")
        assert h.screen.playback.speed == 1.5
        await pilot.click("#vcr-slower")
        assert h.screen.playback.speed == 1.0
        await pilot.click("#vcr-loop")
        assert not h.screen.playback.loop


async def test_clicking_the_scrubber_seeks() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 40)) as pilot:
        scrubber = h.screen.query_one(Scrubber)
        width = scrubber.size.width
        await pilot.click(Scrubber, offset=(width - 1, 0))
        assert h.screen.frame == FRAMES - 1
        await pilot.click(Scrubber, offset=(width // 2, 0))
        assert h.screen.frame == frame_at(width // 2, FRAMES, width)
        await pilot.pause()
        assert f"Frame {h.screen.frame + 1}/96" in h.status()


async def test_clicking_near_a_joint_selects_it_in_the_tree() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        view = h.screen.query_one(SkeletonView)
        names = h.screen.motion.skeleton.point_names
        target = names.index("poll_End")
        column, row = view.cells[target]
        await pilot.click(SkeletonView, offset=(int(column) + 1, int(row) + 1))  # +1: the border
        assert h.screen.selected == target
        assert h.screen.query_one(JointTree).cursor_node.data == target
        inspector = h.screen.query_one("#inspector").raster.plain()
        assert "poll_End" in inspector and "parent  poll" in inspector
        await pilot.click(SkeletonView, offset=(1, 1))  # empty corner: selection stays
        assert h.screen.selected == target


async def test_tree_cursor_selects_and_highlights_the_subtree() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 40)) as pilot:
        await pilot.press("down")  # the cursor enters the tree at the root
        assert h.screen.selected == 0
        await pilot.press("down")
        await pilot.pause()
        selected = h.screen.selected
        assert selected is not None and h.screen.motion.skeleton.point_names[selected] == "spine"
        roles = {role for row in h.screen.query_one(SkeletonView).raster.spans for _, _, role in row}
        assert {"selected", "subtree", "bone"} <= roles
        inspector = h.screen.query_one("#inspector").raster.plain()
        assert "OFFSET  45 4 0" in inspector and "Zrot" in inspector


async def test_camera_keys_presets_orbit_zoom_pan_and_follow() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("2")
        assert (h.screen.camera.yaw, h.screen.camera.pitch) == (-90.0, 0.0)
        await pilot.press("3")
        assert h.screen.camera.pitch == 90.0
        await pilot.press("1", "d", "w")
        assert (h.screen.camera.yaw, h.screen.camera.pitch) == (15.0, 15.0)
        await pilot.press("plus", "plus", "minus")
        assert h.screen.camera.zoom == pytest.approx(1.25)
        await pilot.press("A")  # the camera moves left
        assert h.screen.camera.pan[0] < 0
        await pilot.press("0")
        assert h.screen.camera.zoom == 1.0 and h.screen.camera.pan == (0.0, 0.0)
        before = h.screen.view_camera().target
        await pilot.press("f", "G")
        root = h.screen.points[FRAMES - 1, 0]
        assert h.screen.follow
        assert np.allclose(np.array(h.screen.view_camera().target) - h.screen.follow_offset, root)
        assert h.screen.view_camera().target != before


async def test_renderers_switch_and_draw() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        view = h.screen.query_one(SkeletonView)
        await pilot.press("v")
        await pilot.pause()
        assert view.renderer == "ascii"
        text = "".join(view.raster.lines)
        assert text.strip() and all(ord(c) < 128 for c in text)
        await pilot.press("v")
        await pilot.pause()
        assert view.renderer == "matplotlib" and len(view._picture_strips) == view.size.height
        assert view.render_line(0) is view._picture_strips[0]
        await pilot.press("space")  # while playing, braille keeps the output small
        await pilot.pause()
        assert view.render_line(0) is not view._picture_strips[0] and view.raster.lines
        await pilot.press("space")
        await pilot.pause()
        assert view.render_line(0) is view._picture_strips[0]
        await pilot.press("v")
        assert view.renderer == "braille"


async def test_resizing_mid_playback_redraws_at_the_new_size() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 40)) as pilot:
        await pilot.press("space")
        h.advance(0.5)
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        h.advance(0.5)
        await pilot.pause()
        view = h.screen.query_one(SkeletonView)
        assert view.raster.width == view.size.width and len(view.raster.lines) == view.size.height
        assert h.screen.frame == 30
        await pilot.resize_terminal(250, 70)
        await pilot.pause()
        assert view.raster.width == view.size.width > 150


async def test_opening_a_bad_file_keeps_the_motion_and_a_good_one_replaces_it(tmp_path: Path, private_recent_list: Path) -> None:
    broken = tmp_path / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT hip\n{\n  OFFSET 0 zero 0\n")
    good = tmp_path / "short.bvh"
    save(trotting_horse(frames=5), good)
    h = Harness(start_directory=tmp_path)
    async with h.app.run_test(size=(100, 30)) as pilot:
        await pilot.press("o")
        await pilot.pause()
        path_input = h.app.screen.query_one("#open-path")
        path_input.value = str(broken)
        await pilot.press("enter")
        await pilot.pause()
        severity, message = h.notes[-1]
        assert severity == "error" and message.startswith(f"{broken}:4:")
        assert h.screen.motion.frame_count == FRAMES  # the current motion stays
        assert h.app.screen is not h.screen  # and the browser stays open to try again
        path_input.value = str(good)
        await pilot.press("enter")
        await pilot.pause()
        assert h.app.screen is h.screen
        assert h.screen.motion.frame_count == 5
        assert "Frame 1/5" in h.status()
        assert json.loads(private_recent_list.read_text())["files"][0] == str(good.resolve())
        await pilot.press("o")
        await pilot.pause()
        assert str(good.resolve()) in [str(o.prompt) for o in h.app.screen.query_one("#open-recent").options]


async def test_file_browser_lists_only_motion_files(tmp_path: Path) -> None:
    (tmp_path / "walk.bvh").write_text("")
    (tmp_path / "notes.txt").write_text("")
    (tmp_path / "labels.csv").write_text("")  # 2D labels need a skeleton named on the command line
    (tmp_path / "takes").mkdir()
    h = Harness(start_directory=tmp_path)
    async with h.app.run_test(size=(100, 30)) as pilot:
        await pilot.press("o")
        await pilot.pause(0.2)
        tree = h.app.screen.query_one("#open-tree")
        shown = sorted(str(node.label) for node in tree.root.children)
        assert shown == ["takes", "walk.bvh"]


async def test_help_lists_every_key_and_the_palette_every_action() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 60)) as pilot:
        await pilot.press("question_mark")
        await pilot.pause()
        text = h.app.screen.text
        for binding in PlayerScreen.BINDINGS:
            assert title_of(binding) in text
        await pilot.press("escape")
        commands = {c.title for c in h.app.get_system_commands(h.screen)}
        assert {title_of(b) for b in PlayerScreen.BINDINGS} <= commands
        assert {"Play forwards", "Play backwards", "Renderer: matplotlib"} <= commands
        titles = [c.title for c in h.app.get_system_commands(h.screen)]
        assert len(titles) == len(set(titles))  # Textual's own Keys and Quit give way to the player's


async def test_palette_commands_run_their_actions() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        command = next(c for c in h.app.get_system_commands(h.screen) if c.title == "Last frame")
        command.callback()
        await pilot.pause()
        assert h.screen.frame == FRAMES - 1


async def test_q_quits_without_asking() -> None:
    h = Harness()
    async with h.app.run_test() as pilot:
        await pilot.press("q")
        await pilot.pause()
        assert h.app.return_code == 0


async def test_dragging_the_view_orbits_and_the_wheel_zooms() -> None:
    h = Harness()
    async with h.app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        await pilot.mouse_down(SkeletonView, offset=(10, 10))
        await pilot.hover(SkeletonView, offset=(15, 8))
        await pilot.mouse_up(SkeletonView, offset=(15, 8))
        assert h.screen.camera.yaw == 20.0  # 5 columns at 4 degrees
        assert h.screen.camera.pitch == 12.0  # 2 rows up at 6 degrees
        assert h.screen.selected is None  # a drag is not a click
        view = h.screen.query_one(SkeletonView)
        view.post_message(events.MouseScrollUp(view, 5, 5, 0, -1, 0, False, False, False))
        await pilot.pause()
        assert h.screen.camera.zoom == pytest.approx(1.15)
        view.post_message(events.MouseScrollDown(view, 5, 5, 0, 1, 0, False, False, False))
        await pilot.pause()
        assert h.screen.camera.zoom == pytest.approx(1.0)


@pytest.mark.parametrize("frames", [0, 1])
async def test_empty_and_single_frame_motions_take_every_key(frames: int) -> None:
    from tui_mocap.motion import Motion

    horse = trotting_horse(frames=3)
    motion = Motion(horse.skeleton, horse.values[:frames], horse.frame_time)
    app = PlayerApp(motion, clock=Clock(), autoplay=True)
    async with app.run_test() as pilot:
        await pilot.pause()
        assert not app.player.playback.playing  # a still pose does not claim to play
        await pilot.press("space")
        assert not app.player.playback.playing
        await pilot.press("space", "right", "shift+left", "G", "g", "r", "l", "s", "down", "down", "2", "f", "t")
        for _ in range(3):
            await pilot.press("v")
        await pilot.pause()
        status = str(app.player.query_one("#status").render())
        assert f"Frame {min(frames, 1)}/{frames}" in status
        assert "paused" in status


async def test_letters_typed_in_a_dialog_are_text_not_keys(tmp_path: Path) -> None:
    h = Harness(start_directory=tmp_path)
    async with h.app.run_test(size=(100, 30)) as pilot:
        await pilot.press("o")
        await pilot.pause()
        await pilot.press("r", "l", "q", "space", "g")
        path_input = h.app.screen.query_one("#open-path")
        assert path_input.value.endswith("rlq g")
        assert h.screen.playback.loop and h.screen.playback.direction == 1 and h.app.return_code is None
        await pilot.press("escape")
        await pilot.pause()
        assert h.app.screen is h.screen


async def test_a_file_from_the_command_line_shows_its_warnings() -> None:
    motion = trotting_horse(frames=5)
    motion.warnings.append("line 2: the root is written JOINT, read as ROOT")
    h = Harness()
    h.app.player._set_motion(motion)
    async with h.app.run_test() as pilot:
        for _ in range(40):  # shown once the screen is up, which a loaded machine takes longer to reach
            await pilot.pause(0.05)
            if h.notes:
                break
        assert ("warning", "line 2: the root is written JOINT, read as ROOT") in h.notes


async def test_a_file_opened_while_playing_plays_with_the_same_speed_and_loop(tmp_path: Path) -> None:
    good = tmp_path / "short.bvh"
    save(trotting_horse(frames=50), good)
    h = Harness(start_directory=tmp_path)
    async with h.app.run_test(size=(100, 30)) as pilot:
        await pilot.press("right_square_bracket", "l", "space")
        assert h.screen.playback.playing
        await pilot.press("o")
        await pilot.pause()
        h.app.screen.query_one("#open-path").value = str(good)
        await pilot.press("enter")
        await pilot.pause()
        playback = h.screen.playback
        assert playback.frame_count == 50 and playback.frame == 0
        assert playback.playing and playback.speed == 1.5 and not playback.loop
        assert h.advance(1.0) == 45  # 1.5x of 30 fps


@pytest.mark.parametrize("key, says", [("o", "Esc cancels"), ("colon", "Esc to cancel")])
async def test_dialogs_say_how_to_leave_them_at_80x24(key: str, says: str) -> None:
    h = Harness()
    async with h.app.run_test(size=(80, 24)) as pilot:
        await pilot.press(key)
        await pilot.pause()
        shown = h.app.export_screenshot().replace("&#160;", " ")
        assert says in shown


async def test_the_whole_status_shows_on_long_files() -> None:
    from tui_mocap.motion import Motion

    horse = trotting_horse(frames=3)
    motion = Motion(horse.skeleton, np.repeat(horse.values, 4000, axis=0), 1 / 120)
    app = PlayerApp(motion, clock=Clock(), autoplay=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("G", "left_square_bracket", "left_square_bracket", "l", "r")
        app.player.playback.playing = True
        app.player.sync()
        await pilot.pause()
        status = app.player.query_one("#status")
        text = str(status.render())
        assert text == "Frame 12000/12000  01:39.992  0.25x rev  playing  once"
        assert status.content_size.width >= len(text)


async def test_counts_in_the_tree_title_and_open_note_are_in_words(tmp_path: Path) -> None:
    from tui_mocap.motion import Motion
    from tui_mocap.skeleton import EndSite, Joint, Skeleton

    skeleton = Skeleton([Joint("root", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition"))],
                        [EndSite(0, np.array([0.0, 1.0, 0.0]))])
    single = tmp_path / "stick.bvh"
    save(Motion(skeleton, np.zeros((1, 3))), single)
    h = Harness(start_directory=tmp_path)
    async with h.app.run_test(size=(100, 30)) as pilot:
        await pilot.press("o")
        await pilot.pause()
        h.app.screen.query_one("#open-path").value = str(single)
        await pilot.press("enter")
        await pilot.pause()
        assert h.screen.query_one(JointTree).border_title == "1 joint, 1 End Site"
        assert ("information", "1 frame, 1 joint") in h.notes


async def test_a_typed_relative_path_is_in_the_folder_shown(tmp_path: Path) -> None:
    (tmp_path / "takes").mkdir()
    save(trotting_horse(frames=7), tmp_path / "takes" / "short.bvh")
    h = Harness(start_directory=tmp_path)
    async with h.app.run_test(size=(100, 30)) as pilot:
        await pilot.press("o")
        await pilot.pause()
        path_input = h.app.screen.query_one("#open-path")
        path_input.value = "takes"
        await pilot.press("enter")
        await pilot.pause()
        assert path_input.value == f"{(tmp_path / 'takes').resolve()}/"
        assert path_input.cursor_position == len(path_input.value)  # typing goes on at the end
        path_input.value = "short.bvh"
        await pilot.press("enter")
        await pilot.pause()
        assert h.screen.motion.frame_count == 7
