"""SVG snapshots of the mark-up screen (a horse marked on two frames, no toasts)."""

from __future__ import annotations

from pathlib import Path

from markup_projects import horse_project

from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.ui.markup import MarkupApp


def marked_horse(tmp_path: Path) -> MarkupApp:
    """Frame 1 fully marked, frame 2 half marked and flagged, frame 3 a keyframe."""
    folder, truth = horse_project(tmp_path, count=6)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    joints = len(session.skeleton.joints)
    for frame, count in ((0, joints), (1, joints // 2), (2, joints)):
        session.select_frame(frame)
        for joint in range(count):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    session.toggle_keyframe()
    session.markup.review[1, 3] = True
    session.select_frame(0)
    session.select_joint(session.skeleton.index("left_fore_knee"))
    return MarkupApp(session)


async def settle_depth_check(pilot) -> None:
    """Wait for the 3D check's whole-clip solve, so the picture does not depend on timing."""
    screen = pilot.app.screen
    for _ in range(100):
        await pilot.pause(0.05)
        pending = screen._solve_timer is not None and screen._solved_for != screen._fingerprint()
        if not pending and not any(w.group == "depth-check" and not w.is_finished for w in pilot.app.workers):
            break
    await pilot.pause()


async def _quiet(pilot) -> None:
    await settle_depth_check(pilot)
    pilot.app.clear_notifications()
    await pilot.pause()


async def _zoomed(pilot) -> None:
    await pilot.press("z", "z", "up", "up")
    await _quiet(pilot)


def test_markup_screen_100x30(snap_compare, tmp_path: Path) -> None:
    assert snap_compare(marked_horse(tmp_path), terminal_size=(100, 30), run_before=_quiet)


def test_markup_screen_80x24(snap_compare, tmp_path: Path) -> None:
    assert snap_compare(marked_horse(tmp_path), terminal_size=(80, 24), run_before=_quiet)


def test_markup_screen_zoomed_4x_around_the_cursor(snap_compare, tmp_path: Path) -> None:
    assert snap_compare(marked_horse(tmp_path), terminal_size=(100, 30), run_before=_zoomed)


async def _top_view(pilot) -> None:
    await pilot.press("O")
    await _quiet(pilot)


def test_markup_screen_with_the_3d_check_from_above_120x36(snap_compare, tmp_path: Path) -> None:
    assert snap_compare(marked_horse(tmp_path), terminal_size=(120, 36), run_before=_top_view)
