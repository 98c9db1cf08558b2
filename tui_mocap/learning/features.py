"""Image features the part detectors learn from, and the augmentations that multiply the
few labelled frames: rotation and scale about the labelled pose, brightness, and mirror
images with left and right swapped."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

FEATURE_CHANNELS = 3  # normalised grey, horizontal and vertical gradient


def grey(image: np.ndarray) -> np.ndarray:
    """A frame as float32 grey, whatever its channels.

    >>> grey(np.zeros((2, 3, 3), np.uint8)).shape
    (2, 3)
    """
    if image.ndim == 3:
        image = cv2.cvtColor(image[..., :3], cv2.COLOR_BGR2GRAY)
    return image.astype(np.float32)


def frame_features(image: np.ndarray) -> np.ndarray:
    """``(FEATURE_CHANNELS, height, width)`` float32: grey and its gradients, each scaled to
    unit spread over the frame, so that lighting and contrast do not change the scores.

    >>> features = frame_features(np.arange(48, dtype=np.uint8).reshape(6, 8))
    >>> features.shape, bool(abs(features[0].mean()) < 1e-5)
    ((3, 6, 8), True)
    """
    level = grey(image)
    level = cv2.GaussianBlur(level, (0, 0), 0.8)
    gx = cv2.Sobel(level, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(level, cv2.CV_32F, 0, 1, ksize=3)
    level = level - level.mean()
    channels = []
    for channel in (level, gx, gy):
        channels.append(channel / max(float(channel.std()), 1e-3))
    return np.stack(channels)


@dataclass(frozen=True)
class Augmentation:
    angle: float  # degrees, anticlockwise in the picture
    scale: float
    gain: float  # brightness factor
    mirror: bool  # flip left-right (and swap the left and right joints)


def augmentations(count: int, seed: int = 0, max_angle: float = 180.0, scale_spread: float = 0.1,
                  gain_spread: float = 0.2, mirror: bool = True) -> list[Augmentation]:
    """``count`` augmentations, the first the identity, the rest spread evenly over angles
    (and alternately mirrored) with random scale and brightness.

    >>> [a.angle for a in augmentations(3, mirror=False)]
    [0.0, -60.0, 60.0]
    """
    rng = np.random.default_rng(seed)
    found = [Augmentation(0.0, 1.0, 1.0, False)]
    angles = np.linspace(-max_angle, max_angle, count, endpoint=False)[1:] if max_angle >= 180.0 else \
        np.linspace(-max_angle, max_angle, max(count - 1, 1))
    for n, angle in enumerate(angles[:count - 1]):
        found.append(Augmentation(float(angle), float(np.exp(rng.uniform(-scale_spread, scale_spread))),
                                  float(np.exp(rng.uniform(-gain_spread, gain_spread))), mirror and n % 2 == 0))
    return found


def augmentation_matrix(augmentation: Augmentation, centre: np.ndarray) -> np.ndarray:
    """The 2x3 affine matrix of ``augmentation`` about ``centre`` (pixels).

    >>> augmentation_matrix(Augmentation(0.0, 1.0, 1.0, True), np.array([10.0, 5.0])) @ [12.0, 5.0, 1.0]
    array([8., 5.])
    """
    matrix = cv2.getRotationMatrix2D((float(centre[0]), float(centre[1])), augmentation.angle, augmentation.scale)
    if augmentation.mirror:
        flip = np.array([[-1.0, 0.0, 2.0 * centre[0]], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        matrix = matrix @ flip
    return matrix


def augmented(image: np.ndarray, points: np.ndarray, augmentation: Augmentation, centre: np.ndarray,
              mirror_of: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The image and its ``(joints, 2)`` points under ``augmentation``; a mirrored image's
    points are renumbered by ``mirror_of`` (each joint's left/right partner, itself if none)."""
    matrix = augmentation_matrix(augmentation, centre)
    height, width = image.shape[:2]
    warped = cv2.warpAffine(image, matrix, (width, height), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    if augmentation.gain != 1.0:
        warped = np.clip(warped.astype(np.float32) * augmentation.gain, 0, 255).astype(image.dtype)
    moved = points @ matrix[:, :2].T + matrix[:, 2]
    if augmentation.mirror:
        moved = moved[mirror_of]
    return warped, moved
