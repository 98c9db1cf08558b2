"""What a body's depth signs are likely to be, as costs over a whole clip.

Every function here scores bone vectors ``(frames, joints, 3)`` in camera coordinates
(X right, Y up, Z towards the camera; see :mod:`.camera_model`) and returns a cost per
frame; lower is more plausible. The sign solver (:mod:`.solved_signs`) adds them up.

- hinge: a joint with ``bend`` points its vertex forward or backward relative to the
  body's facing, which comes from its left and right joints (:mod:`..annotation.sides`:
  written on the skeleton or read from the names; a pair of limbs whose left is not known
  gives the midplane and the lateral agreement, not the facing);
- rigidity: the children of a branching joint keep their distances to each other;
- sagittal: the spine, neck, tail and the legs swinging fore and aft lie in planes square
  to the body's left-right axis (each bone's usual lean off it is learnt from the clip);
- lateral: the hips and the shoulders agree on where the body's left is;
- elevation: seen from above, bones that point down lean away from the camera;
- smoothness (per bone, between frames): depth changes are paid for, so a sign flips
  where the bone crosses the image plane, not at random.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..annotation.sides import BodySides, body_sides
from .geometry import normalise


LEG_BONES = 2
SAGITTAL_CAP = 0.5


def world_up(elevation_degrees: float) -> np.ndarray:
    """The world's up direction in camera coordinates for a camera ``elevation_degrees``
    above the subject looking down at it (negative: from below).

    >>> world_up(90.0).round(6).tolist()
    [0.0, 0.0, 1.0]
    """
    e = np.radians(elevation_degrees)
    return np.array([0.0, np.cos(e), np.sin(e)])


def path_coefficients(parents: np.ndarray, a: int, b: int) -> np.ndarray:
    """Coefficients ``c (joints,)`` with ``position[a] - position[b] == sum_j c_j bone_j``
    (a bone is a joint minus its parent).

    >>> path_coefficients(np.array([-1, 0, 1, 0]), 2, 3).tolist()
    [0.0, 1.0, 1.0, -1.0]
    """
    coefficients = np.zeros(parents.shape[0])
    for joint, sign in ((a, 1.0), (b, -1.0)):
        while joint >= 0 and parents[joint] >= 0:
            coefficients[joint] += sign
            joint = int(parents[joint])
    return coefficients


@dataclass(frozen=True)
class BodyModel:
    """The structure the priors need, worked out once per skeleton."""

    parents: np.ndarray  # (joints,)
    lengths: np.ndarray  # (joints,) bone lengths in the units of the bone vectors; 0 for the root
    hinge_joints: np.ndarray  # (h,) joints with a bend and one child
    hinge_children: np.ndarray  # (h,)
    hinge_bends: np.ndarray  # (h,) +1 forward, -1 backward
    lateral: np.ndarray  # (pairs, joints) path coefficients from each right joint to its left one
    rigid_pairs: np.ndarray  # (r, 2) children of one branching joint
    legs: np.ndarray  # (legs, joints) path coefficients from each lateral joint two bones down its limb
    sagittal: np.ndarray  # (s,) bones that run along the body's midplane: every bone but those into a lateral joint
    sagittal_offset: np.ndarray | None = None  # (s,) each bone's usual lean to the left (cosine); None: 0
    lateral_known: np.ndarray | None = None  # (pairs,) bool: which joint of the pair is the left is known; None: all
    sides: BodySides | None = None  # where the pairs came from, for the report


def facing_known(model: BodyModel) -> bool:
    """Whether the body's forward can be told: a pair of limbs with a known left."""
    return model.lateral.shape[0] > 0 and (model.lateral_known is None or bool(model.lateral_known.any()))


def body_model(names: list[str], parents: np.ndarray, bends: np.ndarray, lengths: np.ndarray,
               given_sides: list[str | None] | tuple[str | None, ...] | None = None) -> BodyModel:
    """The priors' view of a skeleton; ``given_sides``: the sides written on its joints
    (names and the tree's shape fill in the rest, :func:`~..annotation.sides.body_sides`).
    Without a pair whose left is known the body has no facing (:func:`facing`), so the
    hinges, whose bend is relative to it, cost nothing."""
    parents = np.asarray(parents)
    joints = parents.shape[0]
    children = [np.flatnonzero(parents == j) for j in range(joints)]
    found = body_sides(names, parents, given_sides, np.where(parents >= 0, np.asarray(lengths, np.float64), np.nan))
    pairs = [(pair.left, pair.right) for pair in found.pairs]
    known = np.array([pair.known for pair in found.pairs], bool)
    hinge = [j for j in range(joints) if bends[j] != 0 and children[j].size == 1 and parents[j] >= 0]
    lateral = np.array([path_coefficients(parents, left, right) for left, right in pairs]).reshape(-1, joints)
    rigid = [(int(a), int(b)) for j in range(joints) for i, a in enumerate(children[j]) for b in children[j][i + 1:]]
    legs = []
    for top in [joint for pair in pairs for joint in pair]:
        # Two bones down (hip to ankle, shoulder to wrist): feet and hands point forward.
        end = top
        for _ in range(LEG_BONES):
            if children[end].size:
                end = int(max(children[end], key=lambda c: _depth_below(children, c)))
        if end != top:
            legs.append(path_coefficients(parents, end, top))
    lateral_joints = {joint for pair in pairs for joint in pair}
    sagittal = [j for j in range(joints) if parents[j] >= 0 and j not in lateral_joints] if pairs else []
    return BodyModel(parents, np.nan_to_num(np.asarray(lengths, np.float64)), np.array(hinge, np.int64),
                     np.array([int(children[j][0]) for j in hinge], np.int64), np.asarray(bends, np.float64)[hinge],
                     lateral, np.array(rigid, np.int64).reshape(-1, 2), np.array(legs).reshape(-1, joints),
                     np.array(sagittal, np.int64), lateral_known=known, sides=found)


def _depth_below(children: list[np.ndarray], joint: int) -> int:
    return 1 + max((_depth_below(children, c) for c in children[joint]), default=0)


def facing(bones: np.ndarray, model: BodyModel, up: np.ndarray, left: np.ndarray | None = None) -> np.ndarray:
    """The body's forward direction ``(frames, 3)`` (zero when it has no left and right):
    left is ``up x forward``, so forward is ``left x up`` (``left``: :func:`left_axis`, when known).

    A person facing the camera has their left on the image's right:

    >>> model = body_model(["hips", "left_hip", "right_hip"], np.array([-1, 0, 0]), np.zeros(3), np.ones(3))
    >>> facing(np.array([[[0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0]]]), model, np.array([0.0, 1, 0])).tolist()
    [[0.0, 0.0, 1.0]]
    """
    if not facing_known(model):
        return np.zeros(bones.shape[:1] + (3,))
    return normalise(np.cross(left_axis(bones, model) if left is None else left, up))


def pair_directions(bones: np.ndarray, model: BodyModel) -> np.ndarray:
    """Each pair's unit right-to-left direction ``(frames, pairs, 3)``; a pair whose left is
    not known is turned, frame by frame, to agree with the first pair that is known (or
    with the first pair): only the line through it is known, not which end is the left.

    >>> names = ["c", "left_hip", "right_hip", "arm_a", "hand_a", "arm_b", "hand_b"]
    >>> model = body_model(names, np.array([-1, 0, 0, 0, 3, 0, 5]), np.zeros(7), np.ones(7))
    >>> bones = [[0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0], [0, -1.0, 0], [1.0, 0, 0], [0, -1.0, 0]]
    >>> (pair_directions(np.array([bones]), model)[0] + 0.0).tolist()
    [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    """
    return turned_to_known_left(normalise(model.lateral @ bones), model)


def turned_to_known_left(each: np.ndarray, model: BodyModel) -> np.ndarray:
    """Unit pair directions ``(frames, pairs, 3)``, each pair whose left is not known turned
    to agree with the first known one (see :func:`pair_directions`)."""
    if model.lateral_known is None or model.lateral_known.all():
        return each
    reference = each[:, int(np.argmax(model.lateral_known)) if model.lateral_known.any() else 0]
    against = (np.einsum("fpk,fk->fp", each, reference) < 0) & ~model.lateral_known
    return np.where(against[..., None], -each, each)


def left_axis(bones: np.ndarray, model: BodyModel) -> np.ndarray:
    """The body's left ``(frames, 3)``: the mean direction of its right-to-left pairs (with
    no known left, one end of the body's left-right line)."""
    return normalise(pair_directions(bones, model).sum(axis=1))


def sagittal_cost(bones: np.ndarray, model: BodyModel, cap: float = SAGITTAL_CAP, left: np.ndarray | None = None,
                  only: np.ndarray | None = None) -> np.ndarray:
    """Per frame, how far bones leave planes parallel to the body's midplane: the spine, neck
    and tail, and legs swinging fore and aft, are square to the body's left-right axis. The
    squared cosine to the left, less the bone's usual lean (``model.sagittal_offset``), at
    most ``cap`` a bone, so one bone held out sideways cannot outvote the rest. ``only``:
    indices into ``model.sagittal``; ``left``: :func:`left_axis`, when known.

    A thigh swinging in the midplane of a body turned 45 degrees costs nothing, its mirror
    image (the same picture) costs:

    >>> model = body_model(["hips", "left_hip", "right_hip", "knee"], np.array([-1, 0, 0, 1]), np.zeros(4), np.ones(4))
    >>> hips = [[0, 0, 0], [0.5, 0, 0.5], [-0.5, 0, -0.5]]
    >>> [round(float(sagittal_cost(np.array([hips + [[-0.5, -0.7, z]]]), model)[0]), 6) for z in (0.5, -0.5)]
    [0.0, 0.5]
    """
    if model.lateral.shape[0] == 0 or model.sagittal.size == 0:
        return np.zeros(bones.shape[0])
    left = left_axis(bones, model) if left is None else left
    chosen = model.sagittal if only is None else model.sagittal[only]
    along = np.einsum("fbk,fk->fb", normalise(bones[:, chosen]), left)
    if model.sagittal_offset is not None:
        along = along - (model.sagittal_offset if only is None else model.sagittal_offset[only])
    return np.minimum(along ** 2, cap).sum(axis=1)


def sagittal_lean(bones: np.ndarray, model: BodyModel) -> np.ndarray:
    """Each sagittal bone's median lean to the body's left (cosine) over the clip: an arm
    held a little out, or a rig's toe that points sideways, is not a reason to mirror it.

    >>> model = body_model(["hips", "left_hip", "right_hip", "hand"], np.array([-1, 0, 0, 1]), np.zeros(4), np.ones(4))
    >>> arm = lambda lean: [[0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [lean, -np.sqrt(1 - lean**2), 0]]
    >>> sagittal_lean(np.array([arm(0.3), arm(0.4), arm(0.35)]), model).round(6).tolist()
    [0.35]
    """
    along = np.einsum("fbk,fk->fb", normalise(bones[:, model.sagittal]), left_axis(bones, model))
    return np.median(along, axis=0)


def lateral_cost(bones: np.ndarray, model: BodyModel) -> np.ndarray:
    """Per frame, how far the body's left-right directions (hips, shoulders) disagree: one
    torso has one left. Zero with fewer than two pairs.

    >>> model = body_model(["c", "left_hip", "right_hip", "left_arm", "right_arm"], np.array([-1, 0, 0, 0, 0]), np.zeros(5), np.ones(5))
    >>> twisted = np.array([[[0, 0, 0], [1.0, 0, 1], [-1.0, 0, -1], [1.0, 0, -1], [-1.0, 0, 1]]])
    >>> lateral_cost(twisted, model).round(6).tolist()
    [0.585786]
    """
    if model.lateral.shape[0] < 2:
        return np.zeros(bones.shape[0])
    each = pair_directions(bones, model)
    mean = normalise(each.sum(axis=1))
    return (1.0 - np.sum(each * mean[:, None], axis=-1)).sum(axis=1)


def hinge_cost(bones: np.ndarray, model: BodyModel, forward: np.ndarray, only: np.ndarray | None = None) -> np.ndarray:
    """Per frame, how far hinge vertices point against their bend: the vertex direction
    (unit bone in minus unit bone out) against the facing, summed over hinges.

    A knee (bend forward) whose vertex points backward costs; forward costs nothing:

    >>> model = body_model(["hip", "knee", "ankle"], np.array([-1, 0, 1]), np.array([0, 1, 0]), np.ones(3))
    >>> leg = lambda z: np.array([[[0, 0, 0], [0, -1.0, z], [0, -1.0, -z]]])
    >>> hinge_cost(leg(0.5), model, np.array([[0, 0, 1.0]])).round(3).tolist(), hinge_cost(leg(-0.5), model, np.array([[0, 0, 1.0]])).round(3).tolist()
    ([0.0], [0.894])
    """
    if model.hinge_joints.size == 0:
        return np.zeros(bones.shape[0])
    chosen = slice(None) if only is None else only
    vertex = normalise(bones[:, model.hinge_joints[chosen]]) - normalise(bones[:, model.hinge_children[chosen]])
    along = np.einsum("fhk,fk->fh", vertex, forward) * model.hinge_bends[chosen]
    return np.maximum(-along, 0.0).sum(axis=1)


def reference_distances(bone_xy: np.ndarray, magnitudes: np.ndarray, model: BodyModel) -> np.ndarray:
    """The constant distance of each sibling pair that most frames can explain, with either
    relative sign: a mirror image keeps every distance, so this needs no signs.

    Two bones of length 5 whose ends stay 8 apart, seen turning:

    >>> model = body_model(["a", "b", "c"], np.array([-1, 0, 0]), np.zeros(3), np.ones(3))
    >>> xy = np.array([[[0, 0], [4.0, 0], [-4.0, 0]], [[0, 0], [0.0, 0], [0.0, 0]]])
    >>> mag = np.array([[0, 3.0, 3.0], [0, 4.0, 4.0]])
    >>> reference_distances(xy, mag, model).round(6).tolist()
    [8.0]
    """
    a, b = model.rigid_pairs[:, 0], model.rigid_pairs[:, 1]
    planar = np.sum((bone_xy[:, a] - bone_xy[:, b]) ** 2, axis=-1)
    same = np.sqrt(planar + (magnitudes[:, a] - magnitudes[:, b]) ** 2)
    opposite = np.sqrt(planar + (magnitudes[:, a] + magnitudes[:, b]) ** 2)
    result = np.zeros(a.shape[0])
    for pair in range(a.shape[0]):
        candidates = np.concatenate([same[:, pair], opposite[:, pair]])
        step = max(len(candidates) // 200, 1)  # a few hundred candidates decide it as well as all
        trial = np.sort(candidates)[::step]
        miss = np.minimum(np.abs(same[:, pair, None] - trial), np.abs(opposite[:, pair, None] - trial))
        scale = model.lengths[a[pair]] + model.lengths[b[pair]]
        robust = np.minimum(miss / max(scale, 1e-9), 0.2).sum(axis=0)
        result[pair] = trial[int(np.argmin(robust))]
    return result


def rigidity_cost(bones: np.ndarray, model: BodyModel, reference: np.ndarray, only: np.ndarray | None = None) -> np.ndarray:
    """Per frame, the squared change of sibling distances from the reference, relative to
    the bones' lengths; ``only``: indices into ``model.rigid_pairs``."""
    if model.rigid_pairs.shape[0] == 0:
        return np.zeros(bones.shape[0])
    chosen = slice(None) if only is None else only
    a, b = model.rigid_pairs[chosen, 0], model.rigid_pairs[chosen, 1]
    scale = np.maximum(model.lengths[a] + model.lengths[b], 1e-9)
    distances = np.linalg.norm(bones[:, a] - bones[:, b], axis=-1)
    return (((distances - reference[chosen]) / scale) ** 2).sum(axis=1)


def elevation_cost(bones: np.ndarray, model: BodyModel, elevation_degrees: float) -> np.ndarray:
    """Per frame: seen from above, a bone pointing down in the picture should lean away
    from the camera, the more so the steeper the camera and the bone.

    >>> model = body_model(["hip", "foot"], np.array([-1, 0]), np.zeros(2), np.array([0, 1.0]))
    >>> towards, away = np.array([[[0, 0, 0], [0, -0.8, 0.6]]]), np.array([[[0, 0, 0], [0, -0.8, -0.6]]])
    >>> bool(elevation_cost(towards, model, 30.0)[0] > elevation_cost(away, model, 30.0)[0])
    True
    """
    lengths = np.maximum(model.lengths, 1e-9)
    is_bone = model.parents >= 0
    down = np.maximum(-bones[..., 1] / lengths, 0.0)
    lean = bones[..., 2] / lengths
    return (np.sin(np.radians(elevation_degrees)) * down * lean)[:, is_bone].sum(axis=1)


def estimate_elevation(bones: np.ndarray, model: BodyModel) -> float | None:
    """The camera's elevation from the legs: over a clip they hang, on average, straight
    down, so their mean direction's lean towards or away from the camera is the camera's
    angle above the ground. None without legs.

    >>> model = body_model(["hips", "left_hip", "left_foot", "right_hip", "right_foot"],
    ...                    np.array([-1, 0, 1, 0, 3]), np.zeros(5), np.ones(5))
    >>> e = np.radians(20.0)
    >>> leg = [0.0, -np.cos(e), -np.sin(e)]
    >>> round(estimate_elevation(np.array([[[0, 0, 0], [1.0, 0, 0], leg, [-1.0, 0, 0], leg]]), model), 6)
    20.0
    """
    if model.legs.shape[0] == 0:
        return None
    down = normalise(model.legs @ bones).reshape(-1, 3).mean(axis=0)
    if np.linalg.norm(down[1:]) < 1e-9:
        return None
    return float(np.degrees(np.arctan2(-down[2], -down[1])))


def smoothness_pair_cost(depths: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``(frames - 1, 2, 2)`` cost between consecutive frames of keeping (0) or flipping (1)
    the signs of bone depths ``(frames, k)``: the squared change of each bone's depth
    relative to its length, summed over the bones.

    >>> smoothness_pair_cost(np.array([[0.5], [0.4]]), np.array([1.0])).round(3).tolist()
    [[[0.01, 0.81], [0.81, 0.01]]]
    """
    scale = np.maximum(lengths, 1e-9)
    a, b = depths[:-1] / scale, depths[1:] / scale
    keep = ((a - b) ** 2).sum(axis=1)
    flip = ((a + b) ** 2).sum(axis=1)
    return np.stack([np.stack([keep, flip], -1), np.stack([flip, keep], -1)], axis=-2)
