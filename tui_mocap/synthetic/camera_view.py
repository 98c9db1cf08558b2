"""Ground truth for depth: a real capture's marked joints seen by a camera at an angle.

The camera looks at the subject from ``azimuth_degrees`` around the world's up axis and
``elevation_degrees`` above it, follows the subject's root (as a hand-held camera keeps
the subject in frame), and is orthographic or a pinhole at a distance in body sizes.
Camera coordinates follow :mod:`tui_mocap.reconstruction.camera_model`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..annotation.skeleton_definition import JointSpec, SkeletonDefinition
from ..kinematics import positions as world_positions
from ..motion import Motion
from ..reconstruction.camera_model import CameraModel, project


@dataclass(frozen=True)
class CameraView:
    definition: SkeletonDefinition
    points: np.ndarray  # (frames, joints, 2) image pixels
    camera_positions: np.ndarray  # (frames, joints, 3) camera coordinates
    signs: np.ndarray  # (frames, joints) true depth sign of each bone (0 for the root)
    out_of_plane: np.ndarray  # (frames, joints) bone more than 10 degrees out of the image plane
    camera: CameraModel


def marked_definition(motion: Motion, keep: list[str], bends: dict[str, str]) -> tuple[SkeletonDefinition, np.ndarray]:
    """A skeleton of the points ``keep`` (FK point names), each parented to its nearest kept
    ancestor, with lengths the median distance over the clip; and the world positions."""
    world = world_positions(motion)
    names = motion.skeleton.point_names
    parents = [j.parent for j in motion.skeleton.joints] + [s.parent for s in motion.skeleton.end_sites]
    index = [names.index(n) for n in keep]
    kept = set(index)
    specs = []
    for name, i in zip(keep, index):
        parent = parents[i]
        while parent >= 0 and parent not in kept:
            parent = parents[parent]
        if parent < 0:
            specs.append(JointSpec(name))
            continue
        length = float(np.median(np.linalg.norm(world[:, i] - world[:, parent], axis=-1)))
        children = sum(1 for other in index if _nearest_kept(parents, other, kept) == i)
        specs.append(JointSpec(name, names[parent], max(length, 1e-6), None, bends.get(name) if children == 1 else None))
    return SkeletonDefinition(tuple(specs), "ZXY"), world[:, index]


def _nearest_kept(parents: list[int], joint: int, kept: set[int]) -> int:
    parent = parents[joint]
    while parent >= 0 and parent not in kept:
        parent = parents[parent]
    return parent


def camera_view(definition: SkeletonDefinition, world: np.ndarray, azimuth_degrees: float, elevation_degrees: float,
                camera: CameraModel, subject_pixels: float = 400.0, distance_sizes: float | None = None,
                image_size: tuple[int, int] = (1280, 720)) -> CameraView:
    """Project world positions ``(frames, joints, 3)`` (Y up). Orthographic: the subject's
    size (largest extent of the first frame) is ``subject_pixels``. Pinhole: the camera is
    ``distance_sizes`` body sizes from the subject's root."""
    size = float(np.ptp(world[0], axis=0).max())
    a, e = np.radians(azimuth_degrees), np.radians(elevation_degrees)
    # Camera axes in world coordinates: right, up, back (towards the camera).
    back = np.array([np.sin(a) * np.cos(e), np.sin(e), np.cos(a) * np.cos(e)])
    right = np.array([np.cos(a), 0.0, -np.sin(a)])
    up = np.cross(back, right)
    rotation = np.stack([right, up, back])  # rows: camera axes
    root = world[:, :1]
    centre = np.median(world.reshape(-1, 3) - np.repeat(root, world.shape[1], axis=1).reshape(-1, 3), axis=0)
    relative = world - root - centre
    cam = relative @ rotation.T
    if camera.is_pinhole:
        distance = distance_sizes * size
        cam = cam - np.array([0.0, 0.0, distance])
        points = project(camera, cam)
    else:
        scale = subject_pixels / size
        cam = cam * scale
        points = project(CameraModel(image_size=image_size), cam, 1.0)
    parents = definition.parents
    bones = cam - cam[:, parents.clip(0)]
    signs = np.where(parents[None, :] < 0, 0, np.where(bones[..., 2] >= 0, 1, -1)).astype(np.int8)
    sine = np.abs(bones[..., 2]) / np.maximum(np.linalg.norm(bones, axis=-1), 1e-12)
    out = (sine > np.sin(np.radians(10.0))) & (parents[None, :] >= 0)
    return CameraView(definition, points, cam, signs, out, camera)
