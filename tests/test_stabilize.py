"""Camera motion from the background: the synthetic hand-held clip, cuts, bad backgrounds."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from tui_mocap.stabilize import (CUT, WEAK, FeaturelessBackgroundError, MovingBackgroundError, TrackingSettings,
                                 apply_homography, estimate_camera_motion, intrinsics, stabilize_points,
                                 subject_mask_from_points, transforms_for_frames)
from tui_mocap.stabilize.camera_motion import CameraMotionError
from tui_mocap.stabilize.tracker import corner_strength_floor
from tui_mocap.synthetic import trotting_horse
from tui_mocap.synthetic.bare_wall_pan import bare_wall_pan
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


def _dimmed(frames, light: float, contrast: float, noise: float, seed: int = 0):
    """The frames as a dim evening films them: less light, less contrast, sensor noise."""
    rng = np.random.default_rng(seed)
    out = []
    for frame in frames:
        pixels = frame.astype(np.float32) * light
        mean = float(pixels.mean())
        out.append(np.clip(np.round(mean + contrast * (pixels - mean) + rng.normal(0, noise, pixels.shape)), 0, 255).astype(np.uint8))
    return out


def test_a_dim_low_contrast_pan_is_followed_on_every_frame():
    from tui_mocap.synthetic.handheld import CameraPath

    clip = handheld_clip(trotting_horse(frames=60), size=SIZE, path=CameraPath(pan_lag_frames=4.0))
    frames = _dimmed(clip.frames, light=0.3, contrast=0.5, noise=1.5)  # grey contrast ~5 levels, as a dim clip
    assert cv2.cvtColor(frames[0], cv2.COLOR_BGR2GRAY).std() < 6.0
    assert np.ptp(clip.truth[:, 0, 2]) > 100  # the camera pans
    motion = estimate_camera_motion(frames, len(frames), clip.size, _mask(clip))
    corners = np.array([[0.0, 0.0], [SIZE[0], 0.0], [0.0, SIZE[1]], [SIZE[0], SIZE[1]]])
    error = [np.abs(apply_homography(m, corners) - apply_homography(t, corners)).max() for m, t in zip(motion.transforms, clip.truth)]
    assert motion.cuts == [] and max(error) < 0.5


def test_frames_without_corners_are_followed_by_the_whole_picture_not_held_nor_cut():
    frames, truth = bare_wall_pan(size=SIZE)
    motion = estimate_camera_motion(frames, len(frames), SIZE)
    assert motion.cuts == []
    followed_by_picture = motion.inliers == 0
    assert followed_by_picture[40:70].all() and (motion.status[followed_by_picture] == WEAK).all()
    assert any("followed by the whole picture's step" in note for note in motion.notes)
    # The motion follows the true pan on every frame, the steps too, and no frame repeats the last.
    error = np.abs(motion.transforms[:, :2, 2] - truth[:, :2, 2]).max(axis=1)
    step_error = np.abs(np.diff(motion.transforms[:, :2, 2], axis=0) - np.diff(truth[:, :2, 2], axis=0)).max(axis=1)
    assert error.max() < 2.0 and step_error.max() < 0.3
    assert not any(np.allclose(a, b) for a, b in zip(motion.transforms, motion.transforms[1:]))


def test_the_corner_floor_follows_the_picture_noise():
    rng = np.random.default_rng(7)
    scene = cv2.GaussianBlur(rng.standard_normal((180, 320)).astype(np.float32), (0, 0), 1.5)
    scene = scene / scene.std()
    settings = TrackingSettings()

    def picture(contrast: float, noise: float) -> np.ndarray:
        return np.clip(np.round(100 + contrast * scene + rng.normal(0, noise, scene.shape)), 0, 255).astype(np.uint8)

    def kept(grey: np.ndarray) -> int:
        found = cv2.goodFeaturesToTrack(grey, 200, settings.corner_quality, 8, blockSize=3).reshape(-1, 2)
        xs, ys = np.round(found).astype(int).T
        return int((cv2.cornerMinEigenVal(grey, 3)[ys, xs] >= corner_strength_floor(grey, settings)).sum())

    dim = picture(4.0, 1.0)  # four grey levels of contrast: the fixed floor of 0.0005 passed a handful
    assert kept(dim) >= 150
    assert kept(picture(0.0, 1.5)) == kept(picture(0.0, 3.0)) == 0  # noise alone, at any level
    assert corner_strength_floor(picture(0.0, 3.0), settings) > 3 * corner_strength_floor(picture(0.0, 1.5), settings)


def test_the_steadied_camera_neither_jitters_nor_drifts_on_the_synthetic_clip():
    clip = _clip()
    motion = estimate_camera_motion(clip.frames, len(clip.frames), clip.size, _mask(clip))
    corners = np.array([[0.0, 0.0], [SIZE[0], 0.0], [0.0, SIZE[1]], [SIZE[0], SIZE[1]]])
    error = np.array([apply_homography(m, corners) - apply_homography(t, corners) for m, t in zip(motion.transforms, clip.truth)])
    jitter = np.linalg.norm(np.diff(error, axis=0), axis=2).mean(axis=1)
    assert np.median(jitter) < 0.03 and np.linalg.norm(error, axis=2).max() < 0.5
