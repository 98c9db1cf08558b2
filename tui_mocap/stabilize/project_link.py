"""The one place stabilisation meets the project folder: the user's setting and the cache.

::

    NAME.mocap/
        project.json                "reconstruction": {"stabilize": true | false | null (automatic),
                                                   "stabilize_exclude": [[x, y, w, h], ...]}
        cache/camera_motion.npz     the camera motion over the grabbed range, with its key

Both go through the project document (:mod:`tui_mocap.project`): the setting is its
:class:`~tui_mocap.stabilize.settings.StabilizeSettings`, the cache one of its
derived-data files, which reads as absent once frames are grabbed or removed.

Automatic (the default) means on for a video source whose background can be followed, and
off, with the reason given, for an image folder (its pictures need not be one continuous
shot) or a background that cannot be followed. Besides the frames, the cache's key holds
the source's identity (path, size, frame count), the model and the mask, so another source
or another model computes it again.

The model follows the reconstruction's camera (the project's, or the one a command line
gives over it): with a pinhole camera of known field of view a camera that only turns
moves every image point by ``K R K^-1`` whatever its depth, so the rotation model removes
a pure rotation exactly; otherwise a similarity.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace

import numpy as np

from ..project import Project, read_cached as read_project_cache, write_cached as write_project_cache
from .camera_motion import CameraMotion, CameraMotionError, Progress, TrackingSettings
from .tracking_settings import ESTIMATOR_VERSION
from .subject_mask import SubjectMask

CACHE_NAME = "camera_motion"
CACHE_FILE = f"cache/{CACHE_NAME}.npz"


def stabilize_choice(project: Project) -> bool | None:
    """The user's setting: True, False, or None for automatic."""
    return project.stabilization.stabilize


def set_stabilize_choice(project: Project, value: bool | None) -> None:
    """Record the setting in the document (the caller saves it); None returns to automatic."""
    project.stabilization = replace(project.stabilization, stabilize=value)


def camera_tracking_settings(camera: str, fov_degrees: float | None) -> TrackingSettings:
    """How the camera is followed for a reconstruction camera: the rotation model
    (``K R K^-1``) with a pinhole camera of known field of view, a similarity otherwise.

    >>> camera_tracking_settings("pinhole", 50.0).model, camera_tracking_settings("pinhole", 50.0).fov_degrees
    ('rotation', 50.0)
    >>> camera_tracking_settings("orthographic", None).model
    'similarity'
    """
    if camera == "pinhole" and fov_degrees is not None:
        return TrackingSettings(model="rotation", fov_degrees=fov_degrees)
    return TrackingSettings()


def project_tracking_settings(project: Project) -> TrackingSettings:
    """How the camera is followed for the project's own reconstruction camera."""
    return camera_tracking_settings(project.settings.camera, project.settings.fov_degrees)


def cache_key(project: Project, settings: TrackingSettings, masked: bool) -> str:
    """What the cached camera motion was computed from."""
    source = project.source
    identity = {"indices": project.indices, "source": [str(source.path), source.kind, source.width, source.height,
                                                        source.frame_count], "model": settings.model,
                "fov": settings.fov_degrees, "masked": masked, "excluded": excluded_rectangles(project),
                "estimator": ESTIMATOR_VERSION}
    return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()


def read_cached(project: Project, key: str) -> CameraMotion | None:
    data = read_project_cache(project, CACHE_NAME)
    try:
        if data is None or str(data["key"]) != key:
            return None
        return CameraMotion(int(data["start"]), data["transforms"], data["inliers"], data["residual"], data["status"],
                            data["segment"], str(data["model"]), tuple(int(v) for v in data["size"]),
                            [str(n) for n in data["notes"]])
    except (KeyError, ValueError, TypeError):
        return None  # from an older version or damaged: compute again


def write_cached(project: Project, key: str, motion: CameraMotion) -> None:
    if project.read_only:
        return  # a read-only session computes, and keeps the result in memory only
    write_project_cache(project, CACHE_NAME, {
        "key": np.array(key), "start": np.array(motion.start), "transforms": motion.transforms,
        "inliers": motion.inliers, "residual": motion.residual, "status": motion.status, "segment": motion.segment,
        "model": np.array(motion.model), "size": np.array(motion.size), "notes": np.array(motion.notes, dtype=str)})


def project_subject(project: Project) -> SubjectMask | None:
    """The subject's mask from the project's mark-up (the points of the grabbed frames), if any."""
    markup = project.markup_view()
    if markup is None:
        return _subject(project, np.full((len(project.frames), 0, 2), np.nan))
    return _subject(project, markup.present_points)


def project_camera_motion(project: Project, subject: SubjectMask | None = None, settings: TrackingSettings | None = None,
                          progress: Progress | None = None) -> CameraMotion:
    """The camera motion over the project's grabbed range, from the cache when it is current.
    Raises :class:`CameraMotionError` (or the source's own error) when it cannot be computed."""
    from ..video.source import SourceError, open_source
    from .source_motion import source_camera_motion

    settings = settings or project_tracking_settings(project)
    if not project.frames:
        raise CameraMotionError("no frames grabbed yet")
    if project.source.kind != "video":
        raise CameraMotionError("the source is a folder of images, which need not be one continuous shot")
    subject = subject or SubjectMask()
    key = cache_key(project, settings, not subject.empty)
    cached = read_cached(project, key)
    if cached is not None:
        return cached
    indices = project.indices
    try:
        source = open_source(project.source.path)
    except SourceError as error:
        raise CameraMotionError(f"cannot open the source video ({error.message}): {error.path}") from None
    with source:
        motion = source_camera_motion(source, indices[0], indices[-1] + 1, subject, settings, progress)
    write_cached(project, key, motion)
    return motion


def excluded_rectangles(project: Project) -> tuple[tuple[float, float, float, float], ...]:
    """Rectangles ``(x, y, width, height)`` (source pixels) the user painted out of the
    background, kept in the project's stabilisation settings."""
    return project.stabilization.exclude


def _subject(project: Project, points: np.ndarray) -> SubjectMask | None:
    from .subject_mask import subject_mask_from_points

    rectangles = excluded_rectangles(project)
    if np.isfinite(points).any():
        return subject_mask_from_points(np.array(project.indices), points, rectangles=rectangles)
    return SubjectMask(rectangles=rectangles) if rectangles else None


def camera_motion_pending(project: Project, points: np.ndarray, settings: TrackingSettings | None = None,
                          choice: bool | None = None) -> bool:
    """Whether :func:`stabilized_points` would have to compute the camera motion (not cached)."""
    choice = stabilize_choice(project) if choice is None else choice
    if choice is False or project.source.kind != "video" or not project.frames:
        return False
    subject = _subject(project, points) or SubjectMask()
    return read_cached(project, cache_key(project, settings or project_tracking_settings(project), not subject.empty)) is None


@dataclass
class Stabilized:
    points: np.ndarray  # (frames, joints, 2) in the first grabbed frame's image (or as given when off)
    applied: bool
    notes: list[str] = field(default_factory=list)
    pending: bool = False  # not applied only because the camera motion is not computed yet
    transforms: np.ndarray | None = None  # (frames, 3, 3) filmed to steadied image, when applied


def stabilized_points(project: Project, points: np.ndarray, choice: bool | None = None,
                      settings: TrackingSettings | None = None, progress: Progress | None = None) -> Stabilized:
    """The mark-up's points ``(frames, joints, 2)``, one row per grabbed frame, with the
    camera's motion taken out when the setting (``choice``, else the project's) says so.

    Automatic falls back to the points as filmed and says why; an explicit on raises
    :class:`CameraMotionError` instead.
    """
    from .apply import stabilize_points, transforms_for_frames

    choice = stabilize_choice(project) if choice is None else choice
    if choice is False:
        return Stabilized(points, False)
    try:
        subject = _subject(project, points)
        motion = project_camera_motion(project, subject, settings, progress)
        transforms = transforms_for_frames(motion, project.indices)
    except CameraMotionError as error:
        if choice:
            raise
        return Stabilized(points, False, [f"camera motion not taken out: {error.message}"])
    notes = [f"camera motion taken out over frames {motion.start + 1}-{motion.stop} ({motion.model})"] + motion.notes
    return Stabilized(stabilize_points(points, transforms), True, notes, transforms=transforms)


def cached_stabilized_points(project: Project, points: np.ndarray, choice: bool | None = None,
                             settings: TrackingSettings | None = None) -> Stabilized:
    """:func:`stabilized_points` as far as it goes without following the camera through the
    source: from the cache, or the points as filmed (``pending`` when the camera motion is
    simply not computed yet). Never reads a video, so a screen may call it for a preview."""
    choice = stabilize_choice(project) if choice is None else choice
    if choice is False:
        return Stabilized(points, False, ["camera motion not taken out: the setting is off"])
    if camera_motion_pending(project, points, settings, choice):
        return Stabilized(points, False, ["camera motion not taken out: not computed yet"], pending=True)
    try:
        return stabilized_points(project, points, choice=choice, settings=settings)
    except CameraMotionError as error:
        return Stabilized(points, False, [f"camera motion not taken out: {error.message}"])
