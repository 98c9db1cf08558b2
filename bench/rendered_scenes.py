"""Labelled frames made from real motion, for measuring the pre-labelling learner where it was
never tuned: a corpus capture posed by our own forward kinematics and drawn as shaded tapered
limbs over a textured background, seen by a moving pinhole camera (level, or from above), with
the body's own limbs hiding each other. The labels are the projected joints of a few named
points per capture, left/right pairs among them. ``prelabel_rendered.py`` measures on them.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tui_mocap.annotation.sides import name_side  # noqa: E402
from tui_mocap.kinematics import positions  # noqa: E402
from tui_mocap.motion import Motion  # noqa: E402
from tui_mocap.motion_files import load  # noqa: E402

FIELD_OF_VIEW = 50.0  # degrees, horizontal
SUBJECT_SHARE = 0.5  # the body's largest extent over the smaller image side, at the mean distance
LIMB_RADIUS = 0.028  # of the body's size, at a limb's upper end
TRUNK_RADIUS = 0.11  # of the body's size: the spine between the hips and the shoulders
TAPER = 0.7  # a limb's radius at its lower end over its upper end
FOLLOW_SECONDS = 0.7  # the camera follows the root's path smoothed over this (a Gaussian's sigma)
SIDE_SHADE = 0.12  # left limbs this much lighter and right ones darker, when the sides differ


@dataclass(frozen=True)
class Capture:
    """A corpus capture and the points a user would label on it."""

    label: str
    path: str  # under the corpus
    parts: tuple[str, ...]  # FK point names (joints, End Sites)
    skeleton: str | None = None  # ASF for an AMC
    body: tuple[int, int, int] = (70, 110, 150)  # BGR


# Chosen before any measurement, for their kind of motion, not for how the learner does on them:
# the MANN dog's 30 fps example (walks, trots, turns: every leg moving), the Truebones elephant
# (an idle: small motion, a large trunk and ears that cross the legs) and CMU subject 1's first
# take (a person jumping forwards and turning round).
CAPTURES = (
    Capture("dog", "bvh/animal/mann_dog_example_30fps.bvh",
            ("Head_End", "Neck", "Hips", "Tail1_End", "LeftForeArm", "RightForeArm", "LeftHand_End", "RightHand_End",
             "LeftLeg", "RightLeg", "LeftFoot_End", "RightFoot_End"), body=(60, 95, 140)),
    Capture("elephant", "bvh/animal/truebones_elephant_idle1.bvh",
            ("BN_Nose_06_End", "Bip01_Head", "Hips", "BN_Tail_04_End", "Bip01_L_Forearm", "Bip01_R_Forearm",
             "Bip01_L_Hand_End", "Bip01_R_Hand_End", "Bip01_L_Calf", "Bip01_R_Calf", "Bip01_L_Toe0_End",
             "Bip01_R_Toe0_End"), body=(120, 120, 125)),
    Capture("human", "asfamc/cmu/01_01.amc",
            ("head_End", "lowerneck", "root", "lradius", "rradius", "lhand", "rhand", "ltibia", "rtibia", "lfoot",
             "rfoot"), skeleton="asfamc/cmu/01.asf", body=(80, 120, 185)),
)


@dataclass(frozen=True)
class Camera:
    label: str
    elevation: float  # degrees above the horizon
    sweep: float  # degrees the camera turns round the subject over the frames rendered
    size: tuple[int, int]  # (width, height)


CAMERAS = (Camera("level", 4.0, 70.0, (640, 480)), Camera("above", 35.0, 50.0, (832, 747)))


@dataclass(frozen=True)
class RenderedSet:
    label: str
    images: list[np.ndarray]  # BGR uint8
    points: np.ndarray  # (frames, parts, 2) the projected parts, pixels
    visible: np.ndarray  # (frames, parts) the part is on its own limb, not behind another
    names: list[str]
    parents: np.ndarray  # (parts,) each part's nearest labelled ancestor, -1 at the root
    frames: np.ndarray  # the capture's frames rendered


def kept_tree(parents: Sequence[int], kept: Sequence[int]) -> np.ndarray:
    """Parents among ``kept`` (indices into ``parents``): each kept point's nearest kept
    ancestor; a kept point with none hangs from the first kept root, so there is one tree.

    >>> kept_tree([-1, 0, 1, 1, 0], [2, 3, 4]).tolist()
    [-1, 0, 0]
    """
    position = {point: n for n, point in enumerate(kept)}
    tree = np.full(len(kept), -1, np.int64)
    for n, point in enumerate(kept):
        up = parents[point]
        while up >= 0 and up not in position:
            up = parents[up]
        tree[n] = position[up] if up >= 0 else -1
    roots = np.flatnonzero(tree < 0)
    tree[roots[1:]] = roots[0]
    return tree


def point_parents(motion: Motion) -> list[int]:
    """Every FK point's parent (joints, then End Sites)."""
    skeleton = motion.skeleton
    return [j.parent for j in skeleton.joints] + [s.parent for s in skeleton.end_sites]


def camera_rotations(azimuth: np.ndarray, elevation: float) -> np.ndarray:
    """(frames, 3, 3) rows: the camera's right, up and back axes in world coordinates (Y up),
    looking at the subject from ``azimuth`` (radians) round the up axis.

    >>> r = camera_rotations(np.zeros(1), 0.0)[0]; (r @ r.T).round(9).tolist() == np.eye(3).tolist()
    True
    """
    e = np.radians(elevation)
    back = np.stack([np.sin(azimuth) * np.cos(e), np.full_like(azimuth, np.sin(e)), np.cos(azimuth) * np.cos(e)], -1)
    right = np.stack([np.cos(azimuth), np.zeros_like(azimuth), -np.sin(azimuth)], -1)
    up = np.cross(back, right)
    return np.stack([right, up, back], axis=1)


def smoothed(path: np.ndarray, sigma: float) -> np.ndarray:
    """A (frames, 3) path under a Gaussian of ``sigma`` frames, its ends held.

    >>> smoothed(np.arange(5.0)[:, None].repeat(3, 1), 1.0)[2].tolist()
    [2.0, 2.0, 2.0]
    """
    reach = max(1, int(3 * sigma))
    weights = np.exp(-0.5 * (np.arange(-reach, reach + 1) / sigma) ** 2)
    padded = np.pad(path, ((reach, reach), (0, 0)), mode="edge")
    return np.stack([np.convolve(padded[:, k], weights / weights.sum(), mode="valid") for k in range(path.shape[1])], -1)


def view(world: np.ndarray, target: np.ndarray, camera: Camera, size_units: float
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World points (frames, points, 3) seen by a pinhole camera that turns round the subject
    and looks at ``target`` (frames, 3), the root's smoothed path (so the body drifts in the
    picture): pixels (frames, points, 2), distances along the optical axis (frames, points)
    and the camera's azimuths."""
    frames = len(world)
    width, height = camera.size
    focal = (width / 2) / np.tan(np.radians(FIELD_OF_VIEW) / 2)
    distance = focal * size_units / (SUBJECT_SHARE * min(width, height))
    azimuth = np.radians(30.0 + camera.sweep * np.linspace(-0.5, 0.5, frames))
    rotations = camera_rotations(azimuth, camera.elevation)
    target = target.copy()
    target[:, 1] = np.median(world[..., 1])
    zoom = 1.0 + 0.12 * np.sin(np.linspace(0, 2 * np.pi, frames))  # the camera comes nearer and goes back
    eye = target + rotations[:, 2] * (distance * zoom)[:, None]
    cam = np.einsum("fij,fpj->fpi", rotations, world - eye[:, None])
    depth = -cam[..., 2]
    u = width / 2 + focal * cam[..., 0] / depth
    v = height / 2 - focal * cam[..., 1] / depth
    return np.stack([u, v], -1), depth, azimuth


def textured_background(size: tuple[int, int], seed: int) -> np.ndarray:
    """A BGR float field twice the frame's width: a colour gradient under noise at three
    scales (grass, gravel, shadows), so that every patch is different and some look alike."""
    width, height = 2 * size[0], size[1]
    rng = np.random.default_rng(seed)
    field = np.zeros((height, width), np.float32)
    for cell, weight in ((64, 30.0), (12, 16.0), (3, 10.0)):
        noise = rng.standard_normal((height // cell + 2, width // cell + 2)).astype(np.float32)
        field += weight * cv2.resize(noise, (width, height), interpolation=cv2.INTER_CUBIC)
    rows = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None, None]
    top, bottom = np.array([150, 165, 140], np.float32), np.array([70, 115, 95], np.float32)
    return top + (bottom - top) * rows + field[..., None] * np.array([0.8, 1.0, 0.9], np.float32)


def bone_radii(motion: Motion, names: list[str], size_units: float) -> np.ndarray:
    """(points,) the upper radius of the bone into each FK point, in world units: the trunk
    (the unsided points that limbs hang from, and the bones between them) thick, the other
    unsided bones (neck, head, tail, trunk of an elephant) half that, the limbs thinner."""
    parents = point_parents(motion)
    sided = np.array([name_side(name, names) is not None for name in names])
    carries_limb = np.zeros(len(names), bool)
    for point in np.flatnonzero(sided):
        up = parents[point]
        while up >= 0 and sided[up]:
            up = parents[up]
        while up >= 0:
            carries_limb[up] = True
            up = parents[up]
    trunk = ~sided & carries_limb & np.array([p >= 0 and carries_limb[p] for p in parents])
    return np.where(sided, LIMB_RADIUS, np.where(trunk, TRUNK_RADIUS, 2 * LIMB_RADIUS)) * size_units


def shade_of(name: str, names: list[str], body: np.ndarray, sides_differ: bool) -> np.ndarray:
    """A limb's BGR: the body's, left lighter and right darker when ``sides_differ``.

    >>> shade_of("l_leg", ["l_leg", "r_leg"], np.array([100.0, 100, 100]), True).round(6).tolist()
    [112.0, 112.0, 112.0]
    """
    found = name_side(name, names)
    if not sides_differ or found is None:
        return body
    return body * (1 + SIDE_SHADE if found[0] == "left" else 1 - SIDE_SHADE)


def draw_limb(image: np.ndarray, owner: np.ndarray, bone: int, a: np.ndarray, b: np.ndarray, radius_a: float,
              radius_b: float, colour: np.ndarray) -> None:
    """A tapered capsule from ``a`` to ``b`` (pixels), shaded like a cylinder lit from its
    upper side: three nested outlines, darker outside; ``owner`` takes ``bone`` under it."""
    for share, light in ((1.0, 0.7), (0.7, 0.9), (0.35, 1.1)):
        ra, rb = max(radius_a * share, 0.8), max(radius_b * share, 0.8)
        shift = np.array([0.0, -0.25 * (1 - share) * (ra + rb)])  # the light comes from above
        outline = capsule_outline(a + shift, b + shift, ra, rb)
        tone = tuple(float(c) for c in np.clip(colour * light, 0, 255))
        cv2.fillPoly(image, [outline], tone, cv2.LINE_AA, 4)
        if share == 1.0:
            cv2.fillPoly(owner, [outline], int(bone), cv2.LINE_8, 4)


def capsule_outline(a: np.ndarray, b: np.ndarray, radius_a: float, radius_b: float) -> np.ndarray:
    """The outline (fixed point, 4 fractional bits) of two circles joined by tangents.

    >>> capsule_outline(np.zeros(2), np.array([10.0, 0.0]), 2.0, 1.0).shape[1]
    2
    """
    direction = b - a
    length = float(np.hypot(*direction))
    angle = float(np.arctan2(direction[1], direction[0])) if length > 1e-9 else 0.0
    half = np.linspace(-np.pi / 2, np.pi / 2, 9)
    end_b = b + np.stack([np.cos(angle + half), np.sin(angle + half)], -1) * radius_b
    end_a = a + np.stack([np.cos(angle + np.pi + half), np.sin(angle + np.pi + half)], -1) * radius_a
    return np.round(np.concatenate([end_b, end_a]) * 16).astype(np.int32)


def render_capture(capture: Capture, camera: Camera, frames: np.ndarray, corpus: Path, sides_differ: bool,
                   seed: int = 0, plain_field: bool = False) -> RenderedSet:
    """The capture's ``frames`` drawn and labelled (``plain_field``: over an even grey)."""
    options = {"skeleton": str(corpus / capture.skeleton)} if capture.skeleton else {}
    motion = load(corpus / capture.path, **options)
    names = motion.skeleton.point_names
    whole = positions(motion)
    world = whole[frames]
    size_units = float(np.median(np.ptp(world, axis=1).max(axis=1)))
    target = smoothed(whole[:, 0], FOLLOW_SECONDS * motion.fps)[frames]
    pixels, depth, azimuth = view(world, target, camera, size_units)
    parents = np.array(point_parents(motion))
    radii = bone_radii(motion, names, size_units)
    width, height = camera.size
    focal = (width / 2) / np.tan(np.radians(FIELD_OF_VIEW) / 2)
    field = np.full((height, 2 * width, 3), 120, np.float32) if plain_field else textured_background(camera.size, seed)
    fur = np.random.default_rng(seed + 1).normal(0.0, 7.0, (height, width, 1)).astype(np.float32)
    body = np.array(capture.body, np.float64)
    colours = [shade_of(name, names, body, sides_differ) for name in names]
    bones = np.flatnonzero(parents >= 0)
    images, owners = [], []
    for f in range(len(frames)):
        # The background slides as the camera turns: a pan of the field, wrapping round.
        shift = int(round((azimuth[f] - azimuth[0]) * focal)) % width
        image = np.ascontiguousarray(field[:, shift:shift + width]).copy()
        owner = np.full((height, width), -1, np.int32)
        near = depth[f, bones] + depth[f, parents[bones]]
        for bone in bones[np.argsort(-near)]:  # far to near: nearer limbs hide farther ones
            top = parents[bone]
            scale_top, scale_end = focal / depth[f, top], focal / depth[f, bone]
            draw_limb(image, owner, bone, pixels[f, top], pixels[f, bone], radii[bone] * scale_top,
                      radii[bone] * TAPER * scale_end, colours[bone])
        drawn = owner >= 0
        image[drawn] += fur[drawn]
        images.append(np.clip(image, 0, 255).astype(np.uint8))
        owners.append(owner)
    kept = [names.index(part) for part in capture.parts]
    points = pixels[:, kept]
    visible = np.array([[_on_own_limb(owners[f], points[f, n], point, parents) for n, point in enumerate(kept)]
                        for f in range(len(frames))])
    return RenderedSet(f"{capture.label} {camera.label} {width}x{height}", images, points, visible,
                       list(capture.parts), kept_tree(parents.tolist(), kept), frames)


def _on_own_limb(owner: np.ndarray, point: np.ndarray, index: int, parents: np.ndarray) -> bool:
    """The limb drawn over ``point`` is the bone into it or one out of it."""
    x, y = int(round(point[0])), int(round(point[1]))
    if not (0 <= x < owner.shape[1] and 0 <= y < owner.shape[0]):
        return False
    bone = owner[y, x]
    return bool(bone == index or (bone >= 0 and parents[bone] == index))


def spread_frames(frame_count: int, count: int) -> np.ndarray:
    """``count`` frames spread evenly over a clip.

    >>> spread_frames(10, 4).tolist()
    [0, 3, 6, 9]
    """
    return np.linspace(0, frame_count - 1, count).round().astype(np.int64)


def capture_frames(capture: Capture, corpus: Path) -> int:
    """How many frames the capture's file holds."""
    options = {"skeleton": str(corpus / capture.skeleton)} if capture.skeleton else {}
    return load(corpus / capture.path, **options).frame_count
