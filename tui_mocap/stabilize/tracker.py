"""Following the background from frame to frame: its corners (outside the subject, above the
picture's own noise), where Lucas-Kanade finds them next, and the camera model fitted to them.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..tracking.lucas_kanade import to_gray
from .geometry import apply_homography, rotation_homography
from .tracking_settings import TrackingSettings
from .subject_mask import SubjectMask

# The strongest minimum eigenvalue (blockSize 3, 8-bit grey) that Gaussian noise of one grey
# level gives anywhere in a 640x360 picture (measured: 4-6e-5 per unit of noise variance at
# noise levels 1-3); it grows with the noise's variance.
NOISE_EIGENVALUE = 6e-5
KEYFRAMES_KEPT = 4  # the shot's reference and the latest anchors
STILL_DIFFERENCE = 2.0  # mean grey levels between two frames below which the picture did not change
MOVED_THRESHOLD = 25  # grey levels of change, once the camera's motion is out, that mean something moved (at full contrast)
MOVED_CONTRAST = 0.4  # ... or this share of the picture's contrast (standard deviation) when that is lower
MOVED_NOISE = 4.0  # ... but never within this many noise levels
MOVED_REACH = 8  # pixels round what moved where no corner is taken
GUIDE_RADIUS = 3.0  # pixels (working resolution) from the predicted motion that count as agreeing with it
REGISTRATION_SPREAD = 0.25  # of the picture's area, covered by the corners a registration agrees on


def noise_level(grey: np.ndarray) -> float:
    """The sensor noise of a grey picture, in grey levels (one standard deviation), from
    the median response to a Laplacian-difference kernel that cancels smooth shading
    (Immerkaer's estimate, with the median so edges and texture weigh little).

    >>> rng = np.random.default_rng(1)
    >>> round(noise_level(np.clip(100 + rng.normal(0, 2.0, (180, 320)), 0, 255).astype(np.uint8)), 1)
    2.0
    >>> noise_level(np.full((20, 20), 7, np.uint8))
    0.0
    """
    kernel = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], np.float32)
    response = cv2.filter2D(grey, cv2.CV_16S, kernel)[1:-1:2, 1:-1:2]  # every other pixel is plenty for a median
    if response.size == 0:
        return 0.0
    return float(np.median(np.abs(response))) / (0.6745 * 6.0)


def corner_strength_floor(grey: np.ndarray, settings: TrackingSettings) -> float:
    """The weakest corner response of ``grey`` that is texture rather than noise: a margin
    above what the picture's own noise gives, so a dim, low-contrast clip keeps its
    background corners while noise on a blank wall is refused.

    >>> rng = np.random.default_rng(2)
    >>> noisy = np.clip(128 + rng.normal(0, 1.5, (180, 320)), 0, 255).astype(np.uint8)
    >>> floor = corner_strength_floor(noisy, TrackingSettings())
    >>> bool(floor > cv2.cornerMinEigenVal(noisy, 3).max())
    True
    """
    return max(settings.min_corner_strength, settings.noise_corner_margin * NOISE_EIGENVALUE * noise_level(grey) ** 2)


@dataclass
class Fit:
    matrix: np.ndarray  # maps the tracked points into the anchor's
    inlier_mask: np.ndarray
    residual: float


def fit_model(current: np.ndarray, anchor: np.ndarray, settings: TrackingSettings, camera: np.ndarray | None,
         prior: np.ndarray | None = None) -> Fit | None:
    """The model mapping ``current`` points onto ``anchor`` points, or None if it fails.

    With a ``prior`` (the motion predicted from the previous frames) the fit is first
    sought among the points that agree with it: a static or smoothly moving background is
    then preferred to a subject that moves rigidly and has more corners than the background.
    """
    if len(current) < max(settings.min_inliers, 4):
        return None
    if prior is not None:
        near = np.linalg.norm(apply_homography(prior, current) - anchor, axis=1) <= GUIDE_RADIUS
        if near.sum() >= settings.min_inliers:
            fit = fit_among(current, anchor, near, settings, camera)
            if fit is not None:
                return fit
    return fit_among(current, anchor, np.ones(len(current), bool), settings, camera)


def fit_among(current: np.ndarray, anchor: np.ndarray, among: np.ndarray, settings: TrackingSettings,
               camera: np.ndarray | None) -> Fit | None:
    """RANSAC over the points ``among``; the result is judged on every point."""
    source, target = current[among], anchor[among]
    if settings.model == "similarity":
        matrix, inliers = cv2.estimateAffinePartial2D(source, target, method=cv2.RANSAC,
                                                      ransacReprojThreshold=settings.ransac_threshold, refineIters=10)
        if matrix is None:
            return None
        matrix = np.vstack([matrix, [0.0, 0.0, 1.0]])
    else:
        matrix, inliers = cv2.findHomography(source, target, cv2.RANSAC, settings.ransac_threshold)
        if matrix is None:
            return None
        if settings.model == "rotation":
            keep = inliers.ravel().astype(bool)
            matrix = rotation_homography(source[keep], target[keep], camera)
    errors = np.linalg.norm(apply_homography(matrix, current) - anchor, axis=1)
    # Judged on every point (the rotation model may not explain all of the homography's inliers).
    agreeing = errors <= 2 * settings.ransac_threshold
    if agreeing.sum() < settings.min_inliers or agreeing.mean() < settings.min_inlier_fraction:
        return None
    return Fit(matrix, agreeing, float(np.median(errors[agreeing])))


def working_grey(frame: np.ndarray, scale: float) -> np.ndarray:
    grey = to_gray(frame)
    if scale != 1.0:
        grey = cv2.resize(grey, (int(round(grey.shape[1] * scale)), int(round(grey.shape[0] * scale))),
                          interpolation=cv2.INTER_AREA)
    return grey


@dataclass
class Keyframe:
    grey: np.ndarray
    points: np.ndarray  # its corners outside the subject
    transform: np.ndarray  # its pixels -> the shot's reference (working resolution)




def holding_still_explains(previous: np.ndarray, grey: np.ndarray, step: np.ndarray) -> bool:
    """Whether ``grey`` looks more like ``previous`` as it is than like ``previous`` moved by
    ``step`` (``grey``'s pixels into ``previous``'s): compared at a quarter of the size."""
    small = (max(grey.shape[1] // 4, 1), max(grey.shape[0] // 4, 1))
    before, now = cv2.resize(previous, small, interpolation=cv2.INTER_AREA), cv2.resize(grey, small, interpolation=cv2.INTER_AREA)
    quarter = np.diag([0.25, 0.25, 1.0])
    moved = cv2.warpPerspective(before, quarter @ step @ np.linalg.inv(quarter), small, flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
    return float(cv2.absdiff(now, before).mean()) <= float(cv2.absdiff(now, moved).mean())


def moved_threshold(grey: np.ndarray) -> float:
    """Grey levels of change that mean something moved in ``grey``: ``MOVED_THRESHOLD`` at
    full contrast, less in a dim, flat picture, never as little as its noise.

    >>> round(moved_threshold(np.tile(np.arange(0, 256, 2, dtype=np.uint8), (8, 1))), 1)
    25.0
    >>> dim = np.tile(np.arange(100, 116, dtype=np.uint8), (16, 1))
    >>> round(moved_threshold(dim), 2)
    1.84
    """
    return max(MOVED_NOISE * noise_level(grey), min(float(MOVED_THRESHOLD), MOVED_CONTRAST * float(grey.std())))


def still_since(grey: np.ndarray, transform: np.ndarray, key: Keyframe) -> np.ndarray:
    """A uint8 mask, 255 where ``grey`` (whose pixels ``transform`` maps into the shot's
    reference) looks as it did in ``key`` once the camera's motion is taken out, 0 near
    what moved (grown by ``MOVED_REACH`` pixels)."""
    height, width = grey.shape
    key_to_here = np.linalg.inv(transform) @ key.transform
    seen = cv2.warpPerspective(key.grey, key_to_here, (width, height), dst=grey.copy(), borderMode=cv2.BORDER_TRANSPARENT)
    change = cv2.absdiff(cv2.blur(grey, (3, 3)), cv2.blur(seen, (3, 3)))
    moved = (change > moved_threshold(grey)).astype(np.uint8)
    moved = cv2.dilate(moved, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * MOVED_REACH + 1,) * 2))
    return np.where(moved > 0, 0, 255).astype(np.uint8)


class BackgroundTracker:
    """The loop's state: the anchor frame, its corners, and where they are now."""

    def __init__(self, settings: TrackingSettings, mask: SubjectMask, scale: float, camera: np.ndarray | None) -> None:
        self.settings = settings
        self.mask = mask
        self.scale = scale
        self.camera = camera
        self.criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 20, 0.03)
        self.window = (settings.window, settings.window)
        self.anchor_points = np.zeros((0, 2), np.float32)
        self.points = np.zeros((0, 2), np.float32)
        self.anchor_count = 0
        self._allowed_for: tuple[int, tuple[int, int]] | None = None
        self._allowed: np.ndarray | None = None

    def allowed(self, frame: int, shape: tuple[int, int]) -> np.ndarray | None:
        if self._allowed_for != (frame, shape):  # asked for several times per frame
            self._allowed_for = (frame, shape)
            self._allowed = self.mask.image(frame, (shape[1], shape[0]), self.scale)
        return self._allowed

    def corners(self, grey: np.ndarray, frame: int, transform: np.ndarray | None = None,
                since: Keyframe | None = None) -> np.ndarray:
        """Shi-Tomasi corners of ``grey`` outside the subject's mask and, given its transform
        and an earlier keyframe, outside what moved since then: a subject nobody marked."""
        s = self.settings
        allowed = self.allowed(frame, grey.shape)
        if transform is not None and since is not None:
            still = still_since(grey, transform, since)
            allowed = still if allowed is None else cv2.bitwise_and(allowed, still)
        found = cv2.goodFeaturesToTrack(grey, s.max_corners, s.corner_quality, s.min_corner_distance, mask=allowed, blockSize=3)
        if found is None:
            return np.zeros((0, 2), np.float32)
        found = found.reshape(-1, 2)
        strength = cv2.cornerMinEigenVal(grey, 3)
        xs, ys = np.round(found).astype(int).T
        return found[strength[ys, xs] >= corner_strength_floor(grey, s)].astype(np.float32)

    def anchor(self, corners: np.ndarray) -> int:
        self.anchor_points = corners
        self.points = self.anchor_points.copy()
        self.anchor_count = len(self.points)
        return self.anchor_count

    def register(self, keyframes: list[Keyframe], grey: np.ndarray, frame: int, estimate: np.ndarray) -> np.ndarray | None:
        """``grey``'s transform into the shot's reference, fitted directly to the oldest
        earlier anchor that still fits (the reference itself while it is in view), so
        drift does not add up link by link; None if none fits."""
        for key in keyframes:
            guess = np.linalg.inv(estimate) @ key.transform  # key's pixels -> this frame's
            if len(key.points) < self.settings.min_inliers:
                continue
            start = apply_homography(guess, key.points).astype(np.float32)
            moved, status, _ = cv2.calcOpticalFlowPyrLK(
                key.grey, grey, key.points.reshape(-1, 1, 2), start.reshape(-1, 1, 2), winSize=self.window,
                maxLevel=1, criteria=self.criteria, flags=cv2.OPTFLOW_USE_INITIAL_FLOW)
            moved, ok = self.usable(moved, status, frame, grey.shape)
            fit = fit_model(moved[ok], key.points[ok], self.settings, self.camera, np.linalg.inv(guess))
            if fit is None:
                continue
            # The agreeing corners must spread over a quarter of the picture: a keyframe that
            # overlaps only in a corner would tilt the fit.
            agreeing = moved[ok][fit.inlier_mask]
            height, width = grey.shape
            spread = np.prod(agreeing.max(axis=0) - agreeing.min(axis=0)) / (width * height)
            if spread >= REGISTRATION_SPREAD and len(agreeing) >= max(self.settings.refresh_fraction * len(key.points), self.settings.min_inliers):
                return key.transform @ fit.matrix
        return None

    def track(self, previous: np.ndarray, grey: np.ndarray, frame: int, points: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Where ``points`` of ``previous`` are in ``grey``, and which of them are usable."""
        if len(points) == 0:
            return points, np.zeros(0, bool)
        moved, status, _ = cv2.calcOpticalFlowPyrLK(previous, grey, points.reshape(-1, 1, 2), None, winSize=self.window,
                                                    maxLevel=self.settings.levels, criteria=self.criteria)
        return self.usable(moved, status, frame, grey.shape)

    def usable(self, moved: np.ndarray, status: np.ndarray, frame: int, shape: tuple[int, int]
               ) -> tuple[np.ndarray, np.ndarray]:
        """Optical flow's points as (n, 2), and which were found, inside the picture and
        off the subject's mask."""
        moved = moved.reshape(-1, 2)
        height, width = shape
        ok = status.ravel().astype(bool) & (moved[:, 0] >= 0) & (moved[:, 1] >= 0) & (moved[:, 0] < width - 1) & (moved[:, 1] < height - 1)
        allowed = self.allowed(frame, shape)
        if allowed is not None and ok.any():
            xs, ys = moved[ok].astype(int).T
            ok[np.flatnonzero(ok)] = allowed[ys, xs] > 0
        return moved, ok


ECC_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 50, 1e-4)


def picture_step(previous: np.ndarray, current: np.ndarray, guesses: list[np.ndarray], factor: float
                 ) -> tuple[np.ndarray, float]:
    """The camera's step (``current``'s pixels -> ``previous``'s, a similarity) read from
    the whole picture, not from corners: the enhanced-correlation (ECC) registration of two
    small copies (``factor`` times the working size, see
    :func:`tui_mocap.tracking.cuts.likeness_picture`), started from each of ``guesses``
    (steps at the working size); returns the best step and its correlation (0 when none
    converges). ECC maximises the normalised correlation, so a dim, flat, noisy picture whose
    corners are too weak to follow is still registered by its shading.

    >>> rng = np.random.default_rng(0)
    >>> scene = cv2.GaussianBlur(rng.normal(0, 1, (120, 220)).astype(np.float32), (0, 0), 4)
    >>> scene = 60 + 3 * scene / scene.std() + rng.normal(0, 0.5, scene.shape).astype(np.float32)
    >>> step, likeness = picture_step(scene[10:100, 10:170], scene[10:100, 13:173], [np.eye(3)], 0.5)
    >>> step[:2, 2].round(1).tolist(), likeness > 0.9
    ([6.0, 0.0], True)
    """
    scaling = np.diag([factor, factor, 1.0])
    best, best_likeness = np.eye(3), 0.0
    for guess in guesses:
        warp = (scaling @ guess @ np.linalg.inv(scaling))[:2].astype(np.float32)
        try:
            likeness, warp = cv2.findTransformECC(current, previous, warp, cv2.MOTION_EUCLIDEAN, ECC_CRITERIA, None, 3)
        except cv2.error:
            continue  # did not converge from this guess
        if likeness > best_likeness:
            best_likeness = float(likeness)
            best = np.linalg.inv(scaling) @ np.vstack([warp.astype(np.float64), [0.0, 0.0, 1.0]]) @ scaling
    return best, best_likeness
