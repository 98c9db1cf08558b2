"""What the pre-labelling benches build: the rendered labelled sets (labels on the limbs
drawn, limbs hiding each other, a camera that moves) and the clicks counter on a tiny
grabbed-frames project."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from markup_projects import horse_frames, make_project

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from bench_prelabel_clicks import count_clicks  # noqa: E402
from prelabel_rendered import swapped  # noqa: E402
from rendered_scenes import CAMERAS, CAPTURES, render_capture, spread_frames  # noqa: E402


@pytest.mark.parametrize("capture, camera", [(CAPTURES[0], CAMERAS[0]), (CAPTURES[2], CAMERAS[1])],
                         ids=["dog level", "human above"])
def test_rendered_labels_land_on_the_limbs_drawn(corpus: Path, capture, camera) -> None:
    frames = spread_frames(200, 4)
    rendered = render_capture(capture, camera, frames, corpus, sides_differ=True)
    width, height = camera.size
    assert all(image.shape == (height, width, 3) for image in rendered.images)
    assert rendered.points.shape == (4, len(capture.parts), 2) and (rendered.parents < 0).sum() == 1
    inside = (rendered.points >= 0).all(-1) & (rendered.points[..., 0] < width) & (rendered.points[..., 1] < height)
    assert inside.all()
    # Both bodies are reddish (red above green); the field under them is green.
    pixels = np.array([[image[int(round(y)), int(round(x))] for x, y in points]
                       for image, points in zip(rendered.images, rendered.points)]).astype(int)
    assert (pixels[..., 2] > pixels[..., 1]).all()
    corners = np.array([image[:20, :20].reshape(-1, 3) for image in rendered.images]).astype(int)
    assert (corners[..., 1] > corners[..., 2]).mean() > 0.9
    # Some labelled points are hidden behind another limb, most are on their own.
    assert 0.3 < rendered.visible.mean() < 1.0
    # The camera moves: the background behind the same corner changes from frame to frame.
    assert not np.array_equal(rendered.images[0][:20, :20], rendered.images[1][:20, :20])


def test_swaps_count_only_pairs_that_traded_places() -> None:
    truth = np.array([[[0.0, 0.0], [40.0, 0.0], [80.0, 0.0]]] * 2)
    predicted = truth.copy()
    predicted[0, [1, 2]] = truth[0, [2, 1]] + 1.0  # traded places
    predicted[1, 1] = truth[1, 2]  # both on one side: wrong, but not a swap
    assert swapped(predicted, truth, [(1, 2)]).tolist() == [[True], [False]]


def test_clicks_counted_on_a_tiny_project(tmp_path: Path) -> None:
    images, truth, _ = horse_frames(5)
    # Frame 5 is frame 0 again: every joint predicted there is where the user put it.
    images, truth = images + [images[0]], np.concatenate([truth, truth[:1]])
    folder = tmp_path / "horse.mocap"
    make_project(folder, images)
    count = count_clicks(folder, truth, np.array([0, 2]), visits=(1, 4))
    joints = truth.shape[1]
    assert count.marked == 2 and count.needed == 4 * joints
    assert joints <= count.saved <= count.needed
    wrong = count.needed - count.saved
    assert count.wrong_first[4] == wrong and count.wrong_random[4] == pytest.approx(wrong)
    assert 0 <= count.wrong_first[1] <= wrong and count.wrong_random[1] == pytest.approx(wrong / 4)
    assert 0 <= count.carried <= count.needed and count.seconds > 0


def test_the_patch_learner_finds_a_body_the_turning_camera_shows_differently(corpus: Path) -> None:
    """The rendered elephant, filmed by a camera going 70 degrees round it over a textured
    field: the labelled bodies' mean does not find them all, so some are kept as templates of
    their own, and the held-out frames are found (their median error was ~230 px before)."""
    from prelabel_rendered import FRAMES_RENDERED, split
    from rendered_scenes import capture_frames

    from tui_mocap.learning.locate import LOCATE_HEADINGS
    from tui_mocap.learning.model import predict, train

    capture = CAPTURES[1]
    assert "elephant" in capture.label
    _, learn, held = split()
    rendered = render_capture(capture, CAMERAS[0], spread_frames(capture_frames(capture, corpus), FRAMES_RENDERED), corpus,
                              sides_differ=True, seed=1)  # the bench's "elephant level 640x480 L/R"
    model = train(rendered.names, rendered.parents, [rendered.images[i] for i in learn], rendered.points[learn])
    assert len(model.body.templates) > 2 * LOCATE_HEADINGS  # bodies of their own beside the mean
    error = np.array([np.linalg.norm(predict(model, rendered.images[i]).points - rendered.points[i], axis=-1)
                      for i in held[::8]])
    assert np.median(error) < 10.0
