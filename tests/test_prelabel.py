"""Pre-labelling: the learner end to end on a textured moving quadruped, a DeepLabCut
labelled-data folder in and out, predictions as suggestions (one undo step, the user's
points untouched), the mark-up's L with its progress and stop, and the bad inputs."""

from __future__ import annotations

import asyncio
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
from markup_projects import make_project

from tui_mocap.annotation.markup import PointSource, Visibility
from tui_mocap.cli import main
from tui_mocap.formats.dlc_csv import format_dlc_csv, read_dlc_csv
from tui_mocap.learning.model import LearningError, predict, train
from tui_mocap.learning.model_cache import cache_file
from tui_mocap.markup_editor.action_error import MarkupActionError
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse
from tui_mocap.synthetic.textured_video import render_textured_video
from tui_mocap.ui.markup import MarkupApp

SIZE = (100, 30)


def textured_horse(count: int, size: tuple[int, int] = (240, 135)):
    """(BGR frames, true points (frames, joints, 2), definition): the trotting horse as
    textured discs, one texture per joint, moving with its joints."""
    motion = trotting_horse(frames=count, fps=30.0, stride_frames=24.0)
    view = orthographic_view(motion, 0.56 * size[0] / 320, size, HORSE_END_NAMES, length_unit=100.0)
    video = render_textured_video(view.points, view.positions[..., 2], size=size, radius=4.0, seed=3)
    return [cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) for f in video.frames], view.points, view.definition


def test_learner_places_the_quadrupeds_joints_from_a_few_frames() -> None:
    images, truth, definition = textured_horse(9)
    learn = np.arange(0, 9, 3)
    held = np.setdiff1d(np.arange(9), learn)
    model = train(definition.names, definition.parents, [images[i] for i in learn], truth[learn])
    found = [predict(model, images[i]) for i in held]
    error = np.linalg.norm(np.array([f.points for f in found]) - truth[held], axis=-1)
    mean_pose = np.linalg.norm(truth[learn].mean(axis=0) - truth[held], axis=-1)
    assert np.median(error) < 2.5 and (error <= 5).mean() > 0.75
    assert np.median(error) < 0.15 * np.median(mean_pose)
    confidence = np.array([f.confidence for f in found])
    assert ((confidence >= 0) & (confidence <= 1)).all()
    # The points it is sure of are more often right than those it is not.
    sure = confidence >= np.median(confidence)
    assert (error[sure] <= 5).mean() >= (error[~sure] <= 5).mean()


def test_learner_finds_the_body_turned_to_a_heading_it_never_saw() -> None:
    images, truth, definition = textured_horse(9, (240, 240))
    learn, held = [0, 3, 6], [1, 4, 8]
    model = train(definition.names, definition.parents, [images[i] for i in learn], truth[learn])
    turn = cv2.getRotationMatrix2D((119.5, 119.5), 120.0, 1.0)  # every labelled frame is upright
    errors = []
    for frame in held:
        turned = cv2.warpAffine(images[frame], turn, (240, 240), borderMode=cv2.BORDER_REFLECT)
        errors.append(np.linalg.norm(predict(model, turned).points - (truth[frame] @ turn[:, :2].T + turn[:, 2]), axis=-1))
    error = np.array(errors)
    assert np.median(error) < 1.5 and (error <= 5).mean() > 0.9


def test_a_frame_with_no_animal_in_it_is_predicted_with_no_confidence() -> None:
    images, truth, definition = textured_horse(6)
    model = train(definition.names, definition.parents, [images[0], images[3]], truth[[0, 3]])
    blank = predict(model, np.zeros_like(images[1]))
    assert np.isfinite(blank.points).all() and (blank.confidence == 0).all()
    assert np.median(predict(model, images[1]).confidence) > 0.5


def labelled_folder(tmp_path: Path, count: int = 8, labelled: tuple[int, ...] = (0, 3, 6)):
    """A DeepLabCut project's labelled-data folder of the textured horse (five of its
    joints as body parts): rows ``labelled`` carry labels, the others are empty."""
    images, truth, definition = textured_horse(count)
    parts = [definition.names.index(n) for n in definition.names[:5]]
    folder = tmp_path / "dlc" / "labeled-data" / "trot"
    folder.mkdir(parents=True)
    index = []
    for number, image in enumerate(images):
        cv2.imwrite(str(folder / f"img{number:04d}.png"), image)
        index.append(f"labeled-data/trot/img{number:04d}.png")
    points = np.full((count, len(parts), 2), np.nan)
    points[list(labelled)] = truth[list(labelled)][:, parts]
    text = format_dlc_csv([definition.names[p] for p in parts], points, np.ones((count, len(parts))), index, "me")
    # A hand-label file has x and y only: drop every likelihood column.
    rows = [line.split(",") for line in text.splitlines()]
    keep = [c for c in range(len(rows[0])) if c == 0 or rows[2][c] != "likelihood"]
    csv_path = folder / "CollectedData_me.csv"
    csv_path.write_text("".join(",".join(row[c] for c in keep) + "\n" for row in rows))
    return csv_path, truth[:, parts], images


def test_dlc_folder_in_and_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    csv_path, truth, _ = labelled_folder(tmp_path)
    before = read_dlc_csv(csv_path)
    out = tmp_path / "predicted.csv"
    assert main(["prelabel", str(csv_path), "-o", str(out), "--suggest-frames", "2"]) == 0
    after = read_dlc_csv(out, likelihood_threshold=0.0)
    assert after.bodyparts == before.bodyparts and after.index == before.index
    labelled = np.isfinite(before.points).all(axis=(1, 2))
    np.testing.assert_allclose(after.points[labelled], before.points[labelled], atol=1e-4)  # kept as they were
    assert (after.likelihood[labelled] == 1).all()
    predicted = after.points[~labelled]
    assert np.isfinite(predicted).all() and ((after.likelihood[~labelled] >= 0) & (after.likelihood[~labelled] <= 1)).all()
    assert np.median(np.linalg.norm(predicted - truth[~labelled], axis=-1)) < 3.0
    said = capsys.readouterr().out.splitlines()
    assert len(said) == 2 and all(line.startswith("label next: labeled-data/trot/img") for line in said)
    assert main(["prelabel", str(csv_path), "-o", "-", "--suggest-frames", "2"]) == 0
    written = capsys.readouterr()
    assert "label next" not in written.out and written.out == out.read_text()  # the CSV alone on standard output
    assert written.err.count("label next: labeled-data/trot/img") == 2


def test_dlc_folder_images_option_predicts_every_image(tmp_path: Path) -> None:
    csv_path, _, images = labelled_folder(tmp_path)
    extra = tmp_path / "more"
    extra.mkdir()
    cv2.imwrite(str(extra / "new0001.png"), images[1])
    out = tmp_path / "predicted.csv"
    assert main(["prelabel", str(csv_path), "-o", str(out), "--images", str(extra)]) == 0
    after = read_dlc_csv(out, likelihood_threshold=0.0)
    assert after.index[-1] == "new0001.png" and np.isfinite(after.points[-1]).all()


def test_bad_folders_are_told_where_and_why(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "out.csv")
    one, _, _ = labelled_folder(tmp_path / "one", labelled=(2,))
    assert main(["prelabel", str(one), "-o", out]) == 1
    assert "1 labelled frame: label at least 2 frames" in capsys.readouterr().err

    full, _, _ = labelled_folder(tmp_path / "full", count=4, labelled=(0, 1, 2, 3))
    assert main(["prelabel", str(full), "-o", out]) == 1
    err = capsys.readouterr().err
    assert f"{full}: error: every row with an image has labels: nothing to predict" in err and "--images DIR" in err
    assert not Path(out).exists()  # refused before learning, nothing written

    never, _, _ = labelled_folder(tmp_path / "never")
    lines = [line.split(",") for line in never.read_text().splitlines()]
    for line in lines[3:]:
        line[3:5] = ["", ""]  # the second body part is never labelled
    never.write_text("".join(",".join(line) + "\n" for line in lines))
    assert main(["prelabel", str(never), "-o", out]) == 1
    err = capsys.readouterr().err
    assert "never labelled:" in err and str(never) in err

    sizes, _, images = labelled_folder(tmp_path / "sizes")
    cv2.imwrite(str(sizes.parent / "img0003.png"), cv2.resize(images[3], (100, 60)))
    assert main(["prelabel", str(sizes), "-o", out]) == 1
    assert "the labelled frames differ in size (100x60, 240x135)" in capsys.readouterr().err

    broken, _, _ = labelled_folder(tmp_path / "broken")
    (broken.parent / "img0006.png").write_text("not a picture")
    assert main(["prelabel", str(broken), "-o", out]) == 1
    err = capsys.readouterr().err
    assert f"{broken}:10: " in err and "not an image OpenCV can read" in err and "Traceback" not in err

    missing, _, _ = labelled_folder(tmp_path / "missing", labelled=(0, 3, 6, 7))
    (missing.parent / "img0005.png").unlink()
    assert main(["prelabel", str(missing), "-o", out]) == 0
    err = capsys.readouterr().err
    assert f"{missing}:9: no image 'labeled-data/trot/img0005.png'" in err and "row skipped" in err
    assert not np.isfinite(read_dlc_csv(out, likelihood_threshold=0.0).points[5]).any()


def placed_session(tmp_path: Path, count: int = 8, frames: tuple[int, ...] = (0, 4)) -> tuple[MarkupSession, np.ndarray]:
    """The textured horse in a project, every joint placed by the user on ``frames``."""
    images, truth, _ = textured_horse(count)
    folder = tmp_path / "trot.mocap"
    make_project(folder, images)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    for frame in frames:
        session.select_frame(frame)
        for joint in range(len(session.skeleton.joints)):
            session.select_joint(joint)
            session.place(*truth[frame, joint])
    return session, truth


def test_predictions_are_suggestions_in_one_undo_step(tmp_path: Path) -> None:
    session, truth = placed_session(tmp_path)
    try:
        users = session.markup.points[[0, 4]].copy()
        session.select_frame(2)
        session.select_joint(3)
        session.place(*(truth[2, 3] + 0.25))  # one point of the user's on a frame to predict
        edits = len(session.history.done)
        plan = session.plan_prelabel()
        assert plan.learn_frames.tolist() == [0, 2, 4] and plan.predict_frames.tolist() == [1, 2, 3, 5, 6, 7]
        result = session.compute_prelabel(plan)
        said = session.apply_prelabel(result)
        assert said.startswith("learnt from 3 frames, pre-labelled 6, 1 of them around the points already there (")
        markup = session.markup
        assert len(session.history.done) == edits + 1
        np.testing.assert_array_equal(markup.points[[0, 4]], users)
        # The user's point stays the user's, and the rest of its frame is suggested around it.
        np.testing.assert_allclose(markup.points[2, 3], truth[2, 3] + 0.25)
        assert markup.source[2, 3] == PointSource.USER
        others = np.arange(markup.points.shape[1]) != 3
        assert markup.suggested[2, others].all()
        assert np.median(np.linalg.norm(markup.points[2, others] - truth[2, others], axis=-1)) < 3.0
        rows = [1, 3, 5, 6, 7]
        assert markup.suggested[rows].all() and not markup.used[rows].any()
        assert ((markup.confidence[rows] > 0) & (markup.confidence[rows] <= 1)).all()
        assert np.median(np.linalg.norm(markup.points[rows] - truth[rows], axis=-1)) < 3.0
        assert sorted(session.frames_to_label(result, 6)) == sorted(rows + [2])
        session.select_frame(1)
        session.accept_suggestions()
        assert (session.markup.source[1] == PointSource.TRACKED).all()
        session.undo()
        session.undo()  # the accept, then the whole run
        assert not session.markup.present[rows].any()
        assert session.markup.present[2].tolist() == others.__invert__().tolist()
        np.testing.assert_array_equal(session.markup.points[[0, 4]], users)
    finally:
        session.project.close()


def test_a_frame_the_user_labelled_in_part_is_completed_around_their_points() -> None:
    images, truth, definition = textured_horse(8)
    learn = [0, 4]
    model = train(definition.names, definition.parents, [images[i] for i in learn], truth[learn])
    frame = 6
    free = predict(model, images[frame])
    worst = int(np.argmax(np.linalg.norm(free.points - truth[frame], axis=-1)))
    fixed = np.full_like(truth[frame], np.nan)
    fixed[worst] = truth[frame, worst] + (2.0, -1.0)  # where the user put it
    held = predict(model, images[frame], fixed)
    np.testing.assert_array_equal(held.points[worst], fixed[worst])
    assert held.confidence[worst] == 1.0
    others = np.arange(len(truth[frame])) != worst
    errors = np.linalg.norm(held.points[others] - truth[frame, others], axis=-1)
    assert np.median(errors) < 3.0
    # A point held far from where the learner would put it stays where the user put it.
    far = np.full_like(fixed, np.nan)
    far[0] = truth[frame, 0] + (40.0, 0.0)
    moved = predict(model, images[frame], far)
    np.testing.assert_array_equal(moved.points[0], far[0])


def test_the_model_is_kept_in_the_cache_and_reused_while_the_labels_stay(tmp_path: Path) -> None:
    session, truth = placed_session(tmp_path)
    try:
        cached = session.project.cache_folder / cache_file("patches")
        first = session.compute_prelabel(session.plan_prelabel())
        assert cached.is_file()
        said: list[str] = []
        again = session.compute_prelabel(session.plan_prelabel(), lambda fraction, what: said.append(what))
        assert "the model learnt from these labels before" in said and "learning the skeleton" not in said
        assert not first.reused and again.reused
        assert "(the patch learner, " in session.apply_prelabel(first)
        assert "(the patch learner learnt from these labels before; A accepts a frame)" in session.apply_prelabel(again)
        np.testing.assert_allclose(again.points, first.points)
        np.testing.assert_allclose(again.confidence, first.confidence)
        session.select_frame(4)
        session.select_joint(2)
        session.place(*(truth[4, 2] + 1.0))  # a moved label: learnt again
        said.clear()
        session.compute_prelabel(session.plan_prelabel(), lambda fraction, what: said.append(what))
        assert "learning the skeleton" in said
        cached.write_bytes(b"not a model")
        said.clear()
        session.compute_prelabel(session.plan_prelabel(), lambda fraction, what: said.append(what))
        assert "learning the skeleton" in said  # an unreadable cache reads as no model
    finally:
        session.project.close()


def test_learning_needs_the_users_points(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path, frames=(0,))
    try:
        with pytest.raises(LearningError, match="1 labelled frame: label at least 2 frames"):
            session.compute_prelabel(session.plan_prelabel())
    finally:
        session.project.close()


def test_an_accepted_frame_is_not_pre_labelled_again(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path, count=4, frames=(0, 2))
    try:
        session.apply_prelabel(session.compute_prelabel(session.plan_prelabel()))
        session.select_frame(1)
        session.accept_suggestions()
        accepted = session.markup.points[1].copy()
        plan = session.plan_prelabel()
        assert plan.predict_frames.tolist() == [3]
        session.apply_prelabel(session.compute_prelabel(plan))
        np.testing.assert_array_equal(session.markup.points[1], accepted)
    finally:
        session.project.close()


def test_a_hidden_point_of_the_users_is_kept_and_never_ranks_its_frame(tmp_path: Path) -> None:
    session, truth = placed_session(tmp_path, count=4, frames=(0, 2))
    try:
        session.select_frame(3)
        session.select_joint(5)
        session.place(*(truth[3, 5] + 30.0))  # a guess where the joint is hidden
        session.select_joint(5)
        session.cycle_visibility()  # visible -> occluded
        assert session.markup.visibility[3, 5] == Visibility.OCCLUDED
        hidden = session.markup.points[3, 5].copy()
        plan = session.plan_prelabel()
        row = plan.predict_frames.tolist().index(3)
        assert not plan.fillable[row, 5] and not np.isfinite(plan.fixed[row, 5]).any()
        result = session.compute_prelabel(plan)
        assert result.confidence[row, 5] == 1.0  # N is sent by the points it fills, not by this one
        session.apply_prelabel(result)
        np.testing.assert_array_equal(session.markup.points[3, 5], hidden)
        assert session.markup.source[3, 5] == PointSource.USER and session.markup.suggested[3, np.arange(29) != 5].all()
    finally:
        session.project.close()


def test_nothing_to_pre_label_when_every_joint_is_the_users(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path, count=3, frames=(0, 1, 2))
    try:
        with pytest.raises(LearningError, match="every joint of every frame is placed or accepted: nothing to pre-label"):
            session.plan_prelabel()
    finally:
        session.project.close()


def test_prelabel_project_from_the_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    session, _ = placed_session(tmp_path)
    folder = session.project.folder
    session.flush()
    session.project.close()
    assert main(["prelabel", str(folder), "--frames", "2-4", "--suggest-frames", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"{folder}: learnt from 2 frames, pre-labelled 3") and out[1].startswith("label next: Frame ")
    reopened = MarkupSession.open(folder)
    try:
        assert reopened.markup.suggested[[1, 2, 3]].all() and not reopened.markup.present[[5, 6, 7]].any()
    finally:
        reopened.project.close()
    assert main(["prelabel", str(folder), "--frames", "9-10"]) == 2
    assert "the project has 8 frames" in capsys.readouterr().err


async def until_learnt(pilot, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while pilot.app.screen._stop_learning is not None:
        if time.monotonic() > deadline:
            raise AssertionError("learning did not finish")
        await pilot.pause(0.02)
    await pilot.pause()


def test_L_learns_with_progress_and_L_again_stops(tmp_path: Path) -> None:
    asyncio.run(_test_learn_key(tmp_path))


async def _test_learn_key(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path)
    read = session.images.read_fresh

    def slow_read(row: int):
        time.sleep(0.2)  # long enough that the run is still going when the first press returns
        return read(row)

    session.images.read_fresh = slow_read
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        edits = len(session.history.done)
        await pilot.press("L")
        assert "(L stops)" in str(app.screen.query_one("#info").render())
        await pilot.press("L")
        await until_learnt(pilot)
        messages = [str(n.message) for n in app._notifications]
        assert "learning stopped: nothing changed" in messages and len(session.history.done) == edits
        assert "(L stops)" not in str(app.screen.query_one("#info").render())

        await pilot.press("L")
        await until_learnt(pilot)
        messages = [str(n.message) for n in app._notifications]
        assert any(m.startswith("learnt from 2 frames, pre-labelled 6") and "N goes there" in m for m in messages)
        assert session.markup.suggested[[1, 2, 3, 5, 6, 7]].all() and len(session.history.done) == edits + 1
        await pilot.press("N")
        assert session.frame == app.screen._label_next[-1] and session.frame not in (0, 4)


def test_ctrl_l_learns_with_the_patch_learner_whichever_L_uses(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "torch", None)  # PyTorch absent: import torch raises ImportError
    monkeypatch.setenv("TUI_MOCAP_LEARNER", "network")
    asyncio.run(_test_quick_learn_key(tmp_path))


async def _test_quick_learn_key(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path)
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        edits = len(session.history.done)
        await pilot.press("L")
        await until_learnt(pilot)
        messages = [str(n.message) for n in app._notifications]
        assert any("the network learner needs PyTorch" in m for m in messages) and len(session.history.done) == edits
        await pilot.press("ctrl+l")
        await until_learnt(pilot)
        messages = [str(n.message) for n in app._notifications]
        assert any("(the patch learner, " in m and "pre-labelled 6" in m for m in messages), messages
        assert session.markup.suggested[[1, 2, 3, 5, 6, 7]].all() and len(session.history.done) == edits + 1


def test_a_learner_that_fails_unexpectedly_is_told_and_the_session_goes_on(tmp_path: Path) -> None:
    asyncio.run(_test_learner_failure(tmp_path))


async def _test_learner_failure(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path)

    def broken_read(row: int):
        raise RuntimeError("disk gone")

    session.images.read_fresh = broken_read
    app = MarkupApp(session)
    async with app.run_test(size=SIZE) as pilot:
        before = session.markup.points.copy()
        await pilot.press("L")
        await until_learnt(pilot)
        messages = [str(n.message) for n in app._notifications]
        assert any("the learner failed (RuntimeError: disk gone)" in m for m in messages), messages
        assert app.is_running and np.array_equal(session.markup.points, before, equal_nan=True)


def test_a_result_for_a_skeleton_renamed_while_learning_is_refused(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path, count=6, frames=(0, 3))
    result = session.compute_prelabel(session.plan_prelabel())
    session.select_joint(1)
    session.rename("renamed_joint")
    before = session.markup.points.copy()
    with pytest.raises(MarkupActionError, match="changed while learning ran"):
        session.apply_prelabel(result)
    assert np.array_equal(session.markup.points, before, equal_nan=True)
    session.project.close()


def test_one_part_is_refused_before_learning() -> None:
    images = [np.zeros((40, 60, 3), np.uint8)] * 3
    with pytest.raises(LearningError, match="one part .*label at least 2 parts"):
        train(["snout"], None, images, np.full((3, 1, 2), 10.0))


def test_a_part_labelled_only_where_the_body_cannot_be_turned_is_named() -> None:
    images, truth, definition = textured_horse(6)
    middle = next(j for j, name in enumerate(definition.names) if "spine" in name or "back" in name or "neck" in name)
    points = truth[[0, 3, 5]].copy()
    points[:2, middle] = np.nan  # labelled on the first two frames but for this part...
    points[2] = np.nan
    points[2, middle] = truth[5, middle]  # ...which is labelled alone on the third
    name = definition.names[middle]
    with pytest.raises(LearningError, match=f"{name}: labelled only on frames without both .*; label it on a frame"):
        train(definition.names, definition.parents, [images[i] for i in (0, 3, 5)], points)


def test_learner_finds_the_body_seen_from_its_other_side() -> None:
    """Labelled facing one way, the horse filmed from its other side (its mirror image) is
    found; its near legs are then the other side's."""
    from tui_mocap.learning.spatial import mirror_partners

    images, truth, definition = textured_horse(9)
    model = train(definition.names, definition.parents, [images[i] for i in (0, 3, 6)], truth[[0, 3, 6]])
    partners = mirror_partners(definition.names)
    width = images[0].shape[1]
    errors = []
    for frame in (1, 4, 7):
        seen = truth[frame].copy()
        seen[:, 0] = width - 1 - seen[:, 0]
        errors.append(np.linalg.norm(predict(model, images[frame][:, ::-1].copy()).points - seen[partners], axis=-1))
    assert np.median(errors) < 5.0  # 33-44 px when the tree knew only the side it was labelled from


def test_a_frame_of_another_size_is_skipped_and_named(tmp_path: Path) -> None:
    session, _ = placed_session(tmp_path)
    try:
        odd = session.project.folder / "frames" / "frame_000006.png"
        image = cv2.imread(str(odd))
        cv2.imwrite(str(odd), cv2.resize(image, (image.shape[1] // 2, image.shape[0] // 2)))
        result = session.compute_prelabel(session.plan_prelabel())
        assert result.skipped == [6] and 6 not in result.frames.tolist() and result.frames.size == 5
        said = session.apply_prelabel(result)
        assert "skipped Frame 7/8: unreadable, or not the size of the frames learnt from" in said
        assert not session.markup.present[6].any()
    finally:
        session.project.close()
