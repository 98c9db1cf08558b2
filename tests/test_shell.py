"""The shell the player, capture and mark-up screens share: one VCR controller, one go-to
dialog, one `?` list and one palette generated from the bindings, a side panel the user
can resize, names that are never cut at the end, and footers that read at 80 columns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from capture_app import FakeClock, make_app, settle
from markup_projects import horse_project
from textual.app import App
from textual.widgets import Input
from videos import write_video

from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.motion import Motion
from tui_mocap.project import open_or_create
from tui_mocap.skeleton import EndSite, Joint, Skeleton
from tui_mocap.synthetic import trotting_horse
from tui_mocap.ui.capture import CaptureApp
from tui_mocap.ui.capture.screen import CaptureScreen
from tui_mocap.ui.dialogs import GotoFrameScreen, HelpScreen
from tui_mocap.ui.keys import FittingFooter, screen_bindings, title_of
from tui_mocap.ui.markup import MarkupApp
from tui_mocap.ui.names import elide_middle
from tui_mocap.ui.player import PlayerApp
from tui_mocap.video.source import open_source

SCREENS = ["player", "capture", "markup"]


@pytest.fixture(autouse=True)
def private_settings(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TUI_MOCAP_RECENT", str(tmp_path / "recent.json"))
    monkeypatch.setenv("TUI_MOCAP_TEMPLATES", str(tmp_path / "templates"))


@dataclass
class Subject:
    """One app, how to read its frame, and the keys that step frames on its screen."""

    app: App
    frame: Callable[[], int]
    frame_count: int
    step_keys: dict[int, str]
    notes: list[str]

    async def ready(self, pilot) -> None:
        await pilot.pause()
        if isinstance(self.app.screen, CaptureScreen):
            await settle(pilot)

    @property
    def screen(self):
        return self.app.screen


ARROWS = {1: "right", -1: "left", 10: "shift+right", -10: "shift+left"}
BESIDE_A_CURSOR = {1: "full_stop", -1: "comma", 10: "greater_than_sign", -10: "less_than_sign"}


def subject(kind: str, tmp_path: Path, motion: Motion | None = None) -> Subject:
    if kind == "player":
        app: App = PlayerApp(motion or trotting_horse(), clock=FakeClock(), autoplay=False)
        result = Subject(app, lambda: app.player.frame, app.player.motion.frame_count, ARROWS, [])
    elif kind == "capture":
        app = make_app(tmp_path, count=24)
        result = Subject(app, lambda: app.screen.playback.frame, 24, ARROWS, [])
    else:
        folder, _ = horse_project(tmp_path, count=14)
        session = MarkupSession.open(folder)
        session.apply_template("horse")
        app = MarkupApp(session, clock=FakeClock())
        result = Subject(app, lambda: session.frame, 14, BESIDE_A_CURSOR, [])
    original = app.notify

    def notify(message: str, **options: object) -> None:
        result.notes.append(message)
        original(message, **options)

    app.notify = notify  # type: ignore[method-assign]
    return result


# (key or step, frame expected afterwards or None, message expected or None)
VCR_SCRIPT: list[tuple[object, object, str | None]] = [
    (1, 1, None), (10, 11, None), (-1, 10, None), (-10, 0, None),
    ("G", "last", None), ("g", 0, None), ("end", "last", None), ("home", 0, None),
    ("right_square_bracket", 0, "Speed 1.5x"), ("left_square_bracket", 0, "Speed 1x"),
    ("left_square_bracket", 0, "Speed 0.5x"),
    ("l", 0, "Loop off: playing stops at the end"), (-1, 0, None),  # without loop a step clamps
    ("l", 0, "Loop on"), (-1, "last", None),  # with loop it wraps
    ("r", "last", "Playing direction: reverse"), ("r", "last", "Playing direction: forward"),
    ("s", 0, None),
]


def _run_script(kind: str) -> Callable[[Path], object]:
    async def run(tmp_path: Path) -> list[tuple[object, int, list[str]]]:
        s = subject(kind, tmp_path)
        seen = []
        async with s.app.run_test(size=(100, 30)) as pilot:
            await s.ready(pilot)
            for key, frame, message in VCR_SCRIPT:
                s.notes.clear()
                await pilot.press(s.step_keys[key] if isinstance(key, int) else key)
                await pilot.pause()
                expected = s.frame_count - 1 if frame == "last" else frame
                assert s.frame() == expected, (kind, key)
                notes = [note for note in s.notes if note.startswith(("Speed", "Loop", "Playing"))]
                assert notes == ([message] if message else []), (kind, key)
                seen.append((key, s.frame(), notes))
            await s.ready(pilot)
        return seen

    return run


@pytest.mark.parametrize("kind", SCREENS)
async def test_one_vcr_controller_same_key_same_message_same_frame(kind: str, tmp_path: Path) -> None:
    await _run_script(kind)(tmp_path)


@pytest.mark.parametrize("kind", SCREENS)
async def test_space_plays_and_pauses_on_every_screen(kind: str, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(100, 30)) as pilot:
        await s.ready(pilot)
        await pilot.press("space")
        assert s.screen.vcr_playback().playing
        await pilot.press("space")
        assert not s.screen.vcr_playback().playing
        await s.ready(pilot)


@pytest.mark.parametrize("kind", SCREENS)
async def test_one_go_to_dialog_counts_from_one(kind: str, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(80, 24)) as pilot:
        await s.ready(pilot)
        await pilot.press("colon")
        dialog = s.app.screen
        assert isinstance(dialog, GotoFrameScreen)
        assert f"Go to frame (1-{s.frame_count}), now Frame 1/{s.frame_count}:" in str(dialog.query_one("Label").render())
        dialog.query_one(Input).value = str(s.frame_count + 1)
        await pilot.press("enter")
        assert s.app.screen is dialog  # out of range: says so and stays
        assert f"type a number from 1 to {s.frame_count}" in str(dialog.query_one("#problem").render())
        dialog.query_one(Input).value = "7"
        await pilot.press("enter")
        await pilot.pause()
        assert s.frame() == 6 and not isinstance(s.app.screen, GotoFrameScreen)
        await pilot.press("colon", "escape")
        await pilot.pause()
        assert s.frame() == 6
        await s.ready(pilot)


@pytest.mark.parametrize("kind", SCREENS)
async def test_question_mark_lists_every_binding_of_the_screen(kind: str, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(120, 40)) as pilot:
        await s.ready(pilot)
        screen = s.screen
        await pilot.press("question_mark")
        help_screen = s.app.screen
        assert isinstance(help_screen, HelpScreen)
        shown = help_screen.text
        bindings = screen_bindings(screen)
        assert len(bindings) >= 20
        for binding, _ in bindings:
            assert title_of(binding) in shown, binding
        assert "ctrl+p" in shown
        await pilot.press("escape")
        await pilot.pause()
        assert s.app.screen is screen
        await s.ready(pilot)


@pytest.mark.parametrize("kind", SCREENS)
async def test_question_mark_at_80_columns_wraps_long_sentences_instead_of_cutting_them(kind: str, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(80, 24)) as pilot:
        await s.ready(pilot)
        await pilot.press("question_mark")
        await pilot.pause()
        text = s.app.screen.query_one("#help-text")
        assert text.size.width <= 80
        painted = widget_lines(text, text.virtual_size.height)
        assert all(len(line.rstrip()) <= text.size.width for line in painted)
        words = set(" ".join(painted).split())
        key_column = max(len(keys) for keys, _ in s.app.screen.rows)
        longest = max(s.app.screen.rows, key=lambda row: len(row[1]))
        assert key_column + 2 + len(longest[1]) > text.size.width  # a row that does not fit on one line...
        assert set(longest[1].split()) <= words  # ...reads in full, every word whole


@pytest.mark.parametrize("kind", SCREENS)
async def test_the_palette_reaches_every_action_of_the_screen(kind: str, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(100, 30)) as pilot:
        await s.ready(pilot)
        screen = s.screen
        commands = {c.title: c for c in s.app.get_system_commands(screen)}
        for binding, _ in screen_bindings(screen):
            if screen.check_action(binding.action.split("(")[0], ()) is not False:
                assert title_of(binding) in commands, binding
        assert commands["Go to frame..."].help == "key: :"
        titles = [c.title for c in s.app.get_system_commands(screen)]
        assert len(titles) == len(set(titles))
        assert [t for t in titles if t.lower().startswith("quit")] == [title_of(screen_binding(screen, "q"))]  # ours alone
        commands["Last frame"].callback()
        await pilot.pause()
        assert s.frame() == s.frame_count - 1
        await s.ready(pilot)


def screen_binding(screen, key: str):
    return next(b for b, _ in screen_bindings(screen) if key in b.key.split(","))


def long_named_motion() -> Motion:
    """A joint and its End Site whose names differ only at the end, deep in a chain."""
    names = ["Armature", "DEF_BN_Root", "DEF_BN_Head_01", "DEF_BN_Eye_Lower_Lid_03"]
    joints = [Joint(name, index - 1, np.array([0.0, 1.0, 0.0]), ("Xrotation", "Yrotation", "Zrotation"))
              for index, name in enumerate(names)]
    skeleton = Skeleton(joints, [EndSite(3, np.array([0.0, 0.5, 0.0]))])  # named DEF_BN_Eye_Lower_Lid_03_End
    return Motion(skeleton, np.zeros((12, 12)), 1 / 30)


async def test_the_player_tree_keeps_name_ends_and_the_inspector_shows_the_whole_name(tmp_path: Path) -> None:
    s = subject("player", tmp_path, long_named_motion())
    async with s.app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        screen = s.app.player
        screen.side_chosen = 24  # narrow enough that both names must be shortened
        screen.apply_side_width()
        await pilot.pause()
        tree = screen.query_one("#joints")
        eye, site = [line.rstrip() for line in widget_lines(tree, 5)[3:]]
        assert "…" in eye and "…" in site and eye != site
        assert eye.endswith("Lid_03") and site.endswith("_03_End")
        tree.hover_line = 4  # the mouse over the End Site's line shows its whole name
        assert tree.tooltip == "DEF_BN_Eye_Lower_Lid_03_End"
        tree.hover_line = 0
        assert tree.tooltip is None
        screen.select_point(4)
        await pilot.pause()
        name_and_parent = "".join(line.strip() for line in widget_lines(screen.query_one("#inspector"), 3))
        assert name_and_parent.startswith("DEF_BN_Eye_Lower_Lid_03_Endparent")  # folded over two lines


def widget_lines(widget, count: int) -> list[str]:
    """The first ``count`` lines a widget paints, as plain text."""
    return ["".join(segment.text for segment in widget.render_line(y)) for y in range(count)]


async def test_the_markup_inspector_folds_a_long_name_the_tree_elides(tmp_path: Path) -> None:
    s = subject("markup", tmp_path)
    async with s.app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        screen = s.screen
        long_name = "left_fore_fetlock_of_the_near_side_horse"
        screen.session.select_joint(screen.session.skeleton.index("left_fore_fetlock"))
        screen.session.rename(long_name)
        screen.redraw()
        await pilot.pause()
        tree = screen.query_one("#tree")
        lines = widget_lines(tree, 30)
        assert not any(long_name in line for line in lines) and any("…_side_horse" in line for line in lines)
        tree.hover_line = int(tree.scroll_y) + next(y for y, line in enumerate(lines) if "_side_horse" in line)
        assert tree.tooltip == long_name  # the mouse over the shortened name shows it whole
        inspector = "".join(line.strip("│ ") for line in widget_lines(screen.query_one("#inspector"), 6))
        assert long_name in inspector.replace("joint", "", 1).replace(" ", "")


@pytest.mark.parametrize("kind", ["player", "markup"])
async def test_the_side_panel_widens_with_the_terminal_and_with_braces(kind: str, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        side = s.screen.query_one("#side")
        assert side.size.width == 32
        await pilot.press("right_curly_bracket", "right_curly_bracket")
        await pilot.pause()
        assert side.size.width == 40
        assert s.notes[-1] == "Side panel 40 columns"
        await pilot.press("left_curly_bracket")
        await pilot.pause()
        assert side.size.width == 36
        await pilot.press(*["right_curly_bracket"] * 10)  # never more than half the terminal
        await pilot.pause()
        assert side.size.width == 40
    s = subject(kind, tmp_path / "wide")
    async with s.app.run_test(size=(160, 40)) as pilot:
        await pilot.pause()
        assert s.screen.query_one("#side").size.width == 48


@pytest.mark.parametrize("kind", SCREENS)
@pytest.mark.parametrize("width", [60, 80, 120])
async def test_every_footer_key_reads_in_full(kind: str, width: int, tmp_path: Path) -> None:
    s = subject(kind, tmp_path)
    async with s.app.run_test(size=(width, 24)) as pilot:
        await s.ready(pilot)
        await pilot.pause()
        footer = s.screen.query_one(FittingFooter)
        keys = [key for key in footer.children if hasattr(key, "key_display")]
        palette = [key for key in keys if key.has_class("-command-palette")]
        assert len(palette) == 1 and "palette" in str(palette[0].render())
        assert len(keys) >= 6
        for key in keys:
            assert key.region.right <= width and key.size.width == len(str(key.render())), str(key.render())
            assert key is palette[0] or key.region.right <= palette[0].region.x
        line = s.app.export_screenshot()
        assert "palettee" not in line
        await s.ready(pilot)


async def test_the_capture_header_shows_the_project_name_in_full_at_80_columns(tmp_path: Path) -> None:
    video = write_video(tmp_path / "a_very_long_name_for_a_clip_of_a_horse_trotting_left_to_right.avi", count=5)
    source = open_source(video)
    app = CaptureApp(source, open_or_create(tmp_path / "trot_session_from_the_left.mocap", source.info), FakeClock())
    async with app.run_test(size=(80, 24)) as pilot:
        await settle(pilot)
        header = str(app.screen.query_one("#info").render()).rstrip()
        assert header.startswith("trot_session_from_the_left.mocap  ← a_very")
        assert header.endswith("left_to_right.avi") and "…" in header and len(header) <= 78
        await pilot.resize_terminal(160, 30)
        await settle(pilot)
        header = str(app.screen.query_one("#info").render())
        assert "← a_very_long_name_for_a_clip_of_a_horse_trotting_left_to_right.avi  96x64  10 fps" in header
        await settle(pilot)


def test_elide_middle_keeps_the_end_that_tells_names_apart() -> None:
    joint, site = elide_middle("DEF_BN_Eye_L_03", 10), elide_middle("DEF_BN_Eye_L_03_End", 10)
    assert joint != site and site.endswith("_End") and len(site) == 10


async def test_the_apps_own_keys_are_in_the_help_and_palette_of_the_screens_they_serve(tmp_path: Path) -> None:
    from tui_mocap.ui.annotate import AnnotateApp

    video = write_video(tmp_path / "clip.avi", count=6)
    source = open_source(video)
    app = AnnotateApp(source, open_or_create(tmp_path / "clip.mocap", source.info), FakeClock())
    mark_up = "Mark up the skeleton on the grabbed frames"
    async with app.run_test(size=(100, 30)) as pilot:
        await settle(pilot)
        commands = {c.title: c for c in app.get_system_commands(app.screen)}
        assert commands[mark_up].help == "key: m"
        await pilot.press("question_mark")
        assert mark_up in app.screen.text
        await pilot.press("escape", "c")
        await settle(pilot)
        commands[mark_up].callback()  # runs the app's action, as the key does
        await pilot.pause()
        await pilot.pause()
        assert type(app.screen).__name__ == "MarkupScreen"
        assert mark_up not in {c.title for c in app.get_system_commands(app.screen)}
