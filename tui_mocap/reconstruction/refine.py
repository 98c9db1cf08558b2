"""Whole-clip least squares: depths along each mark's line of sight so that every bone
keeps one length for the whole clip and joints move smoothly.

Each marked point fixes a line (orthographic: straight back from the pixel; pinhole: the
pixel's ray), so the unknowns are one depth per joint per frame, plus the scale
(orthographic: pixels per unit of relative length; with a pinhole camera the lengths fix
the units and the fit gives the distance) and the length of every bone the skeleton
gives none for. Residuals, each over its expected size:

- bone length: the bone against its constant length (``LENGTH_SIGMA`` px);
- smoothness: each joint's 3D acceleration against the clip's own typical 2D acceleration
  (robust spread of the marks' second differences, per joint), so fast motion is not
  flattened and slow motion is not left noisy.

Solved by Gauss-Newton with a Levenberg-Marquardt damping. Ordered frame by frame, the
normal matrix of the depths is banded (a bone couples two joints of one frame, an
acceleration three frames of one joint), so one step is a banded Cholesky solve; the
few dense unknowns (scale, free lengths) are eliminated by their Schur complement.
``scipy.optimize.least_squares`` with a sparse Jacobian was tried first: its iterative
trust-region solver took ~28 s for 240 frames of the horse, against milliseconds here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded

from .camera_model import CameraModel

LENGTH_SIGMA = 1.0  # px
HUBER_K = 3.0  # bone-length residuals (in LENGTH_SIGMA) beyond which they count linearly
MIN_ACCELERATION_SIGMA = 0.5  # px per frame squared
ACCELERATION_PERCENTILE = 90.0
MAX_ITERATIONS = 10
# An iteration that lowers the cost by less than this fraction ends the fit: on 1000 frames
# of the horse the cost was within 0.1% of its 15-iteration value after 6 iterations.
TOLERANCE = 1e-3


@dataclass(frozen=True)
class Refinement:
    positions: np.ndarray  # (frames, joints, 3) camera coordinates (orthographic: the caller's pixels)
    scale: float  # orthographic: pixels per unit; pinhole: the focal length over the mean distance
    lengths: np.ndarray  # (joints,) bone lengths in the positions' units (NaN for the root)
    distance: float | None  # pinhole: the subject's mean distance in length units
    iterations: int
    cost_before: float
    cost_after: float


def huber(residuals: np.ndarray) -> np.ndarray:
    """Squared residuals up to ``HUBER_K``, linear beyond: a "bone" that is not rigid (two
    marks with a bending spine or tail between them) must not drag the scale.

    >>> huber(np.array([1.0, 10.0])).tolist()
    [1.0, 51.0]
    """
    size = np.abs(residuals)
    return np.where(size <= HUBER_K, size**2, 2 * HUBER_K * size - HUBER_K**2)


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


class _Problem:
    """Positions ``base + depth * direction``; residuals and their Jacobian."""

    def __init__(self, base, direction, parents, lengths, free_scale, length_sigma, accel_sigma):
        self.base, self.direction = base, direction  # (frames, joints, 3) each
        self.frames, self.joints = base.shape[:2]
        self.bones = np.flatnonzero(parents >= 0)
        self.bone_parents = parents[self.bones]
        known = np.isfinite(lengths[self.bones])
        self.known_lengths = np.where(known, lengths[self.bones], 0.0)
        self.unknown = np.flatnonzero(~known)
        self.free_scale = free_scale
        self.length_sigma = length_sigma
        self.accel_sigma = accel_sigma  # (joints,)
        self.extra = int(free_scale) + self.unknown.size

    def positions(self, depth):
        return self.base + depth[..., None] * self.direction

    def lengths(self, extra, scale):
        lengths = self.known_lengths * (extra[0] if self.free_scale else scale)
        lengths = lengths.copy()
        lengths[self.unknown] = extra[int(self.free_scale):]
        return lengths

    def residuals(self, depth, extra, scale):
        p = self.positions(depth)
        vectors = p[:, self.bones] - p[:, self.bone_parents]
        bone = (np.linalg.norm(vectors, axis=-1) - self.lengths(extra, scale)) / self.length_sigma
        accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / self.accel_sigma[None, :, None]
        return bone, accel

    def cost(self, depth, extra, scale):
        bone, accel = self.residuals(depth, extra, scale)
        return float(np.sum(huber(bone)) + np.sum(accel**2))

    def normal_equations(self, depth, extra, scale):
        """Banded ``JᵀJ`` of the depths (lower form), the dense coupling blocks and ``Jᵀr``."""
        frames, joints = self.frames, self.joints
        n = frames * joints
        bandwidth = 2 * joints
        size = (bandwidth + 1) * n
        band_index, band_value, grad_index, grad_value = [], [], [], []
        p = self.positions(depth)
        bone, accel = self.residuals(depth, extra, scale)
        vectors = p[:, self.bones] - p[:, self.bone_parents]
        unit = vectors / np.maximum(np.linalg.norm(vectors, axis=-1, keepdims=True), 1e-12)
        frame_start = (np.arange(frames) * joints)[:, None]
        child = frame_start + self.bones[None, :]
        parent = frame_start + self.bone_parents[None, :]
        # Iteratively reweighted: a residual past HUBER_K counts linearly (see huber).
        root_weight = np.sqrt(np.minimum(1.0, HUBER_K / np.maximum(np.abs(bone), 1e-12)))
        bone = bone * root_weight
        jc = np.sum(unit * self.direction[:, self.bones], axis=-1) / self.length_sigma * root_weight
        jp = -np.sum(unit * self.direction[:, self.bone_parents], axis=-1) / self.length_sigma * root_weight
        low, high = np.minimum(child, parent), np.maximum(child, parent)
        # band[i - j, j] = A[i, j] for i >= j, accumulated flat as (i - j) * n + j.
        band_index += [child.ravel(), parent.ravel(), ((high - low) * n + low).ravel()]
        band_value += [(jc * jc).ravel(), (jp * jp).ravel(), (jc * jp).ravel()]
        grad_index += [child.ravel(), parent.ravel()]
        grad_value += [(jc * bone).ravel(), (jp * bone).ravel()]
        coupling = np.zeros((n, self.extra))
        dense = np.zeros((self.extra, self.extra))
        extra_gradient = np.zeros(self.extra)
        # Each extra unknown enters the bone residuals linearly: d r / d extra = -length / sigma.
        columns = []
        if self.free_scale:
            columns.append(np.broadcast_to(-self.known_lengths / self.length_sigma, bone.shape))
        for slot in self.unknown:
            column = np.zeros(bone.shape)
            column[:, slot] = -1.0 / self.length_sigma
            columns.append(column)
        columns = [column * root_weight for column in columns]
        for k, column in enumerate(columns):
            coupling[:, k] = (np.bincount(child.ravel(), (jc * column).ravel(), n)
                              + np.bincount(parent.ravel(), (jp * column).ravel(), n))
            extra_gradient[k] = np.sum(column * bone)
            for m, other in enumerate(columns):
                dense[k, m] = np.sum(column * other)
        if frames >= 3:
            weight = 1.0 / self.accel_sigma  # (joints,)
            coefficients = (1.0, -2.0, 1.0)
            index = (np.arange(frames - 2)[:, None] * joints + np.arange(joints)[None, :])
            d = [self.direction[s : s + frames - 2] * weight[None, :, None] for s in range(3)]
            for a in range(3):
                for b in range(a, 3):
                    value = coefficients[a] * coefficients[b] * np.sum(d[a] * d[b], axis=-1)
                    band_index.append(((b - a) * joints * n + index + a * joints).ravel())
                    band_value.append(value.ravel())
            for s in range(3):
                grad_index.append((index + s * joints).ravel())
                grad_value.append((coefficients[s] * np.sum(d[s] * accel, axis=-1)).ravel())
        band = np.bincount(np.concatenate(band_index), np.concatenate(band_value), size).reshape(bandwidth + 1, n)
        gradient = np.bincount(np.concatenate(grad_index), np.concatenate(grad_value), n)
        return band, gradient, coupling, dense, extra_gradient

    def step(self, depth, extra, scale, damping):
        band, gradient, coupling, dense, extra_gradient = self.normal_equations(depth, extra, scale)
        band = band.copy()
        band[0] += damping * np.maximum(band[0], 1e-9)
        factor = cholesky_banded(band, lower=True)
        if self.extra == 0:
            return -cho_solve_banded((factor, True), gradient), np.zeros(0)
        solved = cho_solve_banded((factor, True), np.column_stack([gradient, coupling]))
        a_inv_g, a_inv_c = solved[:, 0], solved[:, 1:]
        dense = dense + damping * np.diag(np.maximum(np.diag(dense), 1e-9))
        schur = dense - coupling.T @ a_inv_c
        extra_step = np.linalg.solve(schur, -(extra_gradient - coupling.T @ a_inv_g))
        return -(a_inv_g + a_inv_c @ extra_step), extra_step


def _levenberg_marquardt(problem: _Problem, depth, extra, scale, max_iterations):
    cost = before = problem.cost(depth, extra, scale)
    damping = 1e-4
    iterations = 0
    for iterations in range(1, max_iterations + 1):
        try:
            step, extra_step = problem.step(depth, extra, scale, damping)
        except LinAlgError:
            damping *= 10
            continue
        trial_depth = depth + step.reshape(depth.shape)
        trial_extra = extra + extra_step
        trial = problem.cost(trial_depth, trial_extra, scale)
        if trial < cost:
            improvement = (cost - trial) / max(cost, 1e-12)
            depth, extra, cost = trial_depth, trial_extra, trial
            damping = max(damping / 3, 1e-7)
            if improvement < TOLERANCE:
                break
        else:
            damping *= 10
            if damping > 1e6:
                break
    return depth, extra, iterations, before, cost


def refine_clip(points: np.ndarray, initial: np.ndarray, parents: np.ndarray, lengths: np.ndarray,
                camera: CameraModel, scale: float, fixed_scale: bool = False,
                max_iterations: int = MAX_ITERATIONS) -> Refinement:
    """Refine ``initial (frames, joints, 3)`` on the lines of sight of ``points (frames, joints, 2)``.

    Orthographic: ``points`` and ``initial`` are pixels about an origin the caller chose
    (X right, Y up, as :func:`.from_points.image_to_world` gives), ``lengths`` relative and
    ``scale`` the starting pixels per unit (kept when ``fixed_scale``). Pinhole: ``points``
    are image pixels, ``initial`` camera coordinates in length units, and ``scale`` the
    pixels per unit at the subject (it sizes the tolerances).
    """
    points = np.asarray(points, np.float64)
    initial = np.asarray(initial, np.float64)
    lengths = np.asarray(lengths, np.float64)
    frames, joints = points.shape[:2]
    accel = acceleration_sigma(points)
    if camera.is_pinhole:
        focal, centre = camera.focal_pixels, camera.principal_point
        direction = np.stack([(points[..., 0] - centre[0]) / focal, (centre[1] - points[..., 1]) / focal,
                              -np.ones((frames, joints))], axis=-1)
        base = np.zeros_like(direction)
        depth = -initial[..., 2]
        unit_pixels = float(scale)
        free_scale = False
    else:
        direction = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (frames, joints, 3))
        base = np.concatenate([points, np.zeros((frames, joints, 1))], axis=-1)
        depth = initial[..., 2].copy()
        unit_pixels = 1.0
        free_scale = not fixed_scale
    problem = _Problem(base, direction, parents, lengths, free_scale, LENGTH_SIGMA / unit_pixels, accel / unit_pixels)
    extra = []
    if free_scale:
        extra.append(scale)
    for slot in problem.unknown:
        bone = problem.bones[slot]
        extra.append(float(np.median(np.linalg.norm(initial[:, bone] - initial[:, parents[bone]], axis=-1))))
    multiplier = 1.0 if camera.is_pinhole else float(scale)  # of the known lengths when the scale is not free
    depth, extra, iterations, before, after = _levenberg_marquardt(problem, depth, np.array(extra, np.float64), multiplier,
                                                                   max_iterations)
    positions = problem.positions(depth)
    fitted_scale = float(extra[0]) if free_scale else float(scale)
    all_lengths = np.full(joints, np.nan)
    all_lengths[problem.bones] = problem.lengths(extra, multiplier)
    distance = None
    if camera.is_pinhole:
        distance = float(np.mean(depth))
        fitted_scale = camera.focal_pixels / distance
    return Refinement(positions, fitted_scale, all_lengths, distance, iterations, before, after)
