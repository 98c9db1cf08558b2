"""Taking the camera's motion out of 2D points before reconstruction.

Each frame's points are mapped by that frame's transform into the first frame's image,
the world's reference: the root then travels over the ground instead of staying where the
camera kept it, and the camera's roll no longer tilts the body.

Camera models. With the orthographic camera the reconstruction assumes today, a similarity
(or, for a camera moving through a flat scene, a homography) is the whole story. With a
pinhole camera of known horizontal field of view, a camera that only turns moves every
image point by ``K R K^-1`` (K from :func:`.camera_motion.intrinsics`), whatever its depth,
so the ``rotation`` model removes a pure rotation exactly; the rotation is
``K^-1 H K`` (:func:`camera_rotations`) for a pinhole camera model that wants the camera's
orientation per frame instead of image-space points.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .camera_motion import CUT, CameraMotion, CameraMotionError, intrinsics


def stabilize_points(points: np.ndarray, transforms: np.ndarray) -> np.ndarray:
    """Points ``(frames, joints, 2)`` mapped by each frame's 3x3 ``transforms (frames, 3, 3)``;
    NaN (absent) points stay NaN.

    >>> shift = np.array([[[1.0, 0, 5], [0, 1, 0], [0, 0, 1]], [[0, -1.0, 0], [1, 0, 0], [0, 0, 1]]])
    >>> stabilize_points(np.array([[[1.0, 2.0]], [[1.0, 2.0]]]), shift).tolist()
    [[[6.0, 2.0]], [[-2.0, 1.0]]]
    """
    points = np.asarray(points, np.float64)
    transforms = np.asarray(transforms, np.float64)
    if points.shape[0] != transforms.shape[0]:
        raise ValueError(f"{points.shape[0]} frames of points but {transforms.shape[0]} transforms")
    mapped = np.einsum("fij,fpj->fpi", transforms[:, :2, :2], points) + transforms[:, None, :2, 2]
    w = np.einsum("fj,fpj->fp", transforms[:, 2, :2], points) + transforms[:, None, 2, 2]
    return mapped / w[..., None]


def transforms_for_frames(motion: CameraMotion, frames: Sequence[int]) -> np.ndarray:
    """The transforms of the source ``frames`` (e.g. the grabbed ones) ``(n, 3, 3)``;
    refuses frames on both sides of a cut, which share no reference.

    >>> from tui_mocap.stabilize.camera_motion import CameraMotion
    >>> status = np.array([0, 1, 3, 1], np.int8)
    >>> motion = CameraMotion(10, np.tile(np.eye(3), (4, 1, 1)), np.zeros(4), np.zeros(4), status, np.array([0, 0, 1, 1]), "similarity", (8, 8))
    >>> transforms_for_frames(motion, [10, 11]).shape
    (2, 3, 3)
    >>> transforms_for_frames(motion, [10, 13])
    Traceback (most recent call last):
    ...
    tui_mocap.stabilize.camera_motion.CameraMotionError: the footage cuts to another shot at frame 13 (between grabbed frames 11 and 14): stabilisation maps frames of one shot only; grab frames from one shot, or turn stabilisation off
    """
    index = np.asarray(list(frames), np.int64) - motion.start
    if index.size == 0:
        return np.zeros((0, 3, 3))
    if index.min() < 0 or index.max() >= motion.frame_count:
        raise CameraMotionError(f"the camera motion covers frames {motion.start + 1}-{motion.stop}, "
                                f"not {int(index.min()) + motion.start + 1}-{int(index.max()) + motion.start + 1}")
    segments = motion.segment[index]
    if np.any(segments != segments[0]):
        change = int(np.flatnonzero(segments != segments[0])[0])
        cut = next(c for c in motion.cuts if c > motion.start + index[change - 1])
        raise CameraMotionError(
            f"the footage cuts to another shot at frame {cut + 1} (between grabbed frames "
            f"{motion.start + index[change - 1] + 1} and {motion.start + index[change] + 1}): stabilisation maps "
            "frames of one shot only; grab frames from one shot, or turn stabilisation off", cut)
    transforms = motion.transforms[index]
    # The first grabbed frame is the world's reference, wherever the computed range began.
    return np.linalg.inv(transforms[0]) @ transforms


def camera_rotations(transforms: np.ndarray, width: int, height: int, fov_degrees: float) -> np.ndarray:
    """The camera's rotation ``(frames, 3, 3)`` (frame f's camera axes into the reference
    camera's) for rotation-model transforms ``K R K^-1``.

    >>> K = intrinsics(640, 360, 60.0)
    >>> c, s = np.cos(0.1), np.sin(0.1)
    >>> R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    >>> bool(np.allclose(camera_rotations((K @ R @ np.linalg.inv(K))[None], 640, 360, 60.0)[0], R))
    True
    """
    camera = intrinsics(width, height, fov_degrees)
    rotations = np.linalg.inv(camera) @ np.asarray(transforms, np.float64) @ camera
    scale = np.cbrt(np.linalg.det(rotations))
    return rotations / scale[:, None, None]


__all__ = ["CUT", "camera_rotations", "stabilize_points", "transforms_for_frames"]


def into_shot_reference(motion: CameraMotion, frame: int) -> np.ndarray:
    """The 3x3 transform mapping source frame ``frame`` (inside ``motion``'s range) into the
    first frame of its own shot: across a cut each shot has its own reference."""
    offset = frame - motion.start
    first = int(np.searchsorted(motion.segment, motion.segment[offset]))
    if first == 0:
        return motion.transforms[offset]
    return np.linalg.inv(motion.transforms[first]) @ motion.transforms[offset]


def steadied_image(image: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """``image`` as the reference frame's camera saw it (black where it saw nothing)."""
    import cv2

    height, width = image.shape[:2]
    return cv2.warpPerspective(image, transform, (width, height), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
