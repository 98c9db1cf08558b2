"""A project's mark-up to a BVH motion: the one sequence of stages the command line's
``convert PROJECT``, the mark-up's ``w`` and its 3D check all run.

::

    snapshot -> settings (the project's, overrides on top) -> the camera's motion taken out
             -> reconstruct (tracking suggestions left out) -> at the source's frame rate

:func:`take_snapshot` copies what a reconstruction reads of a project, so it may run on
another thread while the user goes on editing.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..annotation.markup import Markup, suggestion_share
from ..errors import MotionFileError
from ..motion import Motion
from ..project import Project
from ..project.reading import first_frame_size, project_frame_time
from ..reconstruction.from_points import Reconstruction, ReconstructionError
from ..reconstruction.report import reconstruction_report
from ..reconstruction.resample import Resampled, at_source_rate
from ..reconstruction.settings import ReconstructionSettings, SettingsError
from ..stabilize.camera_motion import CameraMotionError, Progress, TrackingSettings
from ..stabilize.project_link import (Stabilized, cached_stabilized_points, camera_motion_pending,
                                      camera_tracking_settings, stabilized_points)
from ..wording import suggestions_left_out
from .marked_clip import reconstruct_markup

# The stages a reconstruction of a project can fail at, for callers that add their own hint.
SETTINGS_STAGE, CAMERA_STAGE, RECONSTRUCTION_STAGE = "settings", "camera", "reconstruction"


class ProjectWorkflowError(ValueError):
    """A project that cannot be reconstructed as asked: ``stage`` says where, the message
    what to do; ``setting`` names the setting of a settings error."""

    def __init__(self, stage: str, message: str, setting: str | None = None) -> None:
        super().__init__(message if setting is None else f"{setting}: {message}")
        self.stage = stage
        self.message = message
        self.setting = setting


@dataclass(frozen=True)
class ProjectSnapshot:
    """What a reconstruction reads of a project at one moment. ``project`` is a copy that
    shares no list or writer with the open one: the camera-motion cache and the source
    are read (and the cache written) through it."""

    project: Project
    markup: Markup  # one row per grabbed frame, a copy

    @property
    def settings(self) -> ReconstructionSettings:
        return self.project.settings

    @property
    def indices(self) -> list[int]:
        return self.project.indices

    @property
    def image_size(self) -> tuple[int, int]:
        """The image the points are in: the recorded size, else the first frame's (a project
        saved before it recorded one), else the source's."""
        project = self.project
        recorded = project.image_size or first_frame_size(project.folder, [frame.file for frame in project.frames])
        return recorded or (project.width, project.height)


def take_snapshot(project: Project, markup: Markup | None = None) -> ProjectSnapshot:
    """A snapshot of ``project`` with ``markup`` (the editor's view; default the project's
    own), for use on any thread."""
    markup = project.markup_view() if markup is None else copy.deepcopy(markup)
    if markup is None:
        raise ProjectWorkflowError(RECONSTRUCTION_STAGE, "the project has no mark-up yet; mark up some frames first "
                                   "(tui-mocap markup PROJECT)")
    frozen = dataclasses.replace(project, frames=list(project.frames), removed=[list(g) for g in project.removed],
                                 extra=dict(project.extra), markup=None, warnings=list(project.warnings),
                                 _history=None, _writer=None, _lock=None, _frames_cache=None)
    return ProjectSnapshot(frozen, markup)


@dataclass
class ProjectReconstruction:
    """A reconstructed project: the clip as grabbed (``result``), the motion to write
    (``timed``, at the source's frame rate) and what the user should be told."""

    result: Reconstruction
    timed: Resampled
    settings: ReconstructionSettings  # as used: the project's with the overrides on top
    steady: Stabilized
    markup: Markup
    source_frames: list[int] = dataclasses.field(default_factory=list)  # each grabbed row's frame in the source

    @property
    def motion(self) -> Motion:
        return self.timed.motion

    @property
    def warnings(self) -> list[str]:
        return self.timed.motion.warnings

    def report(self) -> dict[str, Any]:
        """What the reconstruction decided (the ``--report`` JSON), with the frames whose marks
        the reconstruction, projected back, misses most."""
        from .overlay_check import worst_frames_report

        report = reconstruction_report(self.result, self.markup.skeleton)
        report["worst_reprojection_frames"] = worst_frames_report(self)
        return report


def effective_settings(snapshot: ProjectSnapshot, overrides: Mapping[str, Any] | None) -> ReconstructionSettings:
    """The project's settings with the overrides that are not None on top (checked against
    the settings' table: a :class:`ProjectWorkflowError` naming the setting)."""
    try:
        return snapshot.settings.with_overrides(**dict(overrides or {}))
    except SettingsError as error:
        raise ProjectWorkflowError(SETTINGS_STAGE, error.message, error.name) from None


def tracking_settings(settings: ReconstructionSettings) -> TrackingSettings:
    """How the camera is followed for these settings' camera (rotation model for a pinhole)."""
    return camera_tracking_settings(settings.camera, settings.fov_degrees)


def camera_motion_needed(snapshot: ProjectSnapshot, overrides: Mapping[str, Any] | None = None,
                         stabilize: bool | None = None) -> bool:
    """Whether reconstructing must first follow the camera through the source (slow)."""
    settings = effective_settings(snapshot, overrides)
    return camera_motion_pending(snapshot.project, snapshot.markup.present_points, tracking_settings(settings), stabilize)


def reconstruct_project(source: Project | ProjectSnapshot, overrides: Mapping[str, Any] | None = None, *,
                        stabilize: bool | None = None, follow_camera: bool = True, image_size: tuple[int, int] | None = None,
                        progress: Progress | None = None, rows: slice = slice(None),
                        start_signs: np.ndarray | None = None, lengths: np.ndarray | None = None) -> ProjectReconstruction:
    """Reconstruct a project's mark-up with its settings and ``overrides`` (setting names
    of :class:`ReconstructionSettings`; None leaves one as the project has it).

    ``stabilize`` overrides the project's camera-motion setting; ``follow_camera=False``
    takes the camera's motion from the cache only (never reads the source video: a
    preview's choice). ``image_size`` replaces the frames' size for a pinhole camera.
    ``rows``: the grabbed frames to solve, as if the clip were only those (the 3D check's
    window; a side-on frame outside them is not used), ``start_signs`` those rows' signs
    from the last whole-clip solve and ``lengths`` its relative lengths (see
    :func:`reconstruct_markup`). Raises
    :class:`ProjectWorkflowError`.
    """
    snapshot = source if isinstance(source, ProjectSnapshot) else take_snapshot(source)
    markup, project = snapshot.markup, snapshot.project
    if len(markup.skeleton.joints) < 2:
        raise ProjectWorkflowError(RECONSTRUCTION_STAGE, "a BVH needs a skeleton of at least two joints: add joints first")
    settings = effective_settings(snapshot, overrides)
    notes = []
    stored_side = snapshot.settings.side_on_frame
    if (settings.side_on_frame is not None and settings.side_on_frame == stored_side
            and (overrides or {}).get("side_on_frame") is None and stored_side not in snapshot.indices):
        notes.append(f"the side-on frame (source frame {stored_side}) is no longer grabbed: the scale is fitted instead")
        settings = dataclasses.replace(settings, side_on_frame=None)
    if rows != slice(None) and settings.side_on_frame is not None and settings.side_on_frame not in snapshot.indices[rows]:
        settings = dataclasses.replace(settings, side_on_frame=None)  # a window without it
    steady = _steadied(snapshot, settings, stabilize, follow_camera, progress)
    try:
        result = reconstruct_markup(markup, settings, project_frame_time(project), steady.points if steady.applied else None,
                                    image_size or snapshot.image_size, snapshot.indices, rows, start_signs, lengths)
    except SettingsError as error:
        raise ProjectWorkflowError(SETTINGS_STAGE, error.message, error.name) from None
    except ReconstructionError as error:
        raise ProjectWorkflowError(RECONSTRUCTION_STAGE, str(error)) from None
    # Irregular grabs are written at the source's rate, the frames between interpolated.
    timed = at_source_rate(result.motion, snapshot.indices[rows], project.source.fps)
    left_out = suggestions_left_out(suggestion_share(markup))
    timed.motion.warnings[:0] = ([left_out] if left_out is not None else []) + steady.notes + notes
    return ProjectReconstruction(result, timed, settings, steady, markup, list(snapshot.indices))


def _steadied(snapshot: ProjectSnapshot, settings: ReconstructionSettings, stabilize: bool | None, follow_camera: bool,
              progress: Progress | None) -> Stabilized:
    """The mark-up's points with the camera's motion taken out as the setting says."""
    points, tracking = snapshot.markup.present_points, tracking_settings(settings)
    if not follow_camera:
        return cached_stabilized_points(snapshot.project, points, stabilize, tracking)
    try:
        return stabilized_points(snapshot.project, points, stabilize, tracking, progress)
    except CameraMotionError as error:
        raise ProjectWorkflowError(CAMERA_STAGE, f"cannot take the camera's motion out: {error.message}") from None
    except MotionFileError as error:  # the source video itself cannot be read
        raise ProjectWorkflowError(CAMERA_STAGE, f"cannot take the camera's motion out: {error}") from None


def bvh_bytes(motion: Motion, precision: int = 6, channels: str = "portable") -> bytes:
    """The BVH file of ``motion`` as every writer of this package writes it."""
    from ..formats.bvh import format_bvh
    from ..formats.portable import with_channel_layout

    return format_bvh(with_channel_layout(motion, channels), precision).encode("utf-8")


def report_bytes(report: dict[str, Any]) -> bytes:
    import json

    return (json.dumps(report, indent=1) + "\n").encode("utf-8")


def write_bvh_and_report(motion: Motion, bvh_path: str | Path, report: dict[str, Any] | None = None,
                         report_path: str | Path | None = None, precision: int = 6, channels: str = "portable") -> None:
    """The BVH and (when asked) the report, both or neither: each goes to a temporary
    file first, and they are renamed only once both are complete.
    Raises :class:`~tui_mocap.errors.MotionFileError` or OSError."""
    from ..atomic import atomic_write_files
    from ..formats import unwritable

    bvh_path = Path(bvh_path)
    problem = unwritable(motion)
    if problem is not None:
        raise MotionFileError(bvh_path, 0, 0, f"cannot write .bvh: {problem}")
    files = [(bvh_path, bvh_bytes(motion, precision, channels))]
    if report_path is not None and report is not None:
        files.append((Path(report_path), report_bytes(report)))
    atomic_write_files(files)


def open_project(folder: str | Path) -> tuple[Project, str | None]:
    """A project opened to be reconstructed from outside the editor (the command line):
    the camera motion it computes is kept in the project's cache, as the editor keeps it,
    unless another session has the project open; then it stays in memory and the second
    value says why. Close the project (``project.close()``) when done."""
    from ..project import ProjectLockedError, load_project, read_holder
    from ..project.reading import project_folder

    folder = project_folder(folder)
    project = load_project(folder, read_only=True)
    holder = read_holder(folder)
    if holder is not None:
        return project, f"the camera motion is not kept in the project's cache: {holder.describe()} has it open"
    try:
        project.hold_lock("tui-mocap convert", take_over=False)
    except (ProjectLockedError, OSError) as error:
        return project, f"the camera motion is not kept in the project's cache ({error})"
    project.read_only = False  # for the cache only: the document is never saved from here
    return project, None
