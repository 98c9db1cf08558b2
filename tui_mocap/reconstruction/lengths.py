"""The subject's own bone lengths, from the marks over the clip.

A bone is never drawn longer than its length times the scale, and is drawn at its full
length where it crosses the image plane, so a high percentile of its drawn length over the
clip (``ENVELOPE_PERCENTILE``) is its length when it crossed the plane at all. A template's
length (SKELETON.json) is a prior: where the marks reach within ``TEMPLATE_BAND`` of it, or
pass it, the marks' length wins; where they stay far shorter the bone may never have left
depth, and the template's length is kept, with a low confidence. Paired limbs (left and
right, :mod:`..annotation.sides`) get one length: each side is drawn no longer than it, so it is the
longer side's. A length the user measured (``length_measured`` in SKELETON.json) is kept.

The whole-clip refinement (:mod:`.refine`) then fits the lengths taken from the marks
together with the scale, each held near this first estimate; the template's and the
measured ones stay fixed in proportion.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..annotation.sides import body_sides, mirror_joints

ENVELOPE_PERCENTILE = 95.0  # of a bone's drawn length over the clip
# Templates differ from a subject by 10-20% a bone; a bone whose marks stay more than this
# short of the template's length is taken as one that never came near the image plane.
TEMPLATE_BAND = 0.25
IN_PLANE_DEGREES = 10.0  # a frame within this of the image plane measures the length to 1.5%
# How far the refinement lets a length taken from the marks move from its first estimate.
LENGTH_PRIOR = 0.01
SURE_FRAMES = 3.0  # confidence 1 - exp(-frames in the plane / SURE_FRAMES): 3 frames 63%, 9 frames 95%

MEASURED, FROM_MARKS, FROM_TEMPLATE = "measured", "marks", "template"


@dataclass(frozen=True)
class SubjectLengths:
    lengths: np.ndarray  # (joints,) relative lengths (the template's units); NaN for the root
    source: tuple[str, ...]  # per joint: MEASURED, FROM_MARKS, FROM_TEMPLATE ("" for the root)
    group: np.ndarray  # (joints,) paired limbs share a number; -1 for the root

    @property
    def free(self) -> np.ndarray:
        """Lengths the refinement fits (taken from the marks)."""
        return np.array([s == FROM_MARKS for s in self.source])


def length_groups(names: list[str], parents: np.ndarray, written: Sequence[str | None] | None = None,
                  lengths: np.ndarray | None = None) -> np.ndarray:
    """Per joint a group number, shared by the bones into the two joints that mirror each
    other on paired limbs (paired limbs have equal lengths); -1 for the root. The pairs
    are :mod:`..annotation.sides`' (``written``: the sides written on the joints;
    ``lengths``: the template's, for pairs found by the tree's shape).

    >>> length_groups(["hips", "left_knee", "right_knee", "spine"], np.array([-1, 0, 0, 0])).tolist()
    [-1, 1, 1, 3]
    >>> length_groups(["hips", "hip_a", "knee_a", "hip_b", "knee_b"], np.array([-1, 0, 1, 0, 3]), [None, "left", None, None, None]).tolist()
    [-1, 1, 2, 1, 2]
    """
    parents = np.asarray(parents)
    partner = mirror_joints(names, parents, body_sides(names, parents, written, lengths))
    group = np.where(parents >= 0, np.arange(len(names)), -1)
    for joint, other in enumerate(partner.tolist()):
        if other >= 0 and other != joint and group[joint] >= 0 and group[other] >= 0:
            group[other] = group[joint] = min(group[joint], group[other])
    return group


def subject_lengths(bone_pixels: np.ndarray, template: np.ndarray, measured: np.ndarray, group: np.ndarray,
                    scale: float) -> SubjectLengths:
    """Relative lengths from drawn lengths ``bone_pixels (frames, joints)`` (NaN for the
    root), the template's relative ``template (joints,)`` (NaN: none given), which of them
    the user ``measured``, the pairs' ``group`` and the first ``scale`` (pixels per unit).

    >>> drawn = np.array([[np.nan, 12.0, 4.0, 2.0], [np.nan, 12.0, 5.0, 3.0]])
    >>> found = subject_lengths(drawn, np.array([np.nan, 1.0, 1.0, 1.0]), np.array([False, False, False, True]),
    ...                         np.array([-1, 1, 2, 3]), 10.0)
    >>> found.lengths.round(2).tolist(), found.source
    ([nan, 1.2, 1.0, 1.0], ('', 'marks', 'template', 'measured'))
    """
    template = np.asarray(template, np.float64)
    is_bone = np.asarray(group) >= 0
    envelope = np.full(template.shape, np.nan)
    drawn = is_bone & np.isfinite(bone_pixels).any(axis=0)
    envelope[drawn] = np.nanpercentile(bone_pixels[:, drawn], ENVELOPE_PERCENTILE, axis=0) / max(scale, 1e-12)
    lengths = template.copy()
    source = [""] * template.shape[0]
    for g in np.unique(group[is_bone]):
        members = np.flatnonzero(group == g)
        if measured[members].any():
            # Each measured side as typed; an unmeasured side of a pair takes its measured twin's.
            twin = np.nanmax(np.where(measured[members], template[members], np.nan))
            lengths[members] = np.where(measured[members], template[members], twin)
            kind = MEASURED
        else:
            reach = np.nanmax(envelope[members]) if np.isfinite(envelope[members]).any() else np.nan
            prior = np.nanmean(template[members]) if np.isfinite(template[members]).any() else np.nan
            if np.isfinite(reach) and not reach < (1 - TEMPLATE_BAND) * prior:  # no template: the marks
                lengths[members], kind = reach, FROM_MARKS
            else:
                lengths[members], kind = prior, FROM_TEMPLATE
        for joint in members:
            source[joint] = kind
    lengths[~is_bone] = np.nan
    return SubjectLengths(lengths, tuple(source), np.asarray(group))


def length_confidence(positions: np.ndarray, parents: np.ndarray, source: tuple[str, ...],
                      group: np.ndarray | None = None) -> np.ndarray:
    """Per joint how sure the length is, 0 to 1: measured ones 1; the others by the frames
    where the bone lies within ``IN_PLANE_DEGREES`` of the image plane in ``positions
    (frames, joints, 3)``, where its drawn length is its length (over both sides of a
    ``group`` of paired limbs that share it); NaN for the root.

    >>> p = np.array([[[0.0, 0, 0], [1.0, 0, 0], [0, 0, 1.0]]] * 3)
    >>> length_confidence(p, np.array([-1, 0, 0]), ("", "marks", "template")).round(2).tolist()
    [nan, 0.63, 0.0]
    >>> length_confidence(p, np.array([-1, 0, 0]), ("", "marks", "marks"), np.array([-1, 1, 1])).round(2).tolist()
    [nan, 0.63, 0.63]
    """
    confidence = np.full(parents.shape[0], np.nan)
    bones = np.flatnonzero(parents >= 0)
    vectors = positions[:, bones] - positions[:, parents[bones]]
    length = np.maximum(np.linalg.norm(vectors, axis=-1), 1e-12)
    counts = np.zeros(parents.shape[0])
    counts[bones] = (np.abs(vectors[..., 2]) / length <= np.sin(np.radians(IN_PLANE_DEGREES))).sum(axis=0)
    if group is not None:
        shared = np.zeros(parents.shape[0])
        np.add.at(shared, np.maximum(group, 0), np.where(group >= 0, counts, 0.0))
        counts = np.where(group >= 0, shared[np.maximum(group, 0)], counts)
    confidence[bones] = 1.0 - np.exp(-counts[bones] / SURE_FRAMES)
    confidence[[j for j in bones if source[j] == MEASURED]] = 1.0
    return confidence


@dataclass(frozen=True)
class LengthGroups:
    """The bone lengths the refinement fits, as extra unknowns: one per group of bones
    (paired limbs share one); a held one is pulled towards the scale times its first
    estimate with a spread of ``LENGTH_PRIOR`` of it."""

    slot: np.ndarray  # (bones,) index of the fitted length of each bone, -1: known
    target: np.ndarray  # (count,) relative length a fitted one is held near; NaN: not held
    spread: np.ndarray  # (count,) the hold's sigma, in the positions' units
    held_bones: np.ndarray  # (count,) bones sharing each held length (0: not held)
    start_length: np.ndarray  # (count,) where a held one starts; NaN: from the starting positions

    @property
    def count(self) -> int:
        return int(self.target.shape[0])

    @classmethod
    def unknown_only(cls, lengths: np.ndarray) -> LengthGroups:
        """Each bone with no length (NaN) fitted on its own, not held.

        >>> LengthGroups.unknown_only(np.array([1.0, np.nan, np.nan])).slot.tolist()
        [-1, 0, 1]
        """
        unknown = ~np.isfinite(lengths)
        slot = np.where(unknown, np.cumsum(unknown) - 1, -1)
        count = int(unknown.sum())
        return cls(slot, np.full(count, np.nan), np.ones(count), np.zeros(count), np.full(count, np.nan))

    @classmethod
    def held(cls, lengths: np.ndarray, groups: np.ndarray, scale: float) -> LengthGroups:
        """Bones with a group number >= 0 fitted, one length per number, held near ``scale``
        times their relative ``lengths``; bones with no length also fitted, not held.

        >>> g = LengthGroups.held(np.array([1.0, 2.0, 2.0, np.nan]), np.array([-1, 4, 4, -1]), 10.0)
        >>> g.slot.tolist(), g.target.tolist(), g.held_bones.tolist()
        ([-1, 0, 0, 1], [2.0, nan], [2.0, 0.0])
        """
        groups = np.where(np.isfinite(lengths), groups, -1)
        numbers = np.unique(groups[groups >= 0])
        slot = np.searchsorted(numbers, groups)
        slot = np.where(groups >= 0, slot, -1)
        target = np.array([np.mean(lengths[groups == n]) for n in numbers])
        unknown = cls.unknown_only(lengths)
        slot = np.where(unknown.slot >= 0, unknown.slot + numbers.size, slot)
        return cls(slot, np.concatenate([target, unknown.target]),
                   np.concatenate([LENGTH_PRIOR * scale * target, unknown.spread]),
                   np.concatenate([np.bincount(slot[slot >= 0], minlength=numbers.size)[:numbers.size], unknown.held_bones]),
                   np.concatenate([scale * target, unknown.start_length]))

    def residuals(self, fitted: np.ndarray, scale: float) -> np.ndarray:
        """Each fitted length's distance from its hold, in spreads (0 where not held)."""
        return np.where(np.isfinite(self.target), (fitted - scale * np.nan_to_num(self.target)) / self.spread, 0.0)

    def start(self, drawn: np.ndarray) -> list[float]:
        """Starting values: a held length its hold, the others the median over the frames of
        their bone's length ``drawn (frames, bones)`` in the starting positions."""
        return [float(self.start_length[g]) if np.isfinite(self.start_length[g])
                else float(np.median(drawn[:, np.flatnonzero(self.slot == g)[0]])) for g in range(self.count)]
