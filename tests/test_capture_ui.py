import json
from pathlib import Path

import cv2
from capture_app import make_app, run_async, screen_of, settle
from textual.widgets import Input
from videos import digest, sequential_digests, synthetic_frame, write_video

from tui_mocap.project import load_project
from tui_mocap.ui.capture.grab_dialogs import ConfirmScreen, GrabRangeScreen
from tui_mocap.ui.dialogs import GotoFrameScreen, HelpScreen
from tui_mocap.ui.halfblock_picture import HalfBlockPicture
from tui_mocap.ui.capture.scrubber import RangeScrubber
from tui_mocap.ui.capture.capture_keys import CAPTURE_BINDINGS
from tui_mocap.video.source import open_source

SIZE = (100, 30)


def status(app) -> str:
    return str(screen_of(app).query_one("#status").render())


def saved_indices(folder: Path) -> list[int]:
    data = json.loads((folder / "clip.mocap" / "project.json").read_text())
    return [frame["index"] for frame in data["frames"]]


@run_async
async def test_play_follows_the_clock_and_shows_the_frame(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = screen_of(app)
        assert screen.query_one("#source-picture", HalfBlockPicture).shown_key == ("source", 0)
        await pilot.press("space")
        app.clock.now += 1.5  # 10 fps
        screen._tick()
        await settle(pilot)
        assert screen.playback.frame == 15
        assert screen.query_one("#source-picture", HalfBlockPicture).shown_key == ("source", 15)
        assert "Frame 16/40" in status(app) and "playing" in status(app)
        await pilot.press("space")
        assert "paused" in status(app)


@run_async
async def test_vcr_keys_move_through_the_source(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        expected = [("right", 1), ("shift+right", 11), ("left", 10), ("shift+left", 0), ("G", 39), ("g", 0), ("end", 39), ("s", 0)]
        for key, frame in expected:
            await pilot.press(key)
            assert screen.playback.frame == frame, key
        await pilot.press("right_square_bracket")
        assert screen.playback.speed == 1.5
        await pilot.press("left_square_bracket", "left_square_bracket")
        assert screen.playback.speed == 0.5
        await pilot.press("l")
        assert screen.playback.loop is False
        await pilot.press("r")
        assert screen.playback.direction == -1
        await settle(pilot)


@run_async
async def test_goto_takes_the_frame_number_the_counter_shows(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("colon")
        assert isinstance(app.screen, GotoFrameScreen)
        app.screen.query_one(Input).value = "99"
        await pilot.press("enter")
        assert isinstance(app.screen, GotoFrameScreen)  # out of range: says so and stays
        assert "1 to 40" in str(app.screen.query_one("#problem").render())
        app.screen.query_one(Input).value = "25"
        await pilot.press("enter")
        assert screen_of(app).playback.frame == 24
        assert "Frame 25/40" in status(app)
        await pilot.press("colon", "escape")
        assert screen_of(app).playback.frame == 24
        await settle(pilot)


@run_async
async def test_grab_current_frame_writes_the_exact_frame_and_autosaves(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("shift+right", "right", "right", "c")
        await settle(pilot)
        assert saved_indices(tmp_path) == [12]
        reference = sequential_digests(tmp_path / "clip.avi")
        assert digest(cv2.imread(str(tmp_path / "clip.mocap/frames/frame_000012.png"))) == reference[12]
        assert "1 grabbed (this one)" in status(app)
        await pilot.press("c")
        await settle(pilot)
        assert any("already grabbed" in n.message for n in app._notifications)
        assert saved_indices(tmp_path) == [12]


@run_async
async def test_in_out_and_grab_every_kth_of_the_range(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        await pilot.press("right", "right", "right", "right", "right", "i")
        await pilot.press("shift+right", "right", "right", "right", "right", "right", "o")
        assert (screen.project.mark_in, screen.project.mark_out) == (5, 20)
        assert "in 6 out 21" in status(app)
        await pilot.press("enter")
        assert isinstance(app.screen, GrabRangeScreen)
        assert "frames 6-21 (16 frames)" in str(app.screen.query_one("Label").render())
        app.screen.query_one("#amount", Input).value = "5"
        await pilot.press("enter")
        await settle(pilot)
        assert saved_indices(tmp_path) == [5, 10, 15, 20]
        project = load_project(tmp_path / "clip.mocap")
        assert (project.mark_in, project.mark_out) == (5, 20)
        reference = sequential_digests(tmp_path / "clip.avi")
        for frame in project.frames:
            assert digest(cv2.imread(str(project.folder / frame.file))) == reference[frame.index]


@run_async
async def test_an_in_after_the_out_starts_a_new_range(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        await pilot.press("right", "o", "shift+right", "i")
        assert (screen.project.mark_in, screen.project.mark_out) == (11, None)
        await settle(pilot)


@run_async
async def test_grab_uniform_and_kmeans_from_the_form(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=(100, 40)) as pilot:
        await pilot.press("enter")
        await pilot.click("#method-uniform", offset=(2, 0))
        amount = app.screen.query_one("#amount", Input)
        amount.value = "3"
        amount.focus()
        await pilot.press("enter")
        await settle(pilot)
        assert saved_indices(tmp_path) == [0, 20, 39]
        await pilot.press("enter")
        assert app.screen.method == "uniform"  # the form remembers the last choice
        await pilot.click("#method-kmeans", offset=(2, 0))
        amount = app.screen.query_one("#amount", Input)
        amount.value = "4"
        amount.focus()
        await pilot.press("enter")
        await settle(pilot)
        indices = saved_indices(tmp_path)
        assert len(indices) >= 5 and indices == sorted(set(indices))
        assert any("k-means" in n.message for n in app._notifications)


@run_async
async def test_bad_amount_in_the_form_is_explained(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=(100, 40)) as pilot:
        await pilot.press("enter")
        app.screen.query_one("#amount", Input).value = "0"
        await pilot.press("enter")
        assert isinstance(app.screen, GrabRangeScreen)
        assert "whole number" in str(app.screen.query_one("#problem").render())
        await pilot.press("escape")
        assert not isinstance(app.screen, GrabRangeScreen)
        await settle(pilot)
        assert app.project.frames == [] and not (tmp_path / "clip.mocap/frames").exists()


@run_async
async def test_saved_view_steps_removes_and_undoes_in_source_order(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    with open_source(tmp_path / "clip.avi") as source:
        for index in (30, 3, 17):
            app.project.add(index, source.read(index))
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        await pilot.press("v")
        await settle(pilot)
        assert screen.view == "saved"
        assert screen.query_one("#saved-picture", HalfBlockPicture).shown_key == ("saved", 3)
        await pilot.press("right")
        await settle(pilot)
        assert screen.selected_frame.index == 17 and "Saved 2/3  Frame 18/40" in status(app)
        await pilot.press("x")
        assert saved_indices(tmp_path) == [3, 30]
        assert (tmp_path / "clip.mocap/removed/frame_000017.png").exists()
        await pilot.press("u")
        assert saved_indices(tmp_path) == [3, 17, 30]
        assert screen.selected_frame.index == 17
        await pilot.press("X")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        assert saved_indices(tmp_path) == [3, 17, 30]
        await pilot.press("X", "y")
        assert saved_indices(tmp_path) == []
        await settle(pilot)
        assert "nothing grabbed" in status(app)
        await pilot.press("u")
        assert saved_indices(tmp_path) == [3, 17, 30]
        await pilot.press("u")
        assert any("Nothing to undo" in n.message for n in app._notifications)
        await pilot.press("v")
        assert screen.view == "source"
        await settle(pilot)


@run_async
async def test_saved_view_plays_through_the_grabbed_frames(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    with open_source(tmp_path / "clip.avi") as source:
        for index in (1, 2, 9):
            app.project.add(index, source.read(index))
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        await pilot.press("v", "space")
        app.clock.now += 0.5  # 4 review frames a second
        screen._tick()
        assert screen.selected_frame.index == 9
        await pilot.press("space", "g")
        assert screen.selected_frame.index == 1
        await settle(pilot)


@run_async
async def test_source_only_keys_do_nothing_in_the_saved_view(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("v", "c", "i")
        await settle(pilot)
        assert app.project.frames == [] and app.project.mark_in is None


@run_async
async def test_scrubber_click_seeks(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        scrubber = screen_of(app).query_one(RangeScrubber)
        await pilot.click(RangeScrubber, offset=(scrubber.size.width - 1, 0))
        assert screen_of(app).playback.frame == 39
        await pilot.click(RangeScrubber, offset=(scrubber.size.width // 2, 0))
        assert 18 <= screen_of(app).playback.frame <= 21
        await settle(pilot)


@run_async
async def test_ctrl_s_saves_and_q_quits_without_asking(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+s")
        assert (tmp_path / "clip.mocap/project.json").exists()
        assert any("Saved clip.mocap" in n.message for n in app._notifications)
        await pilot.press("q")
        await pilot.pause()
    assert app.return_value == 0


@run_async
async def test_quit_during_a_grab_asks_first(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        screen._grab_cancel = __import__("threading").Event()  # a grab in progress
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        assert app.is_running
        await pilot.press("c")
        assert any("grab is running" in n.message for n in app._notifications)
        await pilot.press("escape")
        assert screen._grab_cancel.is_set()
        await pilot.press("q", "y")
        await pilot.pause()
    assert app.return_value == 0


@run_async
async def test_quit_during_a_real_grab_keeps_what_was_grabbed(tmp_path: Path) -> None:
    app = make_app(tmp_path, count=150)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("enter")
        app.screen.query_one("#amount", Input).value = "1"
        await pilot.press("enter", "q")
        if isinstance(app.screen, ConfirmScreen):
            await pilot.press("y")
        await pilot.pause()
    saved = saved_indices(tmp_path)
    frames = sorted(int(p.stem.split("_")[1]) for p in (tmp_path / "clip.mocap/frames").glob("*.png"))
    assert saved == frames  # every written image is listed: nothing half-recorded


@run_async
async def test_the_picture_follows_the_terminal_size(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await settle(pilot)
        picture = screen_of(app).query_one("#source-picture", HalfBlockPicture)
        small = picture.size_shown
        await pilot.resize_terminal(160, 50)
        await pilot.pause()
        await settle(pilot)
        assert picture.size_shown[0] > small[0] and picture.size_shown[1] > small[1]


@run_async
async def test_question_mark_lists_the_keys(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        assert "Grab this frame" in app.screen.text and "Mark in: the range starts at this frame" in app.screen.text
        await pilot.press("question_mark")
        await pilot.pause()
        assert not isinstance(app.screen, HelpScreen)
        await settle(pilot)


@run_async
async def test_the_palette_reaches_every_action(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        titles = {command.title for command in app.get_system_commands(app.screen)}
        saved_only = {"remove", "remove_all", "undo_remove"}
        assert {b.tooltip or b.description for b in CAPTURE_BINDINGS if b.action not in saved_only} <= titles
        await pilot.press("v")
        titles = {command.title for command in app.get_system_commands(app.screen)}
        assert "Undo the last removal" in titles and "Grab this frame" not in titles
        await pilot.press("v")
        grab = next(c for c in app.get_system_commands(app.screen) if c.title == "Grab this frame")
        grab.callback()
        await settle(pilot)
        assert saved_indices(tmp_path) == [0]


@run_async
async def test_resume_from_the_project_folder(tmp_path: Path) -> None:
    first = make_app(tmp_path)
    async with first.run_test(size=SIZE) as pilot:
        await pilot.press("right", "i", "c", "right", "c")
        await settle(pilot)
    project = load_project(tmp_path / "clip.mocap")
    again = make_app(tmp_path, project=project, source_path=tmp_path / "clip.avi")
    async with again.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert "in 2" in status(again) and "2 grabbed" in status(again)


@run_async
async def test_truncated_video_and_skipped_images_are_reported(tmp_path: Path) -> None:
    whole = write_video(tmp_path / "whole.avi", count=30)
    cut = tmp_path / "clip.avi"
    data = whole.read_bytes()
    cut.write_bytes(data[: len(data) * 6 // 10])
    app = make_app(tmp_path, source_path=cut)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert any("stops decoding after frame" in n.message for n in app._notifications)
    folder = tmp_path / "shots"
    folder.mkdir()
    cv2.imwrite(str(folder / "a1.png"), synthetic_frame(1))
    (folder / "a2.png").write_bytes(b"broken")
    source = open_source(folder)
    from tui_mocap.project import new_project
    from tui_mocap.ui.capture import CaptureApp

    images = CaptureApp(source, new_project(tmp_path / "shots.mocap", source.info))
    async with images.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert any("a2.png: not a readable image, skipped" in n.message for n in images._notifications)
        assert "shots/  1 images" in str(screen_of(images).query_one("#info").render())


@run_async
async def test_a_project_without_its_source_opens_in_the_saved_view(tmp_path: Path) -> None:
    from tui_mocap.project import load_project
    from tui_mocap.ui.capture import CaptureApp
    from tui_mocap.video.source import UnavailableSource

    first = make_app(tmp_path)
    with open_source(tmp_path / "clip.avi") as source:
        first.project.add(6, source.read(6))
    first.project.save()
    project = load_project(tmp_path / "clip.mocap")
    app = CaptureApp(UnavailableSource(project.source, "clip.avi: no such file or folder"), project)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = screen_of(app)
        assert screen.view == "saved"
        assert screen.query_one("#saved-picture", HalfBlockPicture).shown_key == ("saved", 6)
        assert any("cannot open the source" in n.message for n in app._notifications)
        await pilot.press("v", "c")
        await settle(pilot)
        assert "no such file" in screen.query_one("#source-picture", HalfBlockPicture).message
        assert any("Could not grab" in n.message for n in app._notifications)


@run_async
async def test_scrubber_drag_follows_the_mouse(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        scrubber = screen_of(app).query_one(RangeScrubber)
        await pilot.mouse_down(RangeScrubber, offset=(0, 0))
        assert screen_of(app).playback.frame == 0
        await pilot.hover(RangeScrubber, offset=(scrubber.size.width - 1, 0))
        assert screen_of(app).playback.frame == 39
        await pilot.mouse_up(RangeScrubber, offset=(scrubber.size.width - 1, 0))
        await pilot.hover(RangeScrubber, offset=(3, 0))
        assert screen_of(app).playback.frame == 39  # released: moving no longer seeks
        await settle(pilot)


@run_async
async def test_the_form_keeps_k_and_n_apart(tmp_path: Path) -> None:
    # K (every K-th) and N (how many) are different quantities: switching shows the other's value.
    app = make_app(tmp_path)
    async with app.run_test(size=(100, 40)) as pilot:
        await pilot.press("enter")
        amount = app.screen.query_one("#amount", Input)
        assert amount.value == "10"
        amount.value = "7"
        await pilot.click("#method-kmeans", offset=(2, 0))
        assert app.screen.query_one("#amount", Input).value == "20"
        await pilot.click("#method-uniform", offset=(2, 0))
        assert app.screen.query_one("#amount", Input).value == "20"
        await pilot.click("#method-step", offset=(2, 0))
        assert app.screen.query_one("#amount", Input).value == "7"
        await pilot.press("escape")
        await settle(pilot)


@run_async
async def test_grab_progress_is_visible_at_80_columns(tmp_path: Path) -> None:
    app = make_app(tmp_path, count=40)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = screen_of(app)
        await pilot.press("shift+right", "i", "shift+right", "shift+right", "o", "c")
        await settle(pilot)
        screen._show_progress("Grabbing [######......]  101/201 thumbnails (escape stops)")
        visible = status(app)[: 80 - 2]  # one cell of padding on each side
        assert "101/201 thumbnails" in visible and "escape" in visible
        assert "Frame 31/40" in status(app)


@run_async
async def test_a_stopped_grab_says_how_far_it_got(tmp_path: Path, monkeypatch) -> None:
    from tui_mocap.ui.capture import grab_worker

    app = make_app(tmp_path, count=60)
    write = grab_worker.write_frame_image
    written = []

    def write_then_stop_after_five(folder, index, image):
        written.append(write(folder, index, image))
        if len(written) == 5:
            screen_of(app).action_stop_grab()  # what escape does

    monkeypatch.setattr(grab_worker, "write_frame_image", write_then_stop_after_five)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("enter")
        app.screen.query_one("#amount", Input).value = "1"
        await pilot.press("enter")
        await settle(pilot)
        assert any(n.message == "Stopped after 5 of 60 frames: every frame of frames 1-60" for n in app._notifications)
        assert saved_indices(tmp_path) == [0, 1, 2, 3, 4]


def test_clicking_a_frame_on_the_scrubber_goes_to_that_frame() -> None:
    from tui_mocap.ui.capture.scrubber import column_of, frame_at

    # Fewer frames than columns (a folder of five images): each mark leads back to its frame.
    for count, width in [(5, 100), (12, 78), (40, 98)]:
        assert [frame_at(column_of(f, count, width), count, width) for f in range(count)] == list(range(count))
        assert column_of(count - 1, count, width) == width - 1
    # More frames than columns: the frame a column leads to is drawn in that column.
    for count, width in [(2330, 118), (540, 78), (100, 99)]:
        assert [column_of(frame_at(c, count, width), count, width) for c in range(width)] == list(range(width))


@run_async
async def test_the_saved_view_shows_direction_speed_and_loop(tmp_path: Path) -> None:
    app = make_app(tmp_path)
    with open_source(tmp_path / "clip.avi") as source:
        for index in (1, 2, 9):
            app.project.add(index, source.read(index))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("v", "G", "r", "right_square_bracket", "space")
        assert "Saved 3/3  Frame 10/40  00:00.900  1.5x rev  playing  loop" in status(app)
        await pilot.press("space", "l")
        assert status(app).endswith("1.5x rev  paused  once")
        await settle(pilot)


@run_async
async def test_grabbing_frames_quickly_one_after_another_keeps_them_all(tmp_path: Path, monkeypatch) -> None:
    import time as clock

    from tui_mocap.ui.capture import grab_worker

    write = grab_worker.write_frame_image

    def slow_write(folder, index, image):  # a large frame: encoding the PNG takes a while
        clock.sleep(0.15)
        return write(folder, index, image)

    monkeypatch.setattr(grab_worker, "write_frame_image", slow_write)
    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("c", "right", "c", "right", "c", "c")
        await pilot.press("q")
    assert not any("grab is running" in n.message for n in app._notifications)
    assert saved_indices(tmp_path) == [0, 1, 2]
    assert sorted(p.name for p in (tmp_path / "clip.mocap/frames").iterdir()) == [
        "frame_000000.png", "frame_000001.png", "frame_000002.png"]


@run_async
async def test_keys_that_arrive_together_act_in_order(tmp_path: Path) -> None:
    # Over SSH or with key repeat several keys come in one read: `c` then `right` must grab
    # this frame, not the next one (VCR keys are priority bindings; the others must keep up).
    from textual import events

    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        for key, character in [("c", "c"), ("right", None), ("i", "i"), ("right", None), ("c", "c"), ("right", None)]:
            app.post_message(events.Key(key, character))
        await settle(pilot)
        assert saved_indices(tmp_path) == [0, 2]
        assert app.project.mark_in == 1 and screen_of(app).playback.frame == 3


@run_async
async def test_a_frame_grabbed_in_a_thread_reaches_the_screen_as_a_message(tmp_path: Path) -> None:
    import threading

    from tui_mocap.ui.capture.grab_worker import grab_one

    app = make_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        screen = screen_of(app)
        worker = threading.Thread(target=grab_one, args=(screen.project.folder, screen.source, 3, "Frame 4/40",
                                                         screen.post_message))
        worker.start()
        worker.join()
        await pilot.pause()
        assert screen.project.indices == [3] and saved_indices(tmp_path) == [3]
        assert any(n.message == "Grabbed Frame 4/40" for n in app._notifications)


def test_the_steadied_picture_asks_its_screen_only_through_its_protocol() -> None:
    from types import SimpleNamespace

    from tui_mocap.ui.capture.steady import SteadyPicture

    class Screen:  # the SteadyScreen protocol and nothing else
        def __init__(self) -> None:
            self.said: list[str] = []
            self.calls: list[str] = []

        def notify(self, message: str, *, severity: str = "information", timeout: float | None = None) -> None:
            self.said.append(message)

        def refresh_picture(self) -> None:
            self.calls.append("picture")

        def refresh_status(self) -> None:
            self.calls.append("status")

        def start_following_camera(self) -> None:
            self.calls.append("follow")

    project = SimpleNamespace(frames=[object(), object()], indices=[0, 8])
    screen = Screen()
    steady = SteadyPicture(project, screen)
    steady.toggle()
    assert steady.computing and screen.calls == ["picture", "follow"]
    steady.show_progress("Steadying [####] 9/9 frames steadied")
    assert steady.status() == "Steadying [####] 9/9 frames steadied" and screen.calls[-1] == "status"
    steady.done("Cannot steady the picture: no background to follow")
    assert not steady.wanted and not steady.computing and screen.said == ["Cannot steady the picture: no background to follow"]
