"""The camera's own motion, read from the background of a clip.

For every source frame ``f`` of a range, a 3x3 matrix ``transforms[f]`` maps pixel
coordinates of frame ``f`` into the first frame's image, the world's reference:
``(u0, v0, 1) ~ transforms[f] @ (u, v, 1)``.

How: Shi-Tomasi corners outside the subject, tracked frame to frame by pyramidal
Lucas-Kanade through every frame of the range (not only the grabbed ones), and a RANSAC fit
of the chosen model between the anchor frame's corners and where they are now. Fitting to
the anchor rather than to the previous frame keeps drift from accumulating each frame: a
chain link is added only when the anchor is replaced, which happens when too few of its
corners survive (the subject covers them, they leave the picture, or blur loses them).

A step that cannot be fitted even to fresh corners of the previous frame is a cut in the
footage: the frame starts a new shot (``status`` CUT, a new ``segment``), with its own
reference, and is reported, never chained across. Failures on many frames mean the
background itself moves (water, crowds) and raise :class:`MovingBackgroundError`; too few
corners anywhere raise :class:`FeaturelessBackgroundError`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np

from ..tracking.lucas_kanade import to_gray
from .subject_mask import SubjectMask

MODELS = ("similarity", "homography", "rotation")
WORKING_WIDTH = 640  # wider frames are tracked at this width: as exact for a camera's motion, and faster

# Status of each frame.
REFERENCE, TRACKED, WEAK, CUT = 0, 1, 2, 3
STATUS_NAMES = ("reference", "ok", "weak", "cut")

Progress = Callable[[int, int, str], None]


class CameraMotionError(ValueError):
    """The camera's motion cannot be read from this footage; the message says why and what to do."""

    def __init__(self, message: str, frame: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.frame = frame


class FeaturelessBackgroundError(CameraMotionError):
    """Too few trackable corners outside the subject."""


class MovingBackgroundError(CameraMotionError):
    """The background's points do not move together as one camera motion would move them."""


@dataclass(frozen=True)
class TrackingSettings:
    model: str = "similarity"
    max_corners: int = 200
    corner_quality: float = 0.01
    min_corner_distance: int = 8
    # Corners weaker than this (OpenCV's minimum eigenvalue, blockSize 3, 8-bit grey) are
    # sensor noise on a blank wall, not texture: they track nowhere.
    min_corner_strength: float = 0.0005
    min_corners: int = 12
    window: int = 21
    levels: int = 3
    ransac_threshold: float = 1.0  # pixels at the working resolution
    min_inliers: int = 10
    min_inlier_fraction: float = 0.25
    refresh_fraction: float = 0.5  # re-anchor when fewer of the anchor's corners survive than this
    max_cut_fraction: float = 0.1  # more failed steps than this (and more than 3): a moving background
    fov_degrees: float | None = None  # horizontal field of view, for the rotation model
    working_width: int = WORKING_WIDTH

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {', '.join(MODELS)}, not {self.model!r}")
        if self.model == "rotation" and not (self.fov_degrees and 0 < self.fov_degrees < 180):
            raise ValueError("the rotation model needs the lens's horizontal field of view (0-180 degrees)")


@dataclass
class CameraMotion:
    """Per-frame camera motion of source frames ``start .. start + len - 1``."""

    start: int
    transforms: np.ndarray  # (frames, 3, 3) frame f's pixels -> its shot's first frame's pixels
    inliers: np.ndarray  # (frames,) int: background points agreeing with the fit
    residual: np.ndarray  # (frames,) median distance of the inliers from the fit, source pixels
    status: np.ndarray  # (frames,) int8: REFERENCE, TRACKED, WEAK, CUT
    segment: np.ndarray  # (frames,) int: which shot (0 up to the first cut)
    model: str
    size: tuple[int, int]  # source (width, height)
    notes: list[str] = field(default_factory=list)

    @property
    def frame_count(self) -> int:
        return int(self.transforms.shape[0])

    @property
    def stop(self) -> int:
        return self.start + self.frame_count

    @property
    def cuts(self) -> list[int]:
        """Source indices of frames that start a new shot."""
        return [self.start + int(i) for i in np.flatnonzero(self.status == CUT)]


def intrinsics(width: int, height: int, fov_degrees: float) -> np.ndarray:
    """A pinhole camera matrix K for an image ``width`` x ``height`` whose horizontal field
    of view is ``fov_degrees``, principal point at the centre.

    >>> intrinsics(200, 100, 90.0).round(3).tolist()
    [[100.0, 0.0, 100.0], [0.0, 100.0, 50.0], [0.0, 0.0, 1.0]]
    """
    focal = (width / 2) / np.tan(np.radians(fov_degrees) / 2)
    return np.array([[focal, 0.0, width / 2], [0.0, focal, height / 2], [0.0, 0.0, 1.0]])


def rotation_homography(source: np.ndarray, target: np.ndarray, camera: np.ndarray) -> np.ndarray:
    """The homography ``K R K^-1`` of a camera that only turned, fitted to points
    ``source (n, 2)`` and ``target (n, 2)`` (already free of outliers) by Kabsch on the rays.

    >>> K = intrinsics(640, 360, 60.0)
    >>> c, s = np.cos(0.05), np.sin(0.05)
    >>> R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    >>> pts = np.array([[100.0, 50.0], [500.0, 80.0], [320.0, 300.0], [40.0, 200.0]])
    >>> moved = apply_homography(K @ R @ np.linalg.inv(K), pts)
    >>> bool(np.allclose(rotation_homography(pts, moved, K), K @ R @ np.linalg.inv(K), atol=1e-9))
    True
    """
    inverse = np.linalg.inv(camera)

    def rays(points: np.ndarray) -> np.ndarray:
        homogeneous = np.column_stack([points, np.ones(len(points))]) @ inverse.T
        return homogeneous / np.linalg.norm(homogeneous, axis=1, keepdims=True)

    a, b = rays(np.asarray(source, np.float64)), rays(np.asarray(target, np.float64))
    u, _, vt = np.linalg.svd(b.T @ a)
    d = np.sign(np.linalg.det(u @ vt))
    rotation = u @ np.diag([1.0, 1.0, d]) @ vt
    return camera @ rotation @ inverse


def apply_homography(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points ``(..., 2)`` mapped by one 3x3 matrix.

    >>> apply_homography(np.array([[2.0, 0, 1], [0, 2, 0], [0, 0, 1]]), np.array([[1.0, 1.0]])).tolist()
    [[3.0, 2.0]]
    """
    points = np.asarray(points, np.float64)
    mapped = points @ matrix[:2, :2].T + matrix[:2, 2]
    w = points @ matrix[2, :2] + matrix[2, 2]
    return mapped / w[..., None]


@dataclass
class _Fit:
    matrix: np.ndarray  # maps the tracked points into the anchor's
    inlier_mask: np.ndarray
    residual: float


def _fit(current: np.ndarray, anchor: np.ndarray, settings: TrackingSettings, camera: np.ndarray | None,
         prior: np.ndarray | None = None) -> _Fit | None:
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
            fit = _fit_among(current, anchor, near, settings, camera)
            if fit is not None:
                return fit
    return _fit_among(current, anchor, np.ones(len(current), bool), settings, camera)


def _fit_among(current: np.ndarray, anchor: np.ndarray, among: np.ndarray, settings: TrackingSettings,
               camera: np.ndarray | None) -> _Fit | None:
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
    return _Fit(matrix, agreeing, float(np.median(errors[agreeing])))


def _grey(frame: np.ndarray, scale: float) -> np.ndarray:
    grey = to_gray(frame)
    if scale != 1.0:
        grey = cv2.resize(grey, (int(round(grey.shape[1] * scale)), int(round(grey.shape[0] * scale))),
                          interpolation=cv2.INTER_AREA)
    return grey


@dataclass
class _Keyframe:
    grey: np.ndarray
    points: np.ndarray  # its corners outside the subject
    transform: np.ndarray  # its pixels -> the shot's reference (working resolution)


KEYFRAMES_KEPT = 4  # the shot's reference and the latest anchors
STILL_DIFFERENCE = 2.0  # mean grey levels between two frames below which the picture did not change
MOVED_THRESHOLD = 25  # grey levels of change, once the camera's motion is out, that mean something moved
MOVED_REACH = 8  # pixels round what moved where no corner is taken
GUIDE_RADIUS = 3.0  # pixels (working resolution) from the predicted motion that count as agreeing with it
REGISTRATION_SPREAD = 0.25  # of the picture's area, covered by the corners a registration agrees on


def holding_still_explains(previous: np.ndarray, grey: np.ndarray, step: np.ndarray) -> bool:
    """Whether ``grey`` looks more like ``previous`` as it is than like ``previous`` moved by
    ``step`` (``grey``'s pixels into ``previous``'s): compared at a quarter of the size."""
    small = (max(grey.shape[1] // 4, 1), max(grey.shape[0] // 4, 1))
    before, now = cv2.resize(previous, small, interpolation=cv2.INTER_AREA), cv2.resize(grey, small, interpolation=cv2.INTER_AREA)
    quarter = np.diag([0.25, 0.25, 1.0])
    moved = cv2.warpPerspective(before, quarter @ step @ np.linalg.inv(quarter), small, flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
    return float(cv2.absdiff(now, before).mean()) <= float(cv2.absdiff(now, moved).mean())


def still_since(grey: np.ndarray, transform: np.ndarray, key: _Keyframe) -> np.ndarray:
    """A uint8 mask, 255 where ``grey`` (whose pixels ``transform`` maps into the shot's
    reference) looks as it did in ``key`` once the camera's motion is taken out, 0 near
    what moved (grown by ``MOVED_REACH`` pixels)."""
    height, width = grey.shape
    key_to_here = np.linalg.inv(transform) @ key.transform
    seen = cv2.warpPerspective(key.grey, key_to_here, (width, height), dst=grey.copy(), borderMode=cv2.BORDER_TRANSPARENT)
    change = cv2.absdiff(cv2.blur(grey, (3, 3)), cv2.blur(seen, (3, 3)))
    moved = (change > MOVED_THRESHOLD).astype(np.uint8)
    moved = cv2.dilate(moved, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * MOVED_REACH + 1,) * 2))
    return np.where(moved > 0, 0, 255).astype(np.uint8)


class _Tracker:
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
                since: _Keyframe | None = None) -> np.ndarray:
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
        return found[strength[ys, xs] >= s.min_corner_strength].astype(np.float32)

    def anchor(self, corners: np.ndarray) -> int:
        self.anchor_points = corners
        self.points = self.anchor_points.copy()
        self.anchor_count = len(self.points)
        return self.anchor_count

    def register(self, keyframes: list[_Keyframe], grey: np.ndarray, frame: int, estimate: np.ndarray) -> np.ndarray | None:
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
            fit = _fit(moved[ok], key.points[ok], self.settings, self.camera, np.linalg.inv(guess))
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


class _Chain:
    """Per-frame results and the state carried from frame to frame (working resolution)."""

    def __init__(self, tracker: _Tracker, settings: TrackingSettings, frame_count: int, start: int) -> None:
        self.tracker, self.settings, self.start = tracker, settings, start
        self.transforms = np.tile(np.eye(3), (frame_count, 1, 1))  # working resolution until the end
        self.inliers = np.zeros(frame_count, np.int64)
        self.residual = np.zeros(frame_count)
        self.status = np.full(frame_count, TRACKED, np.int8)
        self.segment = np.zeros(frame_count, np.int64)
        self.notes: list[str] = []
        self.anchor_transform = np.eye(3)  # the anchor frame's pixels -> the shot's reference
        self.previous_transform = np.eye(3)  # the last frame's, and the one before: the camera's last step
        self.earlier_transform = np.eye(3)
        self.keyframes: list[_Keyframe] = []
        self.shot = 0
        self.failures = 0
        self.starved: list[int] = []  # frames where too few corners were found to anchor on

    def first(self, grey: np.ndarray) -> None:
        found = self.tracker.anchor(self.tracker.corners(grey, self.start))
        if found < self.settings.min_corners:
            raise _featureless(found, self.start, self.settings)
        self.status[0] = REFERENCE
        self.inliers[0] = found
        self.keyframes = [_Keyframe(grey, self.tracker.anchor_points.copy(), np.eye(3))]

    def step(self, offset: int, previous: np.ndarray, grey: np.ndarray, scale: float) -> None:
        """Frame ``offset``: fitted to the anchor, else by the fallbacks; re-anchored if need be."""
        tracker, settings = self.tracker, self.settings
        frame = self.start + offset
        moved, ok = tracker.track(previous, grey, frame, tracker.points)
        # The camera is predicted to repeat its last step.
        predicted = self.previous_transform @ np.linalg.inv(self.earlier_transform) @ self.previous_transform
        fit = _fit(moved[ok], tracker.anchor_points[ok], settings, tracker.camera, np.linalg.inv(self.anchor_transform) @ predicted)
        if fit is not None:
            current = self.anchor_transform @ fit.matrix
            kept = np.flatnonzero(ok)[fit.inlier_mask]
            tracker.points, tracker.anchor_points = moved[kept], tracker.anchor_points[kept]
            self.inliers[offset], self.residual[offset] = len(kept), fit.residual / scale
            self.status[offset] = TRACKED if len(kept) >= 2 * settings.min_inliers else WEAK
            if self.status[offset] == WEAK and holding_still_explains(previous, grey, np.linalg.inv(self.previous_transform) @ current):
                current = self.previous_transform  # a fit on few corners that explains the picture worse than no motion
        else:
            current = self._recover(offset, previous, grey, predicted, scale)
        if len(tracker.points) < max(settings.refresh_fraction * tracker.anchor_count, settings.min_inliers + 2):
            current = self._reanchor(grey, frame, current)
        self.segment[offset] = self.shot
        self.transforms[offset] = current
        self.earlier_transform = current if self.status[offset] == CUT else self.previous_transform
        self.previous_transform = current

    def _recover(self, offset: int, previous: np.ndarray, grey: np.ndarray, predicted: np.ndarray, scale: float) -> np.ndarray:
        """The anchor's corners are lost: the one step from fresh corners of the previous
        frame, else a registration to the shot's first frame or a recent anchor, else
        holding still if the picture did not change, else a cut."""
        tracker, settings = self.tracker, self.settings
        frame = self.start + offset
        newest = self.keyframes[-1] if self.keyframes else None
        fresh = tracker.corners(previous, frame - 1, self.previous_transform, newest)
        moved, ok = tracker.track(previous, grey, frame, fresh)
        step = _fit(moved[ok], fresh[ok], settings, tracker.camera, np.linalg.inv(self.previous_transform) @ predicted)
        self.status[offset] = WEAK
        lost = True
        if step is not None:
            current = self.previous_transform @ step.matrix
            self.inliers[offset], self.residual[offset] = int(step.inlier_mask.sum()), step.residual / scale
        elif self.keyframes and (registered := tracker.register(self.keyframes, grey, frame, predicted)) is not None:
            current = registered  # the shot's first frame or a recent anchor still fits: no cut
        elif float(cv2.absdiff(previous, grey).mean()) < STILL_DIFFERENCE:
            # Nothing to follow, but the picture did not change either: the camera held still,
            # and the anchor's corners are where they were.
            current, lost = self.previous_transform, False
        else:
            self.failures += 1
            self.shot += 1
            current = np.eye(3)
            self.status[offset] = CUT
            self.notes.append(_cut_note(previous, grey, frame))
            self.keyframes = []
        if lost:
            tracker.points = np.zeros((0, 2), np.float32)  # re-anchored by the caller
        return current

    def _reanchor(self, grey: np.ndarray, frame: int, current: np.ndarray) -> np.ndarray:
        """Make this frame the anchor, registered first against earlier keyframes so the
        chain gains no link where one of them still fits; returns the frame's transform."""
        tracker, settings = self.tracker, self.settings
        if self.keyframes:
            registered = tracker.register(self.keyframes, grey, frame, current)
            current = current if registered is None else registered
        fresh = tracker.corners(grey, frame, current, self.keyframes[-1] if self.keyframes else None)
        if len(fresh) >= settings.min_corners:
            tracker.anchor(fresh)
            self.anchor_transform = current
            key = _Keyframe(grey, fresh.copy(), current)
            self.keyframes = [key] if not self.keyframes else self.keyframes[:1] + self.keyframes[1:][-(KEYFRAMES_KEPT - 2):] + [key]
        elif len(tracker.points) < settings.min_inliers:
            # Too few corners here (the subject over them, or a blank stretch): follow what
            # there is; the next frames hold still, or count as failures.
            self.starved.append(frame)
            tracker.anchor(fresh)
            self.anchor_transform = current
        # else keep to the old anchor's corners that are left
        return current

    def refuse_if_unfollowable(self, frame_count: int) -> None:
        settings, failures, starved = self.settings, self.failures, self.starved
        if failures <= max(3, settings.max_cut_fraction * frame_count):
            return
        first = self.start + int(np.flatnonzero(self.status == CUT)[0])
        if 2 * len(starved) >= failures:
            raise FeaturelessBackgroundError(
                f"the background has too few features to follow the camera from frame {starved[0] + 1} on: fewer than "
                f"{settings.min_corners} trackable corners outside the subject on {len(starved)} frames, and tracking "
                f"failed on {failures} of {frame_count}; turn stabilisation off, or film against something with texture",
                starved[0])
        raise MovingBackgroundError(
            f"the background does not move as one camera motion would move it: tracking failed on {failures} of "
            f"{frame_count} frames (first at frame {first + 1}); "
            "a moving background (water, crowds, foliage), a subject filling the picture, or pictures from many "
            "cameras or shots; paint the moving parts out, or turn stabilisation off", first)


def estimate_camera_motion(frames: Iterable[np.ndarray], frame_count: int, size: tuple[int, int],
                           subject: SubjectMask | None = None, settings: TrackingSettings | None = None,
                           start: int = 0, progress: Progress | None = None) -> CameraMotion:
    """The camera motion of ``frame_count`` consecutive frames (BGR or grey, the source's
    ``size`` (width, height)); ``start`` is the first frame's source index, which the
    subject mask's frame numbers refer to.

    Raises :class:`FeaturelessBackgroundError` or :class:`MovingBackgroundError`.
    """
    settings = settings or TrackingSettings()
    width, height = size
    scale = min(1.0, settings.working_width / width)
    scaling = np.diag([scale, scale, 1.0])
    camera = scaling @ intrinsics(width, height, settings.fov_degrees) if settings.model == "rotation" else None
    chain = _Chain(_Tracker(settings, subject or SubjectMask(), scale, camera), settings, frame_count, start)
    previous: np.ndarray | None = None
    seen = 0
    for offset, frame in enumerate(frames):
        if offset >= frame_count:
            break
        seen += 1
        grey = _grey(frame, scale)
        if previous is None:
            chain.first(grey)
        else:
            chain.step(offset, previous, grey, scale)
        previous = grey
        if progress is not None:
            progress(offset + 1, frame_count, "frames")
    if seen < frame_count:
        raise CameraMotionError(f"the footage ended after {seen} of the {frame_count} frames asked for", start + seen)
    chain.refuse_if_unfollowable(frame_count)
    transforms = np.linalg.inv(scaling) @ chain.transforms @ scaling
    return CameraMotion(start, transforms, chain.inliers, chain.residual, chain.status, chain.segment, settings.model,
                        (width, height), chain.notes)


def _featureless(found: int, frame: int, settings: TrackingSettings) -> FeaturelessBackgroundError:
    return FeaturelessBackgroundError(
        f"the background has too few features to follow the camera: {found} trackable corners outside the subject "
        f"at frame {frame + 1} (at least {settings.min_corners} needed); a plain wall, sky or a blurred background; "
        "turn stabilisation off, or film against something with texture", frame)


def _cut_note(previous: np.ndarray, grey: np.ndarray, frame: int) -> str:
    """Why a frame starts a new shot, with the picture's change as evidence."""
    before = cv2.calcHist([previous], [0], None, [32], [0, 256])
    after = cv2.calcHist([grey], [0], None, [32], [0, 256])
    similarity = cv2.compareHist(before, after, cv2.HISTCMP_CORREL)
    how = "the picture changes" if similarity < 0.7 else "the background cannot be followed"
    return f"cut in the footage before frame {frame + 1}: {how} (brightness histogram correlation {similarity:.2f})"
