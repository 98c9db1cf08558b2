"""How sure the refinement is of each residual (:mod:`.refine`): the bone lengths' sigma,
wider for marks that are not a rigid bone, the accelerations' from the marks' own motion,
and the Huber weighting that keeps a non-rigid "bone" from dragging the scale."""

from __future__ import annotations

import numpy as np

LENGTH_SIGMA = 1.0  # px
HUBER_K = 3.0  # bone-length residuals (in LENGTH_SIGMA) beyond which they count linearly
MIN_ACCELERATION_SIGMA = 0.5  # px per frame squared
ACCELERATION_PERCENTILE = 90.0
EXCESS_PERCENTILE = 90.0  # of a bone's drawn length past its length: see length_sigma


def huber(residuals: np.ndarray) -> np.ndarray:
    """Squared residuals up to ``HUBER_K``, linear beyond: a "bone" that is not rigid (two
    marks with a bending spine or tail between them) must not drag the scale.

    >>> huber(np.array([1.0, 10.0])).tolist()
    [1.0, 51.0]
    """
    size = np.abs(residuals)
    return np.where(size <= HUBER_K, size**2, 2 * HUBER_K * size - HUBER_K**2)


def length_sigma(initial: np.ndarray, parents: np.ndarray, lengths: np.ndarray, floor: float) -> np.ndarray:
    """Per bone (joints with a parent, in order): how far its drawn length runs past its
    length (``EXCESS_PERCENTILE`` over the clip), at least ``floor``. Two marks with a
    bending trunk, tail or spine between them are not a rigid bone: drawn longer than
    their median length on many frames, they would pull the scale up (the rigid bones
    absorb a larger scale by leaning out of the image plane, at no cost), so they count
    as much less sure. ``initial`` are the starting positions, which lie on the marks'
    lines of sight with every bone at least its length (longer where the depth clamped).

    >>> start = np.array([[[0.0, 0, 0], [10.0, 0, 0]], [[0.0, 0, 0], [12.0, 0, 0]]])
    >>> length_sigma(start, np.array([-1, 0]), np.array([np.nan, 10.0]), 1.0).tolist()
    [1.8]
    """
    bones = np.flatnonzero(parents >= 0)
    drawn = np.linalg.norm(initial[:, bones] - initial[:, parents[bones]], axis=-1)
    excess = np.nan_to_num(drawn - lengths[bones][None, :], nan=0.0)
    return np.maximum(np.percentile(np.maximum(excess, 0.0), EXCESS_PERCENTILE, axis=0), floor)


def acceleration_sigma(points: np.ndarray) -> np.ndarray:
    """Per joint: a high percentile (``ACCELERATION_PERCENTILE``) of the size of the marks'
    second differences in pixels, at least ``MIN_ACCELERATION_SIGMA``. A joint's depth
    accelerates about as hard as its picture does; the typical (median) 2D acceleration
    held depths too stiffly on fast limbs (measured on the development captures).

    >>> acceleration_sigma(np.zeros((5, 2, 2))).tolist()
    [0.5, 0.5]
    """
    if points.shape[0] < 3:
        return np.full(points.shape[1], MIN_ACCELERATION_SIGMA)
    second = np.linalg.norm(points[2:] - 2 * points[1:-1] + points[:-2], axis=-1)
    return np.maximum(np.nanpercentile(second, ACCELERATION_PERCENTILE, axis=0), MIN_ACCELERATION_SIGMA)
