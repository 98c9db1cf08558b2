"""Training samples for the network, with numpy and OpenCV only: frames in colour at the
working scale (the labelled pose about ``WORKING_POSE_PX`` across), each crop one affine
warp of a frame (shift, turn, zoom, mirror image with the left and right parts traded),
brightness, contrast, colour balance, blur and noise on top, and each part's Gaussian
target map."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..body_frame import apply_affine
from ..exemplars import scaled
from ..features import grey

WORKING_POSE_PX = 72.0  # the labelled pose's size in the network's input
MAX_UPSCALE = 2.0  # a tiny animal is enlarged at most this much (the cost grows with the square)
STRIDE = 2  # input pixels per target-map pixel
SIGMA = 1.5  # the target's spread, in map pixels
TURNING = 0.9  # labels whose headings agree less than this (mean resultant length) show the animal turning
ROTATION_MARGIN = np.radians(20.0)  # turns beyond those labelled, for a subject that barely turns
ZOOM_RANGE = 0.15  # crops are zoomed by up to this fraction either way
BACKGROUND_SHARE = 0.25  # crops anywhere in the frame, so that the rest of the scene scores low
COLOUR_JITTER = 0.15  # each colour's gain (log) and offset vary by up to this: light and white balance change
GREY_SHARE = 0.15  # crops shown without colour, so that shape is learnt as well as colour


def working_scale(pose_px: float) -> float:
    """The factor taking frames to the network's working scale.

    >>> working_scale(144.0), working_scale(10.0)
    (0.5, 2.0)
    """
    return float(min(MAX_UPSCALE, WORKING_POSE_PX / max(pose_px, 1.0)))


def prepared(image: np.ndarray, scale: float, channels: int = 3) -> np.ndarray:
    """A frame as the network reads it, ``(h, w, channels)`` at the working scale: grey
    (``channels`` 1) or its colours (a grey frame's one channel repeated), each channel
    less its mean, all over the one spread, so that colours keep their relations.

    >>> frame = prepared(np.arange(16, dtype=np.uint8).reshape(4, 4), 0.5)
    >>> frame.shape, round(float(frame.mean()), 6) + 0.0
    ((2, 2, 3), 0.0)
    >>> prepared(np.zeros((4, 4, 3), np.uint8), 1.0, channels=1).shape
    (4, 4, 1)
    """
    if channels == 1 or image.ndim == 2:
        frame = grey(image)[:, :, None]
    else:
        frame = image[..., :3].astype(np.float32)
    frame = scaled(frame, scale)
    frame = frame.reshape(frame.shape[0], frame.shape[1], -1)  # OpenCV drops a single channel's axis
    if frame.shape[2] != channels:
        frame = np.repeat(frame, channels, axis=2)
    frame = frame - frame.mean(axis=(0, 1))
    return (frame / max(float(frame.std()), 1e-3)).astype(np.float32)


def rotation_range(points: np.ndarray, heading: tuple[int, int]) -> float:
    """Half the range of turns to train with (radians): the full circle when the labelled
    headings (the line from ``heading[0]`` to ``heading[1]``) show the animal turning,
    else the labelled headings' spread and a margin.

    >>> still = np.array([[[0.0, 0.0], [10.0, 0.0]], [[0.0, 0.0], [10.0, 1.0]]])
    >>> round(float(np.degrees(rotation_range(still, (0, 1)))), 1)
    22.9
    >>> turning = np.array([[[0.0, 0.0], [10.0, 0.0]], [[0.0, 0.0], [-10.0, 0.0]]])
    >>> round(float(np.degrees(rotation_range(turning, (0, 1)))))
    180
    """
    d = points[:, heading[1]] - points[:, heading[0]]
    d = d[np.isfinite(d).all(axis=1)]
    if len(d) == 0:
        return float(np.pi)
    angles = np.arctan2(d[:, 1], d[:, 0])
    mean = np.exp(1j * angles).mean()
    if abs(mean) < TURNING:
        return float(np.pi)
    deviation = np.abs(np.angle(np.exp(1j * angles) / mean))
    return float(min(np.pi, deviation.max() + ROTATION_MARGIN))


def crop_transform(centre: np.ndarray, angle: float, zoom: float, mirror: bool, side: int) -> np.ndarray:
    """The 2x3 affine taking frame pixels to a ``side`` square crop: ``centre`` to the
    crop's middle, turned by ``angle``, zoomed, and mirrored left to right.

    >>> crop_transform(np.array([10.0, 20.0]), 0.0, 1.0, True, 8) @ [11.0, 20.0, 1.0]
    array([2.5, 3.5])
    """
    c, s = np.cos(angle), np.sin(angle)
    linear = zoom * np.array([[c, -s], [s, c]]) @ np.diag([-1.0 if mirror else 1.0, 1.0])
    middle = (side - 1) / 2.0
    return np.hstack([linear, (middle - linear @ centre)[:, None]])


def map_centres(side: int, stride: int = STRIDE) -> np.ndarray:
    """The input-pixel coordinate of each target-map pixel's centre along one axis.

    >>> map_centres(6, 2).tolist()
    [0.5, 2.5, 4.5]
    """
    return np.arange(side // stride) * stride + (stride - 1) / 2.0


def gaussian_maps(points: np.ndarray, side: int, stride: int = STRIDE, sigma: float = SIGMA) -> np.ndarray:
    """``(parts, side/stride, side/stride)`` target maps: 1 at each part's point, falling
    off as a Gaussian of ``sigma`` map pixels; all zero for a part with no point.

    >>> m = gaussian_maps(np.array([[2.5, 0.5], [np.nan, np.nan]]), 6)
    >>> [round(float(v), 2) for v in m[0, 0]], float(m[1].max())
    ([0.8, 1.0, 0.8], 0.0)
    """
    centres = map_centres(side, stride)
    spread = 2.0 * (sigma * stride) ** 2
    dx = (centres[None, :] - points[:, :1]) ** 2
    dy = (centres[None, :] - points[:, 1:]) ** 2
    maps = np.exp(-(dy[:, :, None] + dx[:, None, :]) / spread)
    # The far tails as exact zeros: float32 denormals would slow every later step ~3x.
    return np.where(maps > 1e-6, maps, 0.0).astype(np.float32)


@dataclass(frozen=True)
class Augmentation:
    side: int  # the crop's side in working pixels
    turn: float  # half the range of turns, radians
    partners: np.ndarray  # (parts,) each part's left/right partner (itself when none)


def mirrored_labels(points: np.ndarray, partners: np.ndarray) -> np.ndarray:
    """The labels of a mirror image's parts: a left part is where its right partner was.

    >>> mirrored_labels(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), np.array([0, 2, 1])).tolist()
    [[0.0, 0.0], [2.0, 2.0], [1.0, 1.0]]
    """
    return points[partners]


def sample(frame: np.ndarray, points: np.ndarray, augmentation: Augmentation, rng: np.random.Generator
           ) -> tuple[np.ndarray, np.ndarray]:
    """One augmented crop of a prepared frame and its labels in the crop's pixels
    (``(parts, 2)``, NaN where the frame has none)."""
    side = augmentation.side
    height, width, channels = frame.shape
    labelled = points[np.isfinite(points).all(axis=1)]
    if rng.random() < BACKGROUND_SHARE or not len(labelled):
        centre = rng.uniform((0.0, 0.0), (width - 1.0, height - 1.0))
    else:
        centre = labelled.mean(axis=0) + rng.normal(0.0, 0.2 * side, 2)
    mirror = bool(rng.random() < 0.5)
    angle = float(rng.uniform(-augmentation.turn, augmentation.turn))
    zoom = float(np.exp(rng.uniform(-ZOOM_RANGE, ZOOM_RANGE)))
    affine = crop_transform(centre, angle, zoom, mirror, side)
    crop = cv2.warpAffine(frame, affine, (side, side), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT101)
    crop = crop.reshape(side, side, channels)
    labels = apply_affine(affine, points)
    if mirror:
        labels = mirrored_labels(labels, augmentation.partners)
    return photometric(crop, rng), labels


def photometric(crop: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Contrast, brightness, each colour's gain and offset (and sometimes no colour at all),
    sometimes a blur, and noise, on a prepared (zero-mean) ``(side, side, channels)`` crop."""
    channels = crop.shape[2]
    crop = crop * float(np.exp(rng.uniform(-0.4, 0.4))) + float(rng.uniform(-0.4, 0.4))
    if channels > 1:
        if rng.random() < GREY_SHARE:
            crop = np.repeat(crop.mean(axis=2, keepdims=True), channels, axis=2)
        else:
            crop = crop * np.exp(rng.uniform(-COLOUR_JITTER, COLOUR_JITTER, channels)) \
                + rng.uniform(-COLOUR_JITTER, COLOUR_JITTER, channels)
    if rng.random() < 0.3:
        crop = cv2.GaussianBlur(crop, (0, 0), float(rng.uniform(0.5, 1.5))).reshape(crop.shape)
    noise = float(rng.uniform(0.0, 0.15))
    return (crop + rng.normal(0.0, noise, crop.shape)).astype(np.float32)


def batch(frames: list[np.ndarray], points: np.ndarray, augmentation: Augmentation, rng: np.random.Generator,
          count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``count`` crops ``(count, channels, side, side)``, their target maps ``(count, parts, m, m)``
    and which parts are labelled ``(count, parts)`` (the others are left out of the loss)."""
    side = augmentation.side
    crops = np.empty((count, frames[0].shape[2], side, side), np.float32)
    maps = np.empty((count, points.shape[1], side // STRIDE, side // STRIDE), np.float32)
    known = np.empty((count, points.shape[1]), np.float32)
    for n, chosen in enumerate(rng.integers(0, len(frames), count)):
        crop, labels = sample(frames[chosen], points[chosen], augmentation, rng)
        crops[n] = crop.transpose(2, 0, 1)
        maps[n] = gaussian_maps(labels, side)
        known[n] = np.isfinite(labels).all(axis=1)
    return crops, maps, known
