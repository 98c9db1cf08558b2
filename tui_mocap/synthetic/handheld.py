"""A clip as a hand-held camera films it: a textured background, a skeleton drawn on top
as the subject, and a known camera path (a pan following the subject plus a smooth random
shake), so camera-motion estimation has ground truth.

The world is a large flat picture; the camera at frame ``f`` is a similarity ``C_f``
mapping world pixels into frame ``f``: turned by the shake's roll about the picture's
centre, and centred on a point that pans after the subject. A static camera is ``C_0``
held still, so the true frame-to-reference transform is ``C_0 @ inv(C_f)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..annotation.skeleton_definition import SkeletonDefinition
from ..kinematics import positions as world_positions
from ..motion import Motion
from ..annotation.skeleton_definition import JointSpec


@dataclass(frozen=True)
class CameraPath:
    roll_degrees: float = 1.5  # peak of the smooth random roll
    shake_pixels: float = 3.0  # peak of the smooth random translation
    shake_frames: float = 4.0  # how smooth the shake is (Gaussian sigma, frames)
    pan: bool = True  # follow the subject's horizontal travel
    pan_lag_frames: float = 8.0


@dataclass(frozen=True)
class HandheldClip:
    frames: list[np.ndarray]  # BGR uint8, (height, width, 3)
    points: np.ndarray  # (frames, joints, 2) the subject as filmed, frame pixels
    static_points: np.ndarray  # (frames, joints, 2) as a static camera (the first frame's) films it
    truth: np.ndarray  # (frames, 3, 3) frame f's pixels -> the first frame's pixels
    definition: SkeletonDefinition
    subject_size: float  # pixels: the median diagonal of the subject's bounding box
    size: tuple[int, int]
    cut_at: int | None = None


def side_view(motion: Motion, pixels_per_unit: float) -> np.ndarray:
    """The motion's points ``(frames, points, 2)`` in world pixels, seen side-on: the
    horizontal axis is whichever of X or Z the root travels further along; rows grow down."""
    world = world_positions(motion)
    travel = np.ptp(world[:, 0, [0, 2]], axis=0)
    horizontal = world[..., 0] if travel[0] >= travel[1] else world[..., 2]
    return np.stack([horizontal * pixels_per_unit, -world[..., 1] * pixels_per_unit], axis=-1)


def distinct_points(motion: Motion, end_names: dict[str, str] | None = None) -> tuple[SkeletonDefinition, np.ndarray]:
    """A mark-up skeleton of the motion's FK points (joints, then End Sites) without the
    points that sit on their parent (zero offsets, as a dog's Spine on its Hips): nobody
    can mark those apart. Returns the definition and the kept points' indices."""
    skeleton = motion.skeleton
    end_names = end_names or {}
    names = skeleton.names + [end_names.get(n, n) for n in skeleton.end_site_names]
    parents = [j.parent for j in skeleton.joints] + [s.parent for s in skeleton.end_sites]
    offsets = [j.offset for j in skeleton.joints] + [s.offset for s in skeleton.end_sites]
    lengths = [float(np.linalg.norm(o)) for o in offsets]
    stand_in = list(range(len(names)))  # the kept point a dropped point is drawn at
    kept: list[int] = []
    specs = []
    for index, parent in enumerate(parents):
        if parent >= 0 and lengths[index] <= 1e-9:
            stand_in[index] = stand_in[parent]
            continue
        kept.append(index)
        parent_name = None if parent < 0 else names[stand_in[parent]]
        specs.append(JointSpec(names[index], parent_name, None if parent < 0 else lengths[index]))
    return SkeletonDefinition(tuple(specs), "ZXY"), np.array(kept, np.int64)


def _smooth_random(rng: np.random.Generator, frames: int, sigma: float, peak: float, dims: int = 1) -> np.ndarray:
    noise = rng.standard_normal((frames + 8 * int(sigma) + 8, dims)).astype(np.float64)
    smooth = cv2.GaussianBlur(noise, (1, 0), sigmaX=0.1, sigmaY=sigma)[4 * int(sigma) + 4:][:frames]
    smooth -= smooth[0]
    top = np.abs(smooth).max()
    return smooth * (peak / top if top > 0 else 0.0)


def _texture(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """Grey texture with detail at several scales: corners everywhere, as on grass or a wall."""
    height, width = shape
    image = np.zeros(shape, np.float32)
    for sigma, weight in ((1.5, 1.0), (4.0, 1.0), (12.0, 0.8)):
        layer = cv2.GaussianBlur(rng.standard_normal(shape).astype(np.float32), (0, 0), sigma)
        image += weight * layer / max(float(layer.std()), 1e-6)
    return np.clip(120 + 22 * image, 0, 255)


def camera_matrices(centres: np.ndarray, roll_degrees: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Similarities ``(frames, 3, 3)`` mapping world pixels into each frame, whose centre
    shows world point ``centres[f]`` turned by ``roll_degrees[f]``.

    >>> camera_matrices(np.array([[50.0, 20.0]]), np.array([0.0]), (100, 40))[0] @ [50.0, 20.0, 1.0]
    array([50., 20.,  1.])
    """
    width, height = size
    angle = np.radians(roll_degrees)
    c, s = np.cos(angle), np.sin(angle)
    matrices = np.zeros((len(centres), 3, 3))
    matrices[:, 0, 0], matrices[:, 0, 1], matrices[:, 1, 0], matrices[:, 1, 1] = c, -s, s, c
    matrices[:, 2, 2] = 1.0
    rotated = np.einsum("fij,fj->fi", matrices[:, :2, :2], centres)
    matrices[:, 0, 2] = width / 2 - rotated[:, 0]
    matrices[:, 1, 2] = height / 2 - rotated[:, 1]
    return matrices


def handheld_clip(motion: Motion, size: tuple[int, int] = (640, 360), frames: int | None = None,
                  path: CameraPath | None = None, subject_fraction: float = 0.45, seed: int = 0,
                  cut_at: int | None = None, blur: bool = False, background: str = "textured",
                  end_names: dict[str, str] | None = None) -> HandheldClip:
    """Film ``motion`` side-on with a hand-held camera.

    ``subject_fraction`` sizes the subject against the picture's height; ``cut_at`` cuts to
    another place (another background, the camera elsewhere) from that frame on; ``blur``
    smears each frame along its motion, as a slow shutter does; ``background`` is
    "textured", "plain" (a featureless grey wall) or "moving" (every part of it moving its own
    way each frame, as water does).

    >>> from tui_mocap.synthetic import trotting_horse
    >>> clip = handheld_clip(trotting_horse(frames=6), size=(160, 90))
    >>> len(clip.frames), clip.points.shape, clip.truth.shape
    (6, (6, 29, 2), (6, 3, 3))
    """
    path = path or CameraPath()
    count = motion.frame_count if frames is None else min(frames, motion.frame_count)
    width, height = size
    rng = np.random.default_rng(seed)
    raw = side_view(motion, 1.0)[:count]
    extent = np.ptp(raw.reshape(-1, 2)[np.isfinite(raw.reshape(-1, 2)).all(axis=1)], axis=0)
    pixels_per_unit = subject_fraction * height / max(float(np.median(np.ptp(raw[..., 1], axis=1))), 1e-6)
    world = raw * pixels_per_unit
    # World origin: the subject starts in the middle of a picture that spans its whole path.
    margin = np.array([width, height], np.float64) * 1.5
    world -= world.reshape(-1, 2).min(axis=0) - margin
    root = world[:, 0]
    centre_y = float(np.median(world[..., 1]))
    if path.pan:
        alpha = 1.0 / max(path.pan_lag_frames, 1.0)
        follow = np.empty(count)
        follow[0] = root[0, 0]
        for f in range(1, count):  # a camera operator lagging behind the subject
            follow[f] = follow[f - 1] + alpha * (root[f, 0] - follow[f - 1])
    else:
        follow = np.full(count, root[0, 0])
    shake = _smooth_random(rng, count, path.shake_frames, path.shake_pixels, 2)
    roll = _smooth_random(rng, count, path.shake_frames, path.roll_degrees)[:, 0]
    centres = np.column_stack([follow, np.full(count, centre_y)]) + shake
    cameras = camera_matrices(centres, roll, size)
    world_size = (int(np.ceil(world[..., 0].max() + margin[0])), int(np.ceil(world[..., 1].max() + margin[1])))
    if background == "plain":
        scenery = [np.full((world_size[1], world_size[0]), 128.0, np.float32)]
    else:
        scenery = [_texture(rng, (world_size[1], world_size[0]))]
    if cut_at is not None:
        scenery.append(_texture(np.random.default_rng(seed + 1), (world_size[1], world_size[0])))
        jump = np.array([[1, 0, -0.3 * width], [0, 1, 0.2 * height], [0, 0, 1.0]])
        cameras[cut_at:] = jump @ cameras[cut_at:]
    truth = np.einsum("ij,fjk->fik", cameras[0], np.linalg.inv(cameras))
    if cut_at is not None:
        truth[cut_at:] = np.einsum("ij,fjk->fik", cameras[cut_at], np.linalg.inv(cameras[cut_at:]))

    definition, kept = distinct_points(motion, end_names)
    world = world[:, kept]
    points = _project(cameras, world)
    static_points = _project(np.repeat(cameras[:1], count, axis=0), world)
    subject_texture = _texture(np.random.default_rng(seed + 7), (world_size[1], world_size[0])) * 0.6 + 20
    thickness = max(int(round(0.05 * subject_fraction * height * 2)), 2)
    parents = definition.parents
    images = []
    for f in range(count):
        affine = cameras[f][:2]
        scene = scenery[1 if cut_at is not None and f >= cut_at else 0]
        picture = cv2.warpAffine(scene, affine, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
        if background == "moving":
            picture = _churn(picture, rng)
        # The subject's own texture moves with the subject, so it is not mistaken for the background.
        carried = cameras[f] @ np.array([[1, 0, root[f, 0] - root[0, 0]], [0, 1, root[f, 1] - root[0, 1]], [0, 0, 1.0]])
        body_texture = cv2.warpAffine(subject_texture, carried[:2], size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
        body = np.zeros((height, width), np.uint8)
        for joint in np.flatnonzero(parents >= 0):
            a = points[f, parents[joint]]
            b = points[f, joint]
            cv2.line(body, (int(round(a[0] * 16)), int(round(a[1] * 16))), (int(round(b[0] * 16)), int(round(b[1] * 16))),
                     255, thickness, cv2.LINE_AA, shift=4)
        alpha = body.astype(np.float32) / 255
        picture = picture * (1 - alpha) + body_texture * alpha
        if blur and f > 0:
            picture = _motion_blur(picture, truth[f - 1], truth[f], size)
        grey = np.clip(picture, 0, 255).astype(np.uint8)
        images.append(cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR))
    from ..stabilize.subject_mask import subject_size

    return HandheldClip(images, points, static_points, truth, definition, subject_size(static_points), size, cut_at)


def _churn(picture: np.ndarray, rng: np.random.Generator, reach: float = 8.0, sigma: float = 15.0) -> np.ndarray:
    """The picture pushed about by a fresh smooth random displacement field."""
    height, width = picture.shape
    field = [cv2.GaussianBlur(rng.standard_normal((height, width)).astype(np.float32), (0, 0), sigma) for _ in range(2)]
    field = [f * (reach / max(float(np.abs(f).max()), 1e-6)) for f in field]
    grid_x, grid_y = np.meshgrid(np.arange(width, dtype=np.float32), np.arange(height, dtype=np.float32))
    return cv2.remap(picture, grid_x + field[0], grid_y + field[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)


def _project(cameras: np.ndarray, world: np.ndarray) -> np.ndarray:
    return np.einsum("fij,fpj->fpi", cameras[:, :2, :2], world) + cameras[:, None, :2, 2]


def _motion_blur(picture: np.ndarray, before: np.ndarray, now: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Smear along the image motion at the picture's centre since the previous frame (at
    least 4 pixels, as a slow shutter on a moving camera does)."""
    centre = np.array([size[0] / 2, size[1] / 2, 1.0])
    step = (np.linalg.inv(before) @ now @ centre)[:2] - centre[:2]
    length = max(float(np.hypot(*step)), 4.0)
    direction = step / np.hypot(*step) if np.hypot(*step) > 1e-6 else np.array([1.0, 0.0])
    side = int(np.ceil(length)) | 1
    kernel = np.zeros((side, side), np.float32)
    middle = side // 2
    ends = np.round(np.array([middle, middle]) + np.outer([-0.5, 0.5], direction * length)).astype(int)
    cv2.line(kernel, tuple(int(v) for v in ends[0]), tuple(int(v) for v in ends[1]), 1.0, 1)
    return cv2.filter2D(picture, -1, kernel / kernel.sum())
