"""Camera motion from the background: the synthetic hand-held clip, cuts, bad backgrounds."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from tui_mocap.stabilize import (CUT, FeaturelessBackgroundError, MovingBackgroundError, TrackingSettings,
                                 apply_homography, estimate_camera_motion, intrinsics, stabilize_points,
                                 subject_mask_from_points, transforms_for_frames)
from tui_mocap.stabilize.camera_motion import CameraMotionError
from tui_mocap.synthetic import trotting_horse
from tui_mocap.synthetic.handheld import handheld_clip

SIZE = (320, 180)


def _clip(**options):
    return handheld_clip(trotting_horse(frames=40), size=SIZE, **options)


def _mask(clip, step: int = 5):
    keys = np.arange(0, len(clip.frames), step)
    return subject_mask_from_points(keys, clip.points[keys])


def test_the_root_travels_over_the_ground_once_the_camera_is_taken_out():
    clip = _clip()
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))
    stabilized = stabilize_points(clip.points, motion.transforms)
    error = np.linalg.norm(stabilized[:, 0] - clip.static_points[:, 0], axis=1)
    as_filmed = np.linalg.norm(clip.points[:, 0] - clip.static_points[:, 0], axis=1)
    assert motion.cuts == []
    assert np.sqrt(np.mean(error ** 2)) < 0.01 * clip.subject_size
    assert np.sqrt(np.mean(as_filmed ** 2)) > 0.3 * clip.subject_size  # the pan and shake were real
    np.testing.assert_allclose(motion.transforms, clip.truth, atol=0.5)


def test_the_homography_model_follows_the_same_camera():
    clip = _clip()
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip), TrackingSettings(model="homography"))
    corners = np.array([[0.0, 0.0], [SIZE[0], 0.0], [0.0, SIZE[1]], [SIZE[0], SIZE[1]]])
    for f in (10, 39):
        assert np.abs(apply_homography(motion.transforms[f], corners) - apply_homography(clip.truth[f], corners)).max() < 1.0


def test_motion_blur_is_followed():
    clip = _clip(blur=True)
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))
    assert motion.cuts == []
    np.testing.assert_allclose(motion.transforms[-1], clip.truth[-1], atol=0.8)


def test_a_subject_covering_much_of_the_picture():
    clip = _clip(subject_fraction=0.8)
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))
    stabilized = stabilize_points(clip.points, motion.transforms)
    assert np.abs(stabilized - clip.static_points).max() < 0.02 * clip.subject_size


def test_a_cut_starts_a_new_shot_and_is_reported():
    clip = _clip(cut_at=20)
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))
    assert motion.cuts == [20]
    assert motion.status[20] == CUT and motion.segment[19] == 0 and motion.segment[20] == 1
    assert "before frame 21" in motion.notes[0]
    np.testing.assert_allclose(motion.transforms[20:], clip.truth[20:], atol=0.5)  # the new shot has its own reference
    assert transforms_for_frames(motion, [20, 30, 39]).shape == (3, 3, 3)
    with pytest.raises(CameraMotionError, match="cuts to another shot at frame 21"):
        transforms_for_frames(motion, [0, 10, 30])


def test_a_featureless_background_is_refused_with_the_reason():
    clip = _clip(background="plain")
    with pytest.raises(FeaturelessBackgroundError, match="too few features"):
        estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))


def test_sensor_noise_on_a_plain_wall_is_not_texture():
    rng = np.random.default_rng(3)
    frames = [np.clip(128 + rng.normal(0, 1.5, (SIZE[1], SIZE[0])), 0, 255).astype(np.uint8) for _ in range(5)]
    with pytest.raises(FeaturelessBackgroundError):
        estimate_camera_motion(frames, 5, SIZE)


def test_a_background_that_moves_on_its_own_is_refused():
    clip = _clip(background="moving")
    with pytest.raises(MovingBackgroundError, match="moving background"):
        estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))


def test_the_rotation_model_removes_a_turning_pinhole_camera_exactly():
    width, height = 320, 240
    camera = intrinsics(width, height, 60.0)
    rng = np.random.default_rng(5)
    scene = cv2.GaussianBlur(rng.standard_normal((900, 1200)).astype(np.float32), (0, 0), 2.0)
    scene = np.clip(128 + 40 * scene / scene.std(), 0, 255).astype(np.uint8)
    # The scene as a big pinhole picture (same focal length), seen by a camera turning about its centre.
    big = np.array([[camera[0, 0], 0, 600], [0, camera[1, 1], 450], [0, 0, 1.0]])
    frames, truths = [], []
    for f in range(12):
        yaw, pitch, roll = np.radians([0.8 * f, 0.3 * np.sin(f), 0.5 * np.cos(f / 2)])
        rotation = cv2.Rodrigues(np.array([pitch, yaw, roll]))[0]
        to_scene = big @ rotation.T @ np.linalg.inv(camera)  # frame pixels -> scene pixels
        frames.append(cv2.warpPerspective(scene, to_scene, (width, height), flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR))
        truths.append(to_scene)
    truth = np.array([np.linalg.inv(truths[0]) @ t for t in truths])
    motion = estimate_camera_motion(frames, len(frames), (width, height), None, TrackingSettings(model="rotation", fov_degrees=60.0))
    grid = np.array([[x, y] for x in (20.0, 160.0, 300.0) for y in (20.0, 120.0, 220.0)])
    for f in range(len(frames)):
        assert np.abs(apply_homography(motion.transforms[f], grid) - apply_homography(truth[f], grid)).max() < 0.5


def test_frames_of_the_wrong_size_or_too_few_are_reported():
    clip = _clip()
    with pytest.raises(CameraMotionError, match="ended after 40 of the 50"):
        estimate_camera_motion(clip.frames, 50, clip.size, _mask(clip))


def test_a_static_camera_comes_out_still_without_a_mask():
    from tui_mocap.synthetic.handheld import CameraPath

    clip = _clip(path=CameraPath(roll_degrees=0.0, shake_pixels=0.0, pan=False), subject_fraction=0.7)
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size)
    corners = np.array([[0.0, 0.0], [SIZE[0], 0.0], [0.0, SIZE[1]], [SIZE[0], SIZE[1]]])
    drift = max(np.abs(apply_homography(m, corners) - corners).max() for m in motion.transforms)
    assert motion.cuts == [] and drift < 0.5
