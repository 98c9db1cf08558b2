"""The camera that filmed the marks: orthographic (scaled) or pinhole.

Coordinate convention (camera coordinates, used throughout the reconstruction):
X to the image's right, Y to the image's top, Z towards the viewer; a pinhole camera sits
at the origin and looks along -Z, so every point in front of it has Z < 0 and its
distance along the optical axis is ``-Z``. Image pixels: ``u`` to the right, ``v`` down,
``(0, 0)`` at the top-left corner of the top-left pixel; the principal point is the image
centre ``(width / 2, height / 2)``.

Pinhole: ``u = cx + f X / -Z``, ``v = cy - f Y / -Z`` with the focal length in pixels
``f = (width / 2) / tan(fov / 2)`` for the horizontal field of view ``fov``.
Orthographic: ``u = cx + s X``, ``v = cy - s Y`` for ``s`` pixels per unit; depth is lost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ORTHOGRAPHIC = "orthographic"
PINHOLE = "pinhole"


class CameraModelError(ValueError):
    """A camera that cannot exist (a field of view outside (0, 180), an empty image)."""


@dataclass(frozen=True)
class CameraModel:
    kind: str = ORTHOGRAPHIC
    fov_degrees: float | None = None  # horizontal field of view; pinhole only
    image_size: tuple[int, int] | None = None  # (width, height) pixels; pinhole needs it

    def __post_init__(self) -> None:
        if self.kind not in (ORTHOGRAPHIC, PINHOLE):
            raise CameraModelError(f"camera must be {ORTHOGRAPHIC} or {PINHOLE}, got {self.kind!r}")
        if self.kind == PINHOLE:
            if self.fov_degrees is None or not 0.0 < float(self.fov_degrees) < 180.0:
                raise CameraModelError(f"field of view must be between 0 and 180 degrees, got {self.fov_degrees!r}")
            if self.image_size is None:
                raise CameraModelError("a pinhole camera needs the image size (width x height)")
        if self.image_size is not None and (len(self.image_size) != 2 or min(self.image_size) <= 0):
            raise CameraModelError(f"image size must be two positive numbers, got {self.image_size!r}")

    @classmethod
    def pinhole(cls, fov_degrees: float, image_size: tuple[int, int]) -> "CameraModel":
        return cls(PINHOLE, float(fov_degrees), (int(image_size[0]), int(image_size[1])))

    @property
    def is_pinhole(self) -> bool:
        return self.kind == PINHOLE

    @property
    def principal_point(self) -> np.ndarray:
        """``(cx, cy)``: the image centre (the origin when the size is unknown)."""
        if self.image_size is None:
            return np.zeros(2)
        return np.array([self.image_size[0] / 2.0, self.image_size[1] / 2.0])

    @property
    def focal_pixels(self) -> float:
        """Focal length in pixels.

        >>> round(CameraModel.pinhole(90.0, (1000, 500)).focal_pixels, 6)
        500.0
        """
        if not self.is_pinhole:
            raise CameraModelError("an orthographic camera has no focal length")
        return (self.image_size[0] / 2.0) / math.tan(math.radians(self.fov_degrees) / 2.0)

    def describe(self) -> str:
        """
        >>> CameraModel.pinhole(60, (1280, 720)).describe()
        'pinhole, 60 deg horizontal field of view, 1280x720'
        """
        if not self.is_pinhole:
            return ORTHOGRAPHIC
        return f"pinhole, {self.fov_degrees:g} deg horizontal field of view, {self.image_size[0]}x{self.image_size[1]}"


def project(camera: CameraModel, points: np.ndarray, pixels_per_unit: float = 1.0) -> np.ndarray:
    """Camera coordinates ``(..., 3)`` to image pixels ``(..., 2)``.

    >>> cam = CameraModel.pinhole(90.0, (200, 100))
    >>> project(cam, np.array([1.0, -1.0, -2.0])).round(9).tolist()
    [150.0, 100.0]
    >>> project(CameraModel(), np.array([1.0, 2.0, 5.0]), 10.0).tolist()
    [10.0, -20.0]
    """
    points = np.asarray(points, dtype=np.float64)
    cx, cy = camera.principal_point
    if camera.is_pinhole:
        factor = camera.focal_pixels / -points[..., 2]
    else:
        factor = np.full(points.shape[:-1], float(pixels_per_unit))
    return np.stack([cx + factor * points[..., 0], cy - factor * points[..., 1]], axis=-1)


def unproject(camera: CameraModel, pixels: np.ndarray, distance: np.ndarray | float,
              pixels_per_unit: float = 1.0) -> np.ndarray:
    """Image pixels ``(..., 2)`` to camera coordinates at ``distance`` along the optical axis
    (pinhole: the point on the pixel's ray with ``Z = -distance``; orthographic: ``Z = -distance``
    straight behind the pixel). Inverse of :func:`project`.

    >>> cam = CameraModel.pinhole(90.0, (200, 100))
    >>> unproject(cam, np.array([150.0, 0.0]), 2.0).round(9).tolist()
    [1.0, 1.0, -2.0]
    """
    pixels = np.asarray(pixels, dtype=np.float64)
    distance = np.broadcast_to(np.asarray(distance, dtype=np.float64), pixels.shape[:-1])
    cx, cy = camera.principal_point
    if camera.is_pinhole:
        factor = distance / camera.focal_pixels
    else:
        factor = np.full(pixels.shape[:-1], 1.0 / float(pixels_per_unit))
    return np.stack([(pixels[..., 0] - cx) * factor, (cy - pixels[..., 1]) * factor, -distance], axis=-1)


def rays(camera: CameraModel, pixels: np.ndarray) -> np.ndarray:
    """Unit directions ``(..., 3)`` from a pinhole camera's centre through ``pixels``.

    >>> rays(CameraModel.pinhole(90.0, (200, 100)), np.array([100.0, 50.0])).tolist()
    [0.0, 0.0, -1.0]
    """
    direction = unproject(camera, pixels, 1.0)
    return direction / np.linalg.norm(direction, axis=-1, keepdims=True)
