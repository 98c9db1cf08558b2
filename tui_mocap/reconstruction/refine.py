"""Whole-clip least squares: depths along each mark's line of sight so that every bone
keeps one length for the whole clip and joints move smoothly.

Each marked point fixes a line (orthographic: straight back from the pixel; pinhole: the
pixel's ray), so the unknowns are one depth per joint per frame, plus the scale
(orthographic: pixels per unit of relative length; with a pinhole camera the lengths fix
the units and the fit gives the distance) and the length of every bone the skeleton
gives none for. Residuals, each over its expected size:

- bone length: the bone against its constant length (``LENGTH_SIGMA`` px, more for marks
  that are not a rigid bone, see :func:`length_sigma`);
- smoothness: each joint's 3D acceleration against the clip's own typical 2D acceleration
  (robust spread of the marks' second differences, per joint), so fast motion is not
  flattened and slow motion is not left noisy;
- the user's depth signs and typed depths, made to hold exactly after every step;
- the scale pays for the room a longer bone has to lean out of the image plane
  (``DIRECTION_PRIOR``), so a side-on clip does not trade its noise for a larger scale.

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
from scipy.linalg.lapack import dtbtrs

from .camera_model import CameraModel
from .lengths import LengthGroups
from .refine_weights import HUBER_K, LENGTH_SIGMA, acceleration_sigma, huber, length_sigma

MAX_ITERATIONS = 10
# An iteration that lowers the cost by less than this fraction ends the fit: on 1000 frames
# of the horse the cost was within 0.1% of its 15-iteration value after 6 iterations.
TOLERANCE = 1e-3
# The user's depth signs: after every step a bone that leans less than SIGN_MARGIN_PIXELS
# its way is set to that (its descendants move with it); in the step itself every pixel
# short costs (1 / HARD_SIGN_SIGMA_PIXELS)², so the step already respects the signs it
# touches. A smaller sigma made steps that cross other bones' signs (outside the
# linearisation) cost so much that none was accepted.
HARD_SIGN_SIGMA_PIXELS = 0.1
SIGN_MARGIN_PIXELS = 0.05
# Typed depths likewise: set exactly after every step, and in the step held to about this
# (much tighter and the damping of the scale, which a typed depth in pixels moves with,
# choked the scale's steps).
TYPED_SIGMA_PIXELS = 0.1
# Weight of the uniform-direction prior (see _Problem.prior_cost) per bone and frame; below
# 1 as neighbouring frames are far from independent draws. Chosen on the development
# captures (two dogs, CMU 01_01; bench/bench_depth.py): 0, 0.1, 0.3, 1 and 3 gave from
# 15 degrees above, with the true signs, 2.46, 2.44, 2.49, 2.67, 3.34 degrees (mean of the
# clips' medians) and p95 9.8, 9.6, 9.9, 10.4, 11.3; with solved signs 0.3 was best.
DIRECTION_PRIOR = 0.3
ACCEL_COEFFICIENTS = (1.0, -2.0, 1.0)  # a second difference


@dataclass(frozen=True)
class Refinement:
    positions: np.ndarray  # (frames, joints, 3) camera coordinates (orthographic: the caller's pixels)
    scale: float  # orthographic: pixels per unit; pinhole: the focal length over the mean distance
    lengths: np.ndarray  # (joints,) bone lengths in the positions' units (NaN for the root)
    distance: float | None  # pinhole: the subject's mean distance in length units
    iterations: int
    cost_before: float
    cost_after: float


@dataclass(frozen=True)
class _SignTerm:
    target: np.ndarray  # (frames, bones) +1 towards the camera, -1 away, 0 free
    sigma: np.ndarray  # positions' units, broadcast to target
    margin: float


class _Problem:
    """Positions ``base + depth * direction``; residuals and their Jacobian."""

    def __init__(self, base, direction, parents, lengths, free_scale, length_sigma, accel_sigma, unit_pixels=1.0,
                 groups: LengthGroups | None = None):
        self.base, self.direction = base, direction  # (frames, joints, 3) each
        self.frames, self.joints = base.shape[:2]
        self.bones = np.flatnonzero(parents >= 0)
        self.bone_parents = parents[self.bones]
        # Each bone's length is either known (the scale times its relative length) or one of
        # the fitted lengths (extra unknowns after the scale): with no length given, or taken
        # from the marks (``groups``: paired limbs share one, held near its first estimate).
        self.groups = groups if groups is not None else LengthGroups.unknown_only(lengths[self.bones])
        self.known_lengths = np.where(self.groups.slot < 0, np.nan_to_num(lengths[self.bones]), 0.0)
        self.unknown = np.flatnonzero(self.groups.slot >= 0)
        self.free_scale = free_scale
        self.length_sigma = np.broadcast_to(np.asarray(length_sigma, np.float64), self.bones.shape)  # per bone
        self.accel_sigma = accel_sigma  # (joints,)
        self.extra = int(free_scale) + self.groups.count
        self.unit_pixels = unit_pixels  # pixels per unit of the positions
        self.sign_terms: list[_SignTerm] = []
        self.bone_offsets = self.bones - self.bone_parents  # each bone's diagonal in the band: parents come first
        self.at_child = (self.bones[:, None] == np.arange(self.joints)).astype(np.float64)  # (bones, joints)
        self.at_parent = (self.bone_parents[:, None] == np.arange(self.joints)).astype(np.float64)
        # d (bone residual) / d (extra unknown) is -length / sigma: the scale's column holds
        # the known relative lengths, each fitted length's the bones that share it.
        self.bone_extra = np.zeros((self.bones.size, self.extra))
        if free_scale:
            self.bone_extra[:, 0] = -self.known_lengths / self.length_sigma
        for group in range(self.groups.count):
            slots = self.groups.slot == group
            self.bone_extra[slots, int(free_scale) + group] = -1.0 / self.length_sigma[slots]
        self.typed = self.typed_given = None
        self._accel_terms: dict[tuple[int, int], np.ndarray] | None = None
        self.prior_count = 0.0  # bone-frames whose direction prior acts on the scale
        self.group_prior_count = np.zeros(self.groups.count)  # ... on each fitted length

    def keep_signs(self, target: np.ndarray, sigma, margin: float = 0.0) -> None:
        """Pay ``((target * depth - margin) / sigma)²`` where a bone's depth (``target`` +1:
        towards the camera) falls short of ``margin``, and clamp it there after every step
        (:meth:`project`); ``target (frames, joints)``, 0: free."""
        target = np.asarray(target, np.float64)[:, self.bones]
        if np.any(target != 0):
            self.sign_terms.append(_SignTerm(target, np.asarray(sigma, np.float64), float(margin)))

    def keep_typed(self, typed: np.ndarray) -> None:
        """Bone depths the user typed ``(frames, joints)`` in length units (NaN: free)."""
        typed = np.asarray(typed, np.float64)[:, self.bones]
        if np.isfinite(typed).any():
            self.typed_given = np.isfinite(typed)
            self.typed = np.where(self.typed_given, typed, 0.0)

    def positions(self, depth):
        return self.base + depth[..., None] * self.direction

    def lengths(self, extra, scale):
        lengths = self.known_lengths * (extra[0] if self.free_scale else scale)
        lengths = lengths.copy()
        lengths[self.unknown] = extra[int(self.free_scale):][self.groups.slot[self.unknown]]
        return lengths

    def scale_now(self, extra, scale):
        return extra[0] if self.free_scale else scale

    def project(self, depth, extra, scale):
        """``depth`` with the user's signs and typed depths made to hold exactly: each bone's
        depth clamped to its sign's margin or set to its typed value, root to leaves."""
        if not self.sign_terms and self.typed is None:
            return depth
        dz = self.bone_depths(self.positions(depth))
        wanted = dz.copy()
        for sign in self.sign_terms:
            wanted = np.where((sign.target != 0) & (sign.target * wanted < sign.margin), sign.target * sign.margin, wanted)
        if self.typed is not None:
            unit = extra[0] if self.free_scale else scale
            wanted = np.where(self.typed_given, self.typed * unit, wanted)
        if np.array_equal(wanted, dz):
            return depth
        return self.with_bone_depths(depth, wanted)

    def with_bone_depths(self, depth, wanted):
        """``depth`` moved along the lines of sight so that the bones' depths are ``wanted
        (frames, bones)``; the roots stay."""
        z = self.positions(depth)[..., 2].copy()
        for slot in range(self.bones.size):  # joints are in definition order: parents first
            z[:, self.bones[slot]] = z[:, self.bone_parents[slot]] + wanted[:, slot]
        return (z - self.base[..., 2]) / self.direction[..., 2]

    def bone_depths(self, p):
        """Each bone's depth (towards the camera) in the positions' units, ``(frames, bones)``."""
        return p[:, self.bones, 2] - p[:, self.bone_parents, 2]

    def residuals(self, depth, extra, scale):
        p = self.positions(depth)
        vectors = p[:, self.bones] - p[:, self.bone_parents]
        bone = (np.linalg.norm(vectors, axis=-1) - self.lengths(extra, scale)) / self.length_sigma
        accel = (p[2:] - 2 * p[1:-1] + p[:-2]) / self.accel_sigma[None, :, None]
        return bone, accel

    def depth_residuals(self, depth, extra, scale):
        """The sign and typed-depth residuals, each ``(frames, bones)`` (0 where they do not apply)."""
        dz = self.bone_depths(self.positions(depth))
        terms = []
        for sign in self.sign_terms:
            terms.append(np.where(sign.target != 0, np.minimum(sign.target * dz - sign.margin, 0.0), 0.0) / sign.sigma)
        if self.typed is not None:
            unit = extra[0] if self.free_scale else scale
            terms.append(np.where(self.typed_given, dz - self.typed * unit, 0.0) / TYPED_SIGMA_PIXELS * self.unit_pixels)
        return terms

    def cost(self, depth, extra, scale):
        bone, accel = self.residuals(depth, extra, scale)
        total = float(np.sum(huber(bone)) + np.sum(accel**2))
        total += sum(float(np.sum(r**2)) for r in self.depth_residuals(depth, extra, scale))
        fitted = extra[int(self.free_scale):]
        total += float(np.sum(self.groups.residuals(fitted, self.scale_now(extra, scale)) ** 2))
        total += 2 * float(np.sum(self.group_prior_count * np.log(np.maximum(fitted, 1e-12))))
        return total + self.prior_cost(depth, extra)

    def prior_cost(self, depth, extra):
        """Bone directions a priori uniform on the sphere: a bone whose full length is ``L``
        pixels has its depth uniform over ``[-L, L]``, so every bone on every frame costs
        ``2 log L`` (the cost is minus twice the log likelihood). Without it nothing in the
        data stops the scale from growing on a clip whose bones stay in the image plane:
        a longer bone just leans out of the plane at no cost (see ``DIRECTION_PRIOR``)."""
        if not self.prior_count:
            return 0.0
        if self.free_scale:
            return 2 * self.prior_count * float(np.log(max(extra[0], 1e-12)))
        return -2 * self.prior_count * float(np.log(max(np.mean(depth), 1e-12)))

    def prior_gradient(self, depth, extra):
        """Half the gradient of :meth:`prior_cost` (the normal equations' ``Jᵀr`` convention):
        for the scale, and for every depth."""
        if not self.prior_count:
            return 0.0, 0.0
        if self.free_scale:
            return self.prior_count / max(extra[0], 1e-12), 0.0
        return 0.0, -self.prior_count / max(float(np.mean(depth)), 1e-12) / depth.size

    def normal_equations(self, depth, extra, scale):
        """Banded ``JᵀJ`` of the depths (lower form), the dense coupling blocks and ``Jᵀr``.
        Ordered frame by frame, a bone's terms land on fixed diagonals of the band (its two
        joints lie ``child - parent`` apart in every frame) and an acceleration's on the
        diagonals ``0, joints, 2 joints``, so each kind of term is added along whole diagonals."""
        frames, joints = self.frames, self.joints
        n = frames * joints
        band = np.zeros((2 * joints + 1, frames, joints))
        gradient = np.zeros((frames, joints))
        coupling = np.zeros((frames, joints, self.extra))
        dense = np.zeros((self.extra, self.extra))
        extra_gradient = np.zeros(self.extra)
        p = self.positions(depth)
        bone, accel = self.residuals(depth, extra, scale)
        vectors = p[:, self.bones] - p[:, self.bone_parents]
        unit = vectors / np.maximum(np.linalg.norm(vectors, axis=-1, keepdims=True), 1e-12)

        def add_pair_terms(residual, jc, jp, extra_terms=None):
            """Residuals ``(frames, bones)`` that each depend on one bone's two joints, and on the
            extra unknowns through ``extra_terms``: a weight ``(frames, bones)`` and the
            derivatives ``(bones, extra)`` it multiplies."""
            band[0] += (jc * jc) @ self.at_child + (jp * jp) @ self.at_parent
            band[self.bone_offsets, :, self.bone_parents] += (jc * jp).T
            gradient[:] += (jc * residual) @ self.at_child + (jp * residual) @ self.at_parent
            if extra_terms is not None:
                weight, derivatives = extra_terms
                spread = np.concatenate([self.at_child[:, :, None] * derivatives[:, None, :],
                                         self.at_parent[:, :, None] * derivatives[:, None, :]]).reshape(2 * self.bones.size, self.joints * self.extra)
                coupling[:] += (np.concatenate([jc * weight, jp * weight], axis=1) @ spread).reshape(coupling.shape)
                extra_gradient[:] += derivatives.T @ (weight * residual).sum(axis=0)
                dense[:] += derivatives.T @ ((weight * weight).sum(axis=0)[:, None] * derivatives)

        # Iteratively reweighted: a residual past HUBER_K counts linearly (see huber).
        root_weight = np.sqrt(np.minimum(1.0, HUBER_K / np.maximum(np.abs(bone), 1e-12)))
        jc = np.einsum("fbk,fbk->fb", unit, self.direction[:, self.bones]) / self.length_sigma * root_weight
        jp = -np.einsum("fbk,fbk->fb", unit, self.direction[:, self.bone_parents]) / self.length_sigma * root_weight
        add_pair_terms(bone * root_weight, jc, jp, (root_weight, self.bone_extra) if self.extra else None)

        dz_child = self.direction[:, self.bones, 2]
        dz_parent = -self.direction[:, self.bone_parents, 2]
        residuals = self.depth_residuals(depth, extra, scale)
        for sign, residual in zip(self.sign_terms, residuals):
            active = (residual < 0) * sign.target / sign.sigma
            add_pair_terms(residual, active * dz_child, active * dz_parent)
        if self.typed is not None:
            weight = np.where(self.typed_given, self.unit_pixels / TYPED_SIGMA_PIXELS, 0.0)
            typed_terms = None
            if self.free_scale:  # the typed depth is in units of the scale
                on_scale = np.zeros((self.bones.size, self.extra))
                on_scale[:, 0] = 1.0
                typed_terms = (-np.where(self.typed_given, self.typed, 0.0) * weight, on_scale)
            add_pair_terms(residuals[len(self.sign_terms)], weight * dz_child, weight * dz_parent, typed_terms)

        if frames >= 3:
            d = self._accel_directions()
            for (a, b), value in self._accel_band().items():
                band[(b - a) * joints, a : a + frames - 2] += value
            for s, coefficient in enumerate(ACCEL_COEFFICIENTS):
                gradient[s : s + frames - 2] += coefficient * np.einsum("fjk,fjk->fj", d[s], accel)
        band = band.reshape(-1, n)
        gradient = gradient.reshape(n)
        scale_part, depth_part = self.prior_gradient(depth, extra)
        if self.free_scale:
            extra_gradient[0] += scale_part
        self._add_length_priors(extra, scale, dense, extra_gradient)
        gradient += depth_part
        return band, gradient, coupling.reshape(n, self.extra), dense, extra_gradient

    def _accel_directions(self) -> list[np.ndarray]:
        """Each of an acceleration's three frames' lines of sight over its sigma."""
        weight = 1.0 / self.accel_sigma  # (joints,)
        return [self.direction[s : s + self.frames - 2] * weight[None, :, None] for s in range(3)]

    def _accel_band(self) -> dict[tuple[int, int], np.ndarray]:
        """The accelerations' part of ``JᵀJ`` (it does not depend on the depths: worked out
        once), keyed by the two frames of the acceleration it couples."""
        if self._accel_terms is None:
            d = self._accel_directions()
            self._accel_terms = {(a, b): ACCEL_COEFFICIENTS[a] * ACCEL_COEFFICIENTS[b] * np.einsum("fjk,fjk->fj", d[a], d[b])
                                 for a in range(3) for b in range(a, 3)}
        return self._accel_terms

    def _add_length_priors(self, extra, scale, dense, extra_gradient) -> None:
        """The fitted lengths' pull towards the scale times their first estimate, and the
        direction prior on each (see :meth:`prior_cost`), into the dense normal equations."""
        offset = int(self.free_scale)
        fitted = extra[offset:]
        residual = self.groups.residuals(fitted, self.scale_now(extra, scale))
        held = np.flatnonzero(np.isfinite(self.groups.target))
        for group in held:
            jacobian = np.zeros(self.extra)
            jacobian[offset + group] = 1.0 / self.groups.spread[group]
            if self.free_scale:
                jacobian[0] = -self.groups.target[group] / self.groups.spread[group]
            dense += np.outer(jacobian, jacobian)
            extra_gradient += jacobian * residual[group]
        extra_gradient[offset:] += self.group_prior_count / np.maximum(fitted, 1e-12)

    def step(self, equations, damping):
        """The damped Gauss-Newton step from :meth:`normal_equations` (kept for a retry with
        more damping: a rejected step leaves the point, so its equations, as they were)."""
        band, gradient, coupling, dense, extra_gradient = equations
        band = band.copy()
        band[0] += damping * np.maximum(band[0], 1e-9)
        factor = cholesky_banded(band, overwrite_ab=True, lower=True, check_finite=False)
        if self.extra == 0:
            return -cho_solve_banded((factor, True), gradient, check_finite=False), np.zeros(0)
        # With A = L Lᵀ, the Schur complement D - Cᵀ A⁻¹ C is D - (L⁻¹ C)ᵀ (L⁻¹ C): the coupling
        # columns need only the forward half of the solve, the depths' step one back solve.
        half, info = dtbtrs(factor, np.column_stack([gradient, coupling]), uplo="L")
        if info:
            raise LinAlgError("the banded factor is singular")
        half_g, half_c = half[:, 0], half[:, 1:]
        dense = dense + damping * np.diag(np.maximum(np.diag(dense), 1e-9))
        extra_step = np.linalg.solve(dense - half_c.T @ half_c, -(extra_gradient - half_c.T @ half_g))
        depth_step, info = dtbtrs(factor, (half_g + half_c @ extra_step)[:, None], uplo="L", trans="T", overwrite_b=True)
        if info:
            raise LinAlgError("the banded factor is singular")
        return -depth_step[:, 0], extra_step


def _levenberg_marquardt(problem: _Problem, depth, extra, scale, max_iterations):
    depth = problem.project(depth, extra, scale)
    cost = before = problem.cost(depth, extra, scale)
    damping = 1e-4
    iterations = 0
    equations = None
    for iterations in range(1, max_iterations + 1):
        if equations is None:
            equations = problem.normal_equations(depth, extra, scale)
        try:
            step, extra_step = problem.step(equations, damping)
        except LinAlgError:
            damping *= 10
            continue
        trial_extra = extra + extra_step
        trial_depth = problem.project(depth + step.reshape(depth.shape), trial_extra, scale)
        trial = problem.cost(trial_depth, trial_extra, scale)
        if trial < cost:
            improvement = (cost - trial) / max(cost, 1e-12)
            depth, extra, cost = trial_depth, trial_extra, trial
            equations = None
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
                max_iterations: int = MAX_ITERATIONS, user_signs: np.ndarray | None = None,
                typed_depth: np.ndarray | None = None, direction_prior: float = DIRECTION_PRIOR,
                fitted_lengths: np.ndarray | None = None) -> Refinement:
    """Refine ``initial (frames, joints, 3)`` on the lines of sight of ``points (frames, joints, 2)``.

    Orthographic: ``points`` and ``initial`` are pixels about an origin the caller chose
    (X right, Y up, as :func:`.from_points.image_to_world` gives), ``lengths`` relative and
    ``scale`` the starting pixels per unit (kept when ``fixed_scale``). Pinhole: ``points``
    are image pixels, ``initial`` camera coordinates in length units, and ``scale`` the
    pixels per unit at the subject (it sizes the tolerances).

    ``user_signs (frames, joints)`` (+1 towards the camera, -1 away, 0 free) are kept: the
    bone leans that way by at least ``SIGN_MARGIN_PIXELS``. ``typed_depth`` (length units,
    NaN free) are kept as the bone's depth from its parent. ``direction_prior``: see
    ``DIRECTION_PRIOR`` (a parameter for measuring). ``fitted_lengths (joints,)``: a group
    number per bone whose length is fitted, held near ``scale`` times its relative length
    (paired limbs share a number), -1 where the length is kept in proportion (orthographic
    only); lengths not given (NaN) are always fitted.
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
    if camera.is_pinhole:
        # The start is weak perspective, so its bones' lengths follow their distance, not
        # their rigidity: telling non-rigid marks apart that way cost 1-2 degrees at 3 m.
        sigma = LENGTH_SIGMA / unit_pixels
    else:
        sigma = length_sigma(initial, parents, lengths * float(scale), LENGTH_SIGMA)
    groups = None
    if fitted_lengths is not None:
        unit = 1.0 if camera.is_pinhole else float(scale)  # pinhole positions are in length units
        groups = LengthGroups.held(lengths[parents >= 0], np.asarray(fitted_lengths)[parents >= 0], unit)
    problem = _Problem(base, direction, parents, lengths, free_scale, sigma, accel / unit_pixels, unit_pixels, groups)
    is_bone = parents >= 0
    if user_signs is not None:
        problem.keep_signs(np.where(is_bone[None, :], user_signs, 0), HARD_SIGN_SIGMA_PIXELS / unit_pixels,
                           SIGN_MARGIN_PIXELS / unit_pixels)
    if typed_depth is not None:
        problem.keep_typed(np.where(is_bone[None, :], typed_depth, np.nan))
    if direction_prior > 0 and (free_scale or camera.is_pinhole):  # a scale the user gave is not fitted
        problem.prior_count = direction_prior * frames * (problem.bones.size - problem.unknown.size)
    if direction_prior > 0 and not camera.is_pinhole:  # a fitted length leans out at no cost like the scale
        problem.group_prior_count = direction_prior * frames * problem.groups.held_bones
    extra = []
    if free_scale:
        extra.append(scale)
    extra.extend(problem.groups.start(np.linalg.norm(initial[:, problem.bones] - initial[:, problem.bone_parents], axis=-1)))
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
