"""The camera's own motion, read from the background of a clip.

For every source frame ``f`` of a range, a 3x3 matrix ``transforms[f]`` maps pixel
coordinates of frame ``f`` into the first frame's image, the world's reference:
``(u0, v0, 1) ~ transforms[f] @ (u, v, 1)``.

How: Shi-Tomasi corners outside the subject (above the picture's own noise), tracked frame
to frame by pyramidal Lucas-Kanade through every frame of the range (not only the grabbed
ones). Two estimates are made of each frame: a RANSAC fit of the chosen model between the
anchor frame's corners and where they are now, which does not drift (a chain link is added
only when the anchor is replaced, when too few of its corners survive), and the step from
the previous frame fitted to the same corners, which does not jitter. The frame's
transform is the previous one moved by that step, pulled a little towards the anchor's fit
(``reference_pull``): a neighbour chain's smoothness with the anchor's hold on frame 0.

A step that cannot be fitted to the anchor nor to fresh corners of the previous frame nor
registered to earlier anchors is followed by the whole picture's step (an ECC registration
of small copies) when the picture is recognisably the previous one moved as a camera moves
(status weak); only a picture unlike the previous one is a cut in the footage: the frame
starts a new shot (``status`` CUT, a new ``segment``), with its own reference, and is
reported, never chained across. Failures on many frames mean the background itself moves
(water, crowds) and raise :class:`MovingBackgroundError`; too few corners anywhere raise
:class:`FeaturelessBackgroundError`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np

from ..tracking.cuts import likeness_picture, shift_likeness
from .geometry import apply_homography, blend, fit_step, intrinsics, rotation_homography
from .tracking_settings import MODELS, WORKING_WIDTH, TrackingSettings
from .subject_mask import SubjectMask
from .tracker import (KEYFRAMES_KEPT, STILL_DIFFERENCE, BackgroundTracker, Keyframe, fit_model, holding_still_explains,
                      picture_step, working_grey)

__all__ = ["CUT", "MODELS", "REFERENCE", "STATUS_NAMES", "TRACKED", "WEAK", "WORKING_WIDTH", "CameraMotion",
           "CameraMotionError", "FeaturelessBackgroundError", "MovingBackgroundError", "TrackingSettings",
           "apply_homography", "estimate_camera_motion", "intrinsics", "rotation_homography"]

# Status of each frame.
REFERENCE, TRACKED, WEAK, CUT = 0, 1, 2, 3
STATUS_NAMES = ("reference", "ok", "weak", "cut")

Progress = Callable[[int, int, str], None]

# A frame whose corners are all lost is followed by the whole picture's step (ECC) when the
# registered pictures correlate at least this well (one dim, noisy shot: 0.9 or more from
# frame to frame; another shot near 0; a background moving on its own as water does is
# alike too, but its corners disagree, which counts as a failure) ...
PICTURE_LIKENESS = 0.6
# ... and the step is one a hand-held camera makes: within this many pixels (working
# resolution) of its predicted step.
STEP_JOLT = 24.0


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


class _Chain:
    """Per-frame results and the state carried from frame to frame (working resolution).

    Two tracks are kept: ``anchored`` (fitted to the anchor, the transform the next fits and
    anchors build on) and the output ``transforms``, the previous output moved by each
    neighbour step and pulled towards the anchored estimate."""

    def __init__(self, tracker: BackgroundTracker, settings: TrackingSettings, frame_count: int, start: int,
                 size: tuple[int, int]) -> None:
        self.tracker, self.settings, self.start, self.size = tracker, settings, start, size
        self.transforms = np.tile(np.eye(3), (frame_count, 1, 1))  # working resolution until the end
        self.inliers = np.zeros(frame_count, np.int64)
        self.residual = np.zeros(frame_count)
        self.status = np.full(frame_count, TRACKED, np.int8)
        self.segment = np.zeros(frame_count, np.int64)
        self.by_picture: list[int] = []  # frames followed by the whole picture's step alone
        self.notes: list[str] = []
        self.anchor_transform = np.eye(3)  # the anchor frame's pixels -> the shot's reference
        self.previous_transform = np.eye(3)  # the last frame's anchored estimate, and the one before: the camera's last step
        self.earlier_transform = np.eye(3)
        self.previous_output = np.eye(3)
        self.keyframes: list[Keyframe] = []
        self.shot = 0
        self.failures: list[int] = []  # frames whose background corners could not be fitted at all
        self.starved: list[int] = []  # frames where too few corners were found to anchor on

    def first(self, grey: np.ndarray) -> None:
        found = self.tracker.anchor(self.tracker.corners(grey, self.start))
        if found < self.settings.min_corners:
            raise _featureless(found, self.start, self.settings)
        self.status[0] = REFERENCE
        self.inliers[0] = found
        self.keyframes = [Keyframe(grey, self.tracker.anchor_points.copy(), np.eye(3))]

    def step(self, offset: int, previous: np.ndarray, grey: np.ndarray, scale: float) -> None:
        """Frame ``offset``: fitted to the anchor, else by the fallbacks; re-anchored if need be."""
        tracker, settings = self.tracker, self.settings
        frame = self.start + offset
        before = tracker.points
        moved, ok = tracker.track(previous, grey, frame, before)
        # The camera is predicted to repeat its last step.
        predicted = self.previous_transform @ np.linalg.inv(self.earlier_transform) @ self.previous_transform
        fit = fit_model(moved[ok], tracker.anchor_points[ok], settings, tracker.camera,
                        np.linalg.inv(self.anchor_transform) @ predicted)
        step: np.ndarray | None = None  # this frame's pixels -> the previous frame's
        if fit is not None:
            current = self.anchor_transform @ fit.matrix
            kept = np.flatnonzero(ok)[fit.inlier_mask]
            step = fit_step(settings.model, moved[kept], before[kept], tracker.camera)
            tracker.points, tracker.anchor_points = moved[kept], tracker.anchor_points[kept]
            self.inliers[offset], self.residual[offset] = len(kept), fit.residual / scale
            self.status[offset] = TRACKED if len(kept) >= 2 * settings.min_inliers else WEAK
            if self.status[offset] == WEAK and holding_still_explains(previous, grey, np.linalg.inv(self.previous_transform) @ current):
                current, step = self.previous_transform, np.eye(3)  # a fit on few corners that explains the picture worse than no motion
        else:
            current, step = self._recover(offset, previous, grey, predicted, scale)
        if len(tracker.points) < max(settings.refresh_fraction * tracker.anchor_count, settings.min_inliers + 2):
            current = self._reanchor(grey, frame, current)
        self.segment[offset] = self.shot
        self.transforms[offset] = self._output(offset, current, step)
        self.earlier_transform = current if self.status[offset] == CUT else self.previous_transform
        self.previous_transform = current

    def _output(self, offset: int, anchored: np.ndarray, step: np.ndarray | None) -> np.ndarray:
        """The frame's transform: the previous one moved by the neighbour ``step`` (the
        anchored estimates' own step when there is none), pulled towards ``anchored``."""
        if self.status[offset] == CUT:
            output = np.eye(3)
        else:
            if step is None:
                step = np.linalg.inv(self.previous_transform) @ anchored
            chained = self.previous_output @ step
            output = blend(self.settings.model, chained, anchored, self.settings.reference_pull, self.size,
                           self.tracker.camera)
        self.previous_output = output
        return output

    def _recover(self, offset: int, previous: np.ndarray, grey: np.ndarray, predicted: np.ndarray, scale: float
                 ) -> tuple[np.ndarray, np.ndarray | None]:
        """The anchor's corners are lost: the one step from fresh corners of the previous
        frame, else a registration to the shot's first frame or a recent anchor, else the
        whole picture's step if it is the previous picture moved as a camera moves, else
        holding still if the picture did not change, else a cut. Returns the anchored
        estimate and the step from the previous frame (None: not measured on its own)."""
        tracker, settings = self.tracker, self.settings
        frame = self.start + offset
        newest = self.keyframes[-1] if self.keyframes else None
        fresh = tracker.corners(previous, frame - 1, self.previous_transform, newest)
        moved, ok = tracker.track(previous, grey, frame, fresh)
        expected_step = np.linalg.inv(self.previous_transform) @ predicted
        fitted = fit_model(moved[ok], fresh[ok], settings, tracker.camera, expected_step)
        self.status[offset] = WEAK
        where_they_were = tracker.points
        tracker.points = np.zeros((0, 2), np.float32)  # re-anchored by the caller
        if fitted is not None:
            self.inliers[offset], self.residual[offset] = int(fitted.inlier_mask.sum()), fitted.residual / scale
            return self.previous_transform @ fitted.matrix, fitted.matrix
        if self.keyframes and (registered := tracker.register(self.keyframes, grey, frame, predicted)) is not None:
            return registered, None  # the shot's first frame or a recent anchor still fits: no cut
        whole, likeness = self._picture_step(previous, grey, frame, expected_step)
        if likeness >= PICTURE_LIKENESS and _within_jolt(whole, expected_step):
            self.by_picture.append(frame)
            if len(fresh) >= settings.min_corners or len(tracker.corners(previous, frame - 1)) >= settings.min_corners:
                self.failures.append(frame)  # corners enough, but they do not move together: the background may move
            return self.previous_transform @ whole, whole
        if float(cv2.absdiff(previous, grey).mean()) < STILL_DIFFERENCE:
            # Nothing to follow, but the picture did not change either (noise on a blank
            # wall): the camera held still, and the anchor's corners are where they were.
            tracker.points = where_they_were
            return self.previous_transform, np.eye(3)
        self.failures.append(frame)
        self.shot += 1
        self.status[offset] = CUT
        self.notes.append(_cut_note(previous, grey, frame, likeness, whole, expected_step))
        self.keyframes = []
        return np.eye(3), None

    def _picture_step(self, previous: np.ndarray, grey: np.ndarray, frame: int, expected_step: np.ndarray
                      ) -> tuple[np.ndarray, float]:
        """``grey``'s step to ``previous`` read from the whole picture outside the subject
        (from the predicted step, and from the pictures' phase correlation), and how alike
        the two are once it is taken out."""
        before = likeness_picture(previous, self.tracker.allowed(frame - 1, previous.shape))
        after = likeness_picture(grey, self.tracker.allowed(frame, grey.shape))
        factor = after.shape[1] / self.size[0]
        shift = shift_likeness(before, after, factor).shift
        return picture_step(before, after, [expected_step, _shift_step(shift)], factor)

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
            key = Keyframe(grey, fresh.copy(), current)
            self.keyframes = [key] if not self.keyframes else self.keyframes[:1] + self.keyframes[1:][-(KEYFRAMES_KEPT - 2):] + [key]
        elif len(tracker.points) < settings.min_inliers:
            # Too few corners here (the subject over them, or a blank stretch): follow what
            # there is; the next frames are followed by the whole picture's step, hold still, or
            # count as failures.
            if len(tracker.corners(grey, frame)) < settings.min_corners:
                self.starved.append(frame)  # too few even where things moved: the picture itself is bare
            tracker.anchor(fresh)
            self.anchor_transform = current
        # else keep to the old anchor's corners that are left
        return current

    def finish_notes(self) -> None:
        """Say which frames were followed by the whole picture's step alone."""
        if self.by_picture:
            self.notes.append(f"{len(self.by_picture)} frames ({_frame_runs(self.by_picture)}) could not be followed by "
                              "background corners and were followed by the whole picture's step only (status weak)")

    def refuse_if_unfollowable(self, frame_count: int) -> None:
        settings, failures, starved = self.settings, len(self.failures), self.starved
        if failures <= max(3, settings.max_cut_fraction * frame_count):
            return
        first = self.failures[0]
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
    working_size = (int(round(width * scale)), int(round(height * scale)))
    chain = _Chain(BackgroundTracker(settings, subject or SubjectMask(), scale, camera), settings, frame_count, start,
                   working_size)
    previous: np.ndarray | None = None
    seen = 0
    for offset, frame in enumerate(frames):
        if offset >= frame_count:
            break
        seen += 1
        grey = working_grey(frame, scale)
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
    chain.finish_notes()
    transforms = np.linalg.inv(scaling) @ chain.transforms @ scaling
    return CameraMotion(start, transforms, chain.inliers, chain.residual, chain.status, chain.segment, settings.model,
                        (width, height), chain.notes)


def _featureless(found: int, frame: int, settings: TrackingSettings) -> FeaturelessBackgroundError:
    return FeaturelessBackgroundError(
        f"the background has too few features to follow the camera: {found} trackable corners outside the subject "
        f"at frame {frame + 1} (at least {settings.min_corners} needed); a plain wall, sky or a blurred background; "
        "turn stabilisation off, or film against something with texture", frame)


def _shift_step(shift: tuple[float, float]) -> np.ndarray:
    """The step (this frame's pixels -> the previous frame's) of the picture's content
    moving by ``shift``.

    >>> _shift_step((3.0, -1.0))[:2, 2].tolist()
    [-3.0, 1.0]
    """
    step = np.eye(3)
    step[:2, 2] = -np.asarray(shift)
    return step


def _within_jolt(step: np.ndarray, expected: np.ndarray) -> bool:
    """Whether ``step`` moves the picture's top-left corner within ``STEP_JOLT`` pixels of where
    the ``expected`` step moves it: a hand-held camera's step changes that little.

    >>> shift = lambda x: np.array([[1.0, 0, x], [0, 1, 0], [0, 0, 1]])
    >>> _within_jolt(shift(10.0), shift(4.0)), _within_jolt(shift(70.0), shift(0.0))
    (True, False)
    """
    centre = np.array([[0.0, 0.0]])
    return float(np.linalg.norm(apply_homography(step, centre) - apply_homography(expected, centre))) <= STEP_JOLT


def _frame_runs(frames: list[int]) -> str:
    """Source indices as the screens show them (plus one), runs joined.

    >>> _frame_runs([4, 5, 6, 9, 11, 12])
    '5-7, 10, 12-13'
    """
    runs: list[list[int]] = []
    for frame in frames:
        if runs and frame == runs[-1][1] + 1:
            runs[-1][1] = frame
        else:
            runs.append([frame, frame])
    return ", ".join(f"{a + 1}" if a == b else f"{a + 1}-{b + 1}" for a, b in runs)


def _cut_note(previous: np.ndarray, grey: np.ndarray, frame: int, likeness: float, step: np.ndarray,
              expected_step: np.ndarray) -> str:
    """Why a frame starts a new shot, with the picture's change as evidence."""
    before = cv2.calcHist([previous], [0], None, [32], [0, 256])
    after = cv2.calcHist([grey], [0], None, [32], [0, 256])
    histogram = cv2.compareHist(before, after, cv2.HISTCMP_CORREL)
    if likeness < PICTURE_LIKENESS:
        how = "the picture changes"
    else:
        jump = np.linalg.norm(step[:2, 2] - expected_step[:2, 2])
        how = f"the picture jumps by {jump:.0f} px at once, further than a camera's step changes"
    return (f"cut in the footage before frame {frame + 1}: {how} (correlation with the previous picture "
            f"{likeness:.2f} at best, brightness histogram correlation {histogram:.2f})")
