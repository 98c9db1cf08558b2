"""The depth priors of :mod:`.priors` for one clip, laid out for the sign solver.

A bone's vector is ``(x, y, e * m)``: its drawn ``x, y``, its depth's size ``m`` and the
sign ``e`` (a depth the user typed counts as ``m`` with ``e = 1``, and a flip leaves it).
Its length and its unit direction up to the sign of the depth do not depend on ``e``, so
they are worked out once per clip, as are both distances of every sibling pair (signs
alike or opposite). What is left per evaluation is the body's left and facing
(:class:`Axes`, when a sign on a left-right path changes) and, for a group of bones
flipped together, only the terms that involve it (:meth:`SignTerms.group_unary`).

Arrays are term-major, ``(bones or terms, frames)``, so that picking a group's rows is
a contiguous copy and the sums over a group run along whole rows. The costs are those of
:mod:`.priors`, term for term (``tests/test_sign_terms.py`` holds them against it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .priors import SAGITTAL_CAP, BodyModel, facing_known, reference_distances

NORM_FLOOR = 1e-12  # as geometry.normalise


class Weights(Protocol):
    hinge: float
    lateral: float
    rigidity: float
    elevation: float
    smoothness: float
    sagittal: float


def unit_rows(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``normalise`` of vectors held as three arrays of their components (zero stays zero).

    >>> [v.tolist() for v in unit_rows(np.array([3.0, 0]), np.array([0.0, 0]), np.array([4.0, 0]))]
    [[0.6, 0.0], [0.0, 0.0], [0.8, 0.0]]
    """
    norm = np.maximum(np.sqrt(x * x + y * y + z * z), NORM_FLOOR)
    return x / norm, y / norm, z / norm


@dataclass(frozen=True)
class Axes:
    """The body's left-right pair directions, left and facing for one set of signs, and
    the parts of the hinge and midplane terms they fix (their in-image parts)."""

    pairs: tuple[np.ndarray, np.ndarray, np.ndarray]  # (pairs, frames) each: unit, turned to the known left
    left: tuple[np.ndarray, np.ndarray, np.ndarray]  # (frames,) each
    forward_z: np.ndarray  # (frames,): the facing's depth part (zero without a known left)
    hinge_planar: np.ndarray  # (hinges, frames): the vertex's x, y against the facing
    sagittal_planar: np.ndarray  # (sagittal, frames): the unit bone's x, y against the left


@dataclass(frozen=True)
class GroupTerms:
    """What flipping one group of bones changes: its sibling pairs, hinges and midplane
    bones (indices into the model's), and which end of each flips."""

    bones: np.ndarray
    rigid: np.ndarray
    rigid_first_flips: np.ndarray  # (len(rigid), 1) bool: the pair's first bone is in the group
    rigid_second_flips: np.ndarray
    hinges: np.ndarray
    hinge_joint_flips: np.ndarray  # (len(hinges), 1) bool
    hinge_child_flips: np.ndarray
    sagittal: np.ndarray  # indices into model.sagittal
    support: np.ndarray  # (joints,) bool: the bones whose signs these terms read


class SignTerms:
    """One clip's fixed inputs and the priors' cost of any set of signs, per frame."""

    def __init__(self, bone_xy: np.ndarray, magnitudes: np.ndarray, model: BodyModel, weights: Weights,
                 fixed_depth: np.ndarray, reference: np.ndarray | None = None):
        self.model, self.weights = model, weights
        self.frames, self.joints = magnitudes.shape
        fixed = np.isfinite(fixed_depth)
        self.fixed_frames = fixed  # (frames, joints), as the caller holds signs
        self.fixed = np.ascontiguousarray(fixed.T)
        self.size = np.ascontiguousarray(np.where(fixed, fixed_depth, magnitudes).T)  # the depth for e = +1
        self.flip = np.where(self.fixed, 1.0, -1.0)  # what flipping a bone does to its e
        x, y = (np.ascontiguousarray(bone_xy[..., k].T, np.float64) for k in (0, 1))
        unit_x, unit_y, unit_z = unit_rows(x, y, self.size)
        self.reference = reference_distances(bone_xy, magnitudes, model) if reference is None else reference
        self._rigid_costs(x, y)
        hj, hc = model.hinge_joints, model.hinge_children
        self.hinge_dx, self.hinge_dy = unit_x[hj] - unit_x[hc], unit_y[hj] - unit_y[hc]
        self.hinge_zj, self.hinge_zc = unit_z[hj], unit_z[hc]
        self.hinge_bends = np.asarray(model.hinge_bends, np.float64)[:, None]
        self.sagittal_x, self.sagittal_y, self.sagittal_z = unit_x[model.sagittal], unit_y[model.sagittal], unit_z[model.sagittal]
        offset = np.zeros(model.sagittal.size) if model.sagittal_offset is None else model.sagittal_offset
        self.sagittal_offset = np.asarray(offset, np.float64)[:, None]
        self.pair_x, self.pair_y = model.lateral @ x, model.lateral @ y
        self.on_paths = (model.lateral != 0).any(axis=0) if model.lateral.shape[0] else np.zeros(self.joints, bool)
        self.depth_scale = np.maximum(model.lengths, 1e-9)[:, None]
        self.down = np.maximum(-y / self.depth_scale, 0.0)
        self.bones = np.flatnonzero(model.parents >= 0)
        self.elevation = 0.0
        self._groups: dict[tuple[int, ...], GroupTerms | None] = {}

    def _rigid_costs(self, x: np.ndarray, y: np.ndarray) -> None:
        """Both costs of every sibling pair ``(pairs, frames)``: depths of the same sign, of opposite signs."""
        model = self.model
        a, b = model.rigid_pairs[:, 0], model.rigid_pairs[:, 1]
        scale = np.maximum(model.lengths[a] + model.lengths[b], 1e-9)[:, None]
        planar = (x[a] - x[b]) ** 2 + (y[a] - y[b]) ** 2
        self.rigid_same, self.rigid_opposite = (
            ((np.sqrt(planar + dz * dz) - self.reference[:, None]) / scale) ** 2
            for dz in (self.size[a] - self.size[b], self.size[a] + self.size[b]))

    def signed(self, signs: np.ndarray, bones: np.ndarray | None = None) -> np.ndarray:
        """Each bone's ``e`` ``(joints, frames)`` for signs ``(frames, joints)``: its sign, 1
        where the user typed the depth; with ``bones``, those bones' rows for their signs."""
        return np.where(self.fixed if bones is None else self.fixed[bones], 1.0, signs.T)

    def depths(self, signs: np.ndarray) -> np.ndarray:
        """Bone depths ``(frames, joints)``."""
        return self.signed(signs).T * self.size.T

    def axes(self, signed: np.ndarray) -> Axes | None:
        """The body's axes for ``e`` (:meth:`signed`); None without left and right."""
        model = self.model
        if model.lateral.shape[0] == 0:
            return None
        px, py, pz = unit_rows(self.pair_x, self.pair_y, model.lateral @ (signed * self.size))
        if model.lateral_known is not None and not model.lateral_known.all():
            first = int(np.argmax(model.lateral_known)) if model.lateral_known.any() else 0
            turn = np.where((px * px[first] + py * py[first] + pz * pz[first] < 0) & ~model.lateral_known[:, None], -1.0, 1.0)
            px, py, pz = px * turn, py * turn, pz * turn
        left = unit_rows(px.sum(axis=0), py.sum(axis=0), pz.sum(axis=0))
        if facing_known(model):
            # left x up, up = (0, cos, sin) of the camera's elevation
            up_y, up_z = np.cos(np.radians(self.elevation)), np.sin(np.radians(self.elevation))
            forward = unit_rows(left[1] * up_z - left[2] * up_y, -left[0] * up_z, left[0] * up_y)
        else:
            forward = (np.zeros(self.frames),) * 3
        hinge_planar = self.hinge_dx * forward[0] + self.hinge_dy * forward[1]
        sagittal_planar = self.sagittal_x * left[0] + self.sagittal_y * left[1]
        return Axes((px, py, pz), left, forward[2], hinge_planar, sagittal_planar)

    def cost(self, signed: np.ndarray) -> np.ndarray:
        """Every prior per frame ``(frames,)``, as :func:`.priors` defines them."""
        model, w = self.model, self.weights
        axes = self.axes(signed)
        a, b = model.rigid_pairs[:, 0], model.rigid_pairs[:, 1]
        same = signed[a] * signed[b] > 0
        total = w.rigidity * np.where(same, self.rigid_same, self.rigid_opposite).sum(axis=0)
        if w.lateral and axes is not None and model.lateral.shape[0] >= 2:
            (px, py, pz), (lx, ly, lz) = axes.pairs, axes.left
            total = total + w.lateral * (1.0 - (px * lx + py * ly + pz * lz)).sum(axis=0)
        if w.hinge:
            every = slice(None)
            total = total + w.hinge * self._hinge(signed[model.hinge_joints], signed[model.hinge_children], axes, every)
        if w.sagittal:
            total = total + w.sagittal * self._sagittal(signed[model.sagittal], axes, slice(None))
        if w.elevation and self.elevation:
            total = total + w.elevation * self._elevation(signed, self.bones)
        return total

    def _hinge(self, joint_e: np.ndarray, child_e: np.ndarray, axes: Axes | None, chosen) -> np.ndarray:
        """Per frame, the chosen hinges' vertices pointing against their bend."""
        if axes is None or joint_e.shape[0] == 0:
            return np.zeros(self.frames)
        vertex_z = joint_e * self.hinge_zj[chosen] - child_e * self.hinge_zc[chosen]
        along = (axes.hinge_planar[chosen] + vertex_z * axes.forward_z) * self.hinge_bends[chosen]
        return np.maximum(-along, 0.0).sum(axis=0)

    def _sagittal(self, bone_e: np.ndarray, axes: Axes | None, chosen) -> np.ndarray:
        """Per frame, the chosen midplane bones' lean off it beyond their usual one."""
        if axes is None or bone_e.shape[0] == 0:
            return np.zeros(self.frames)
        along = axes.sagittal_planar[chosen] + bone_e * self.sagittal_z[chosen] * axes.left[2]
        return np.minimum((along - self.sagittal_offset[chosen]) ** 2, SAGITTAL_CAP).sum(axis=0)

    def _elevation(self, signed: np.ndarray, bones: np.ndarray) -> np.ndarray:
        lean = signed[bones] * self.size[bones] / self.depth_scale[bones]
        return (np.sin(np.radians(self.elevation)) * self.down[bones] * lean).sum(axis=0)

    def group(self, bones: np.ndarray) -> GroupTerms | None:
        """The terms flipping ``bones`` changes; None when it moves the body's left (then every
        term changes)."""
        key = tuple(bones.tolist())
        if key not in self._groups:
            self._groups[key] = self._group_terms(bones)
        return self._groups[key]

    def _group_terms(self, bones: np.ndarray) -> GroupTerms | None:
        model = self.model
        if np.any(self.on_paths[bones]):
            return None
        inside = np.zeros(self.joints, bool)
        inside[bones] = True
        pairs = inside[model.rigid_pairs]
        rigid = np.flatnonzero(pairs.any(axis=1))
        hinge_joint, hinge_child = inside[model.hinge_joints], inside[model.hinge_children]
        hinges = np.flatnonzero(hinge_joint | hinge_child)
        sagittal = np.flatnonzero(inside[model.sagittal])
        support = inside.copy()
        support[model.rigid_pairs[rigid].ravel()] = True
        support[model.hinge_joints[hinges]] = True
        support[model.hinge_children[hinges]] = True
        if hinges.size or sagittal.size:
            support |= self.on_paths  # they read the body's left
        return GroupTerms(bones, rigid, pairs[rigid, :1], pairs[rigid, 1:], hinges, hinge_joint[hinges, None],
                          hinge_child[hinges, None], sagittal, support)

    def group_unary(self, signed: np.ndarray, terms: GroupTerms, axes: Axes | None) -> np.ndarray:
        """``(2, frames)``: the terms involving ``terms.bones`` as the signs are (0) and with
        the group flipped (1); every other term is the same either way."""
        model, w, flip = self.model, self.weights, self.flip
        unary = np.empty((2, self.frames))
        a, b = model.rigid_pairs[terms.rigid, 0], model.rigid_pairs[terms.rigid, 1]
        first_e, second_e = signed[a], signed[b]
        same = first_e * second_e > 0
        # a typed depth does not flip, so a pair's relation is worked out from the flipped e
        first_flipped = np.where(terms.rigid_first_flips, first_e * flip[a], first_e)
        second_flipped = np.where(terms.rigid_second_flips, second_e * flip[b], second_e)
        same_cost, opposite_cost = self.rigid_same[terms.rigid], self.rigid_opposite[terms.rigid]
        unary[0] = w.rigidity * np.where(same, same_cost, opposite_cost).sum(axis=0)
        unary[1] = w.rigidity * np.where(first_flipped * second_flipped > 0, same_cost, opposite_cost).sum(axis=0)
        if w.hinge and terms.hinges.size:
            hj, hc = model.hinge_joints[terms.hinges], model.hinge_children[terms.hinges]
            joint_e, child_e = signed[hj], signed[hc]
            unary[0] += w.hinge * self._hinge(joint_e, child_e, axes, terms.hinges)
            unary[1] += w.hinge * self._hinge(np.where(terms.hinge_joint_flips, joint_e * flip[hj], joint_e),
                                              np.where(terms.hinge_child_flips, child_e * flip[hc], child_e), axes, terms.hinges)
        if w.sagittal and terms.sagittal.size:
            chosen = model.sagittal[terms.sagittal]
            bone_e = signed[chosen]
            unary[0] += w.sagittal * self._sagittal(bone_e, axes, terms.sagittal)
            unary[1] += w.sagittal * self._sagittal(bone_e * flip[chosen], axes, terms.sagittal)
        if w.elevation and self.elevation:
            flipped = signed.copy()
            flipped[terms.bones] *= flip[terms.bones]
            unary[0] += w.elevation * self._elevation(signed, terms.bones)
            unary[1] += w.elevation * self._elevation(flipped, terms.bones)
        return unary

    def pair_cost(self, signed: np.ndarray, bones: np.ndarray) -> np.ndarray:
        """``(2, 2, frames - 1)`` [from, to]: the smoothness between frames of keeping or
        flipping ``bones`` (:func:`.priors.smoothness_pair_cost` of the current depths)."""
        depth = signed[bones] * self.size[bones] / self.depth_scale[bones]
        earlier, later = depth[:, :-1], depth[:, 1:]
        keep = self.weights.smoothness * ((earlier - later) ** 2).sum(axis=0)
        flip = self.weights.smoothness * ((earlier + later) ** 2).sum(axis=0)
        return np.stack([np.stack([keep, flip]), np.stack([flip, keep])])
