"""The heatmap network learner (the optional ``learn`` extra): end to end on a generated
animal, the mirror images keeping left and right, the cache's named arrays, the warm
start, and the dispatch falling back to the patch learner when torch is missing."""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from tui_mocap.learning.learners import INSTALL_HINT, chosen_method, method_of, predict_any, train_any
from tui_mocap.learning.model import LearningError
from tui_mocap.learning.model_cache import read_model, training_signature, write_model
from tui_mocap.learning.network import torch_available
from tui_mocap.learning.network.augment import Augmentation, sample
from tui_mocap.learning.spatial import mirror_partners

needs_torch = pytest.mark.skipif(not torch_available(), reason="PyTorch is not installed: the network learner is the "
                                 "optional 'learn' extra (pip install 'tui-mocap[learn]')")

NAMES = ["snout", "leftear", "rightear", "tailbase"]
SIZE = (160, 120)  # width, height
QUICK_STEPS = 80  # a tiny training budget: enough for the generated animal, seconds of CPU


def generated_animal(count: int, seed: int = 5) -> tuple[list[np.ndarray], np.ndarray]:
    """(BGR frames, points (frames, 4, 2)): a dark textured body seen from above on a
    textured floor, walking and turning through the full circle; the ears look alike,
    so only the body's heading says which is left."""
    rng = np.random.default_rng(seed)
    width, height = SIZE
    floor = cv2.GaussianBlur(rng.uniform(120, 230, (height, width)).astype(np.float32), (0, 0), 2.0)
    fur = cv2.GaussianBlur(rng.uniform(20, 90, (height, width)).astype(np.float32), (0, 0), 1.0)
    frames, points = [], []
    for n in range(count):
        heading = 2 * np.pi * n / count + 0.3 * np.sin(n)
        centre = np.array([width / 2 + 25 * np.cos(0.7 * n), height / 2 + 15 * np.sin(0.9 * n)])
        forward, left = np.array([np.cos(heading), np.sin(heading)]), np.array([np.sin(heading), -np.cos(heading)])
        snout, tail = centre + 24 * forward, centre - 22 * forward
        ears = [centre + 13 * forward + 8 * left, centre + 13 * forward - 8 * left]
        mask = np.zeros((height, width), np.uint8)
        cv2.ellipse(mask, (int(centre[0]), int(centre[1])), (22, 10), float(np.degrees(heading)), 0, 360, 255, -1)
        cv2.circle(mask, (int(round(snout[0] - 5 * forward[0])), int(round(snout[1] - 5 * forward[1]))), 6, 255, -1)
        frame = np.where(mask > 0, fur, floor)
        for ear in ears:
            cv2.circle(frame, (int(round(ear[0])), int(round(ear[1]))), 4, 200.0, -1)
        cv2.circle(frame, (int(round(snout[0])), int(round(snout[1]))), 3, 10.0, -1)
        cv2.circle(frame, (int(round(tail[0])), int(round(tail[1]))), 4, 235.0, -1)
        grey = np.clip(frame + rng.normal(0, 4, frame.shape), 0, 255).astype(np.uint8)
        frames.append(cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR))
        points.append(np.round([snout, ears[0], ears[1], tail]))
    return frames, np.array(points, float)


def side_of(points: np.ndarray, part: int) -> np.ndarray:
    """The sign of ``part``'s side of the line from the tail base to the snout."""
    axis, offset = points[..., 0, :] - points[..., 3, :], points[..., part, :] - points[..., 3, :]
    return np.sign(axis[..., 0] * offset[..., 1] - axis[..., 1] * offset[..., 0])


def test_mirror_images_keep_left_and_right() -> None:
    frames, points = generated_animal(6)
    augmentation = Augmentation(96, np.pi, mirror_partners(NAMES))
    rng = np.random.default_rng(1)
    sides = []
    for n in range(200):
        frame = frames[n % 6].astype(np.float32)
        _, labels = sample(frame, points[n % 6], augmentation, rng)
        sides.append((side_of(labels, 1), side_of(labels, 2)))
    truth = (side_of(points[0], 1), side_of(points[0], 2))
    # Every crop, mirrored or not, has the left ear on the animal's left.
    assert truth[0] == -truth[1] and all(s == truth for s in sides)


def test_dispatch_falls_back_to_patches_without_torch(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "torch", None)  # import torch raises ImportError
    monkeypatch.setenv("TUI_MOCAP_LEARNER", "auto")
    assert not torch_available() and chosen_method("auto") == "patches"
    with pytest.raises(LearningError, match="needs PyTorch") as told:
        chosen_method("network")
    assert INSTALL_HINT in str(told.value)
    frames, points = generated_animal(4)
    model = train_any(NAMES, None, frames[:3], points[:3], method="auto")
    assert method_of(model) == "patches" and predict_any(model, frames[3]).points.shape == (4, 2)
    monkeypatch.setenv("TUI_MOCAP_LEARNER", "convolution")
    with pytest.raises(LearningError, match="TUI_MOCAP_LEARNER='convolution': expected one of auto, network, patches"):
        chosen_method("auto")
    monkeypatch.setenv("TUI_MOCAP_LEARNER", "patches")
    assert chosen_method("auto") == "patches"


@needs_torch
def test_the_network_learns_the_animal_and_keeps_its_sides() -> None:
    from tui_mocap.learning.network.training import train_network

    frames, points = generated_animal(16)
    learn, held = np.arange(0, 16, 2), np.arange(1, 16, 2)
    told = []
    model = train_network(NAMES, None, [frames[i] for i in learn], points[learn],
                          lambda fraction, what: told.append(fraction), steps=QUICK_STEPS)
    found = [predict_any(model, frames[i]) for i in held]
    error = np.linalg.norm(np.array([f.points for f in found]) - points[held], axis=-1)
    assert np.median(error) < 3.0 and (error <= 6).mean() >= 0.85, error.round(1)
    predicted = np.array([f.points for f in found])
    assert (side_of(predicted, 1) == side_of(points[held], 1)).mean() >= 0.85  # left stays left
    confidence = np.array([f.confidence for f in found])
    assert ((confidence >= 0) & (confidence <= 1)).all() and np.median(confidence) > 0.3
    assert told[0] == 0.0 and told[-1] == 1.0 and told == sorted(told)
    assert model.steps == QUICK_STEPS and not model.warm_started
    # A frame the user labelled in part: their point is held, the others solved around it.
    frame = held[int(np.argmax(error.max(axis=1)))]
    worst = int(np.argmax(np.linalg.norm(predict_any(model, frames[frame]).points - points[frame], axis=-1)))
    fixed = np.full_like(points[frame], np.nan)
    fixed[worst] = points[frame, worst] + 0.5
    completed = predict_any(model, frames[frame], fixed)
    np.testing.assert_array_equal(completed.points[worst], fixed[worst])
    assert completed.confidence[worst] == 1.0 and completed.points.shape == points[frame].shape


@needs_torch
def test_training_stops_when_progress_raises() -> None:
    from tui_mocap.learning.network.training import train_network

    class Stop(Exception):
        pass

    def stop_halfway(fraction: float, what: str) -> None:
        if fraction > 0.5:
            raise Stop()

    frames, points = generated_animal(4)
    with pytest.raises(Stop):
        train_network(NAMES, None, frames, points, stop_halfway, steps=40)


@needs_torch
def test_a_network_round_trips_through_the_cache(tmp_path: Path) -> None:
    from tui_mocap.learning.network.training import train_network

    frames, points = generated_animal(4)
    model = train_network(NAMES, None, frames[:3], points[:3], steps=3)
    signature = training_signature(NAMES, None, frames[:3], points[:3], "network")
    write_model(tmp_path, signature, model)
    with np.load(tmp_path / "prelabel_network.npz", allow_pickle=False) as archive:  # plain arrays, nothing pickled
        assert str(archive["kind"]) == "network" and all(archive[key].dtype != object for key in archive.files)
    again = read_model(tmp_path, signature)
    assert method_of(again) == "network" and again.architecture == model.architecture and again.scale == model.scale
    assert again.weights.keys() == model.weights.keys()
    assert all(np.array_equal(again.weights[k], model.weights[k]) for k in model.weights)
    np.testing.assert_allclose(predict_any(again, frames[3]).points, predict_any(model, frames[3]).points, atol=1e-4)
    assert read_model(tmp_path, training_signature(NAMES, None, frames[:3], points[:3], "patches")) is None
    assert method_of(read_model(tmp_path, None)) == "network"  # what a warm start reads
    # The quick patch learner keeps its own file: the network that took minutes stays.
    patches = train_any(NAMES, None, frames[:3], points[:3], method="patches")
    write_model(tmp_path, training_signature(NAMES, None, frames[:3], points[:3], "patches"), patches)
    assert method_of(read_model(tmp_path, signature)) == "network"
    assert method_of(read_model(tmp_path, None, "patches")) == "patches"


@needs_torch
def test_a_warm_start_learns_on_from_the_previous_network() -> None:
    from tui_mocap.learning.network.training import train_network

    frames, points = generated_animal(16)
    held = np.arange(1, 16, 2)
    first = train_network(NAMES, None, [frames[i] for i in (0, 4, 8, 12)], points[[0, 4, 8, 12]], steps=QUICK_STEPS)
    more = np.arange(0, 16, 2)
    few = QUICK_STEPS // 6
    cold = train_network(NAMES, None, [frames[i] for i in more], points[more], steps=few)
    warm_few = train_network(NAMES, None, [frames[i] for i in more], points[more], start=first, steps=few)
    assert warm_few.warm_started and warm_few.steps == first.steps + few and not cold.warm_started

    def median_error(model) -> float:
        found = np.array([predict_any(model, frames[i]).points for i in held])
        return float(np.median(np.linalg.norm(found - points[held], axis=-1)))

    assert median_error(warm_few) < 0.5 * median_error(cold)
    assert median_error(warm_few) < 2.0


@needs_torch
def test_a_second_learn_in_a_project_starts_from_the_cached_network(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from test_prelabel import placed_session

    from tui_mocap.learning.network import training

    monkeypatch.setattr(training, "STEPS", 20)
    monkeypatch.setattr(training, "WARM_STEPS", 10)
    session, truth = placed_session(tmp_path)
    try:
        said: list[str] = []
        first = session.compute_prelabel(session.plan_prelabel(), lambda fraction, what: said.append(what), "network")
        assert method_of(first.model) == "network" and not first.model.warm_started and "training the network" in said
        session.apply_prelabel(first)
        session.select_frame(4)
        session.select_joint(2)
        session.place(*(truth[4, 2] + 1.0))  # a moved label: learnt on from the last network
        second = session.compute_prelabel(session.plan_prelabel(), method="network")
        assert second.model.warm_started and second.model.steps == 30
        assert "(the network, learning on from the last one, " in session.apply_prelabel(second)
        said.clear()
        again = session.compute_prelabel(session.plan_prelabel(), lambda fraction, what: said.append(what), "network")
        assert "the model learnt from these labels before" in said and "training the network" not in said
        np.testing.assert_allclose(again.points, second.points, atol=1e-4)
        patches = session.compute_prelabel(session.plan_prelabel(), method="patches")
        assert method_of(patches.model) == "patches"  # the other learner's model is not reused
    finally:
        session.project.close()


@needs_torch
def test_prelabel_a_dlc_folder_with_the_network(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    from test_prelabel import labelled_folder

    from tui_mocap.cli import main
    from tui_mocap.formats.dlc_csv import read_dlc_csv
    from tui_mocap.learning.network import training

    monkeypatch.setattr(training, "STEPS", 20)
    csv_path, _, _ = labelled_folder(tmp_path)
    out = tmp_path / "predicted.csv"
    assert main(["prelabel", str(csv_path), "-o", str(out), "--method", "network"]) == 0
    assert "learnt from 3 frames, predicted 5 rows" in capsys.readouterr().err
    predicted = read_dlc_csv(out, likelihood_threshold=0.0)
    assert np.isfinite(predicted.points).all()
