"""The mark-up's reconstruction settings and its BVH: ``R``'s settings, ``C``'s camera
motion, and ``w``, which reconstructs a snapshot of the project through the one project
workflow (:func:`tui_mocap.workflows.reconstruct_project`, what ``convert PROJECT`` runs)
and writes the same file.

Each function is a method of :class:`~.session.MarkupSession` (bound there). A read-only
session (another holds the project) reconstructs and shows, and writes its BVH only to a
file the user names outside the project.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import MotionFileError
from ..reconstruction.settings import ReconstructionSettings
from ..stabilize.camera_motion import Progress
from ..workflows import (CAMERA_STAGE, RECONSTRUCTION_STAGE, ProjectReconstruction, ProjectSnapshot, ProjectWorkflowError,
                         camera_motion_needed as workflow_camera_motion_needed, reconstruct_project, take_snapshot,
                         write_bvh_and_report)
from .action_error import MarkupActionError

if TYPE_CHECKING:
    from .session import MarkupSession


def reconstruction_settings(session: MarkupSession) -> ReconstructionSettings:
    """The project's settings (the mark-up carries none)."""
    return session.project.settings


def set_reconstruction_settings(session: MarkupSession, settings: ReconstructionSettings) -> str:
    """Keep ``settings`` with the project (a setting, not an edit of the mark-up: no undo step)."""
    session._refuse_if_read_only()
    before = session.project.settings
    session.project.settings = settings
    session._save()
    changed = settings_changes(before, settings)
    return "reconstruction settings saved: " + "; ".join(changed) if changed else "reconstruction settings unchanged"


_SETTING_WORDS = {"scale": "scale", "side_on_frame": "side-on source frame", "smoothing": "smoothing",
                  "fov_degrees": "camera", "elevation_degrees": "camera elevation", "depth": "depth signs",
                  "refine": "least-squares refinement"}


def settings_changes(before: ReconstructionSettings, after: ReconstructionSettings) -> list[str]:
    """Each setting that changed, in words, from what it was to what it is (the camera and
    its field of view as one).

    >>> settings_changes(ReconstructionSettings(), ReconstructionSettings(smoothing=3, camera="pinhole", fov_degrees=60))
    ['smoothing off -> 3 frames', 'camera orthographic -> pinhole, 60 degree field of view']
    >>> settings_changes(ReconstructionSettings(), ReconstructionSettings())
    []
    """
    old, new = before.to_dict(), after.to_dict()
    return [f"{_SETTING_WORDS[name]} {_setting_text(name, old)} -> {_setting_text(name, new)}"
            for name in _SETTING_WORDS if _setting_text(name, old) != _setting_text(name, new)]


def _setting_text(name: str, values: dict) -> str:
    value = values[name]
    if name == "fov_degrees":
        return "orthographic" if values["camera"] != "pinhole" else f"pinhole, {value:g} degree field of view"
    if value is None:
        return {"scale": "fitted", "side_on_frame": "none", "elevation_degrees": "estimated"}[name]
    if name == "smoothing":
        return "off" if value == 0 else f"{value} frames"
    if name == "refine":
        return "on" if value else "off"
    if name == "elevation_degrees":
        return f"{value:g} degrees"
    return f"{value:g}" if isinstance(value, float) else str(value)


def default_bvh_path(session: MarkupSession) -> Path:
    """Where ``w`` writes: beside the mark-up in the project, or, for a read-only
    session (another holds the project), in the working folder outside it."""
    folder = session.project.folder
    stem = folder.name[: -len(".mocap")] if folder.name.endswith(".mocap") else folder.name
    name = f"{stem or 'motion'}.bvh"
    if not session.read_only:
        return folder / name
    here = Path.cwd()
    return (folder.parent if _inside(here, folder) else here) / name


def snapshot(session: MarkupSession) -> ProjectSnapshot:
    """The project and this mark-up as they are now, for a reconstruction on another thread."""
    return take_snapshot(session.project, session.markup)


def camera_motion_needed(session: MarkupSession) -> bool:
    """Whether writing the BVH must first follow the camera through the source (slow)."""
    return workflow_camera_motion_needed(snapshot(session))


def camera_setting(session: MarkupSession) -> str:
    """Taking the camera's motion out: automatic, on or off."""
    return session.project.stabilization.setting_name


def cycle_camera_setting(session: MarkupSession) -> str:
    """Taking the camera's motion out before reconstruction: automatic, on, off, in turn."""
    session.project.stabilization = session.project.stabilization.cycled()
    session._save()
    explained = {"automatic": "when the source is a video whose background can be followed",
                 "on": "the BVH is refused if the background cannot be followed",
                 "off": "the points are used as filmed"}
    setting = session.camera_setting()
    return f"camera motion taken out before reconstruction: {setting} ({explained[setting]})"


def bvh_target(session: MarkupSession, path: str | Path | None = None) -> Path:
    """The file ``w`` writes; a read-only session writes only outside the project."""
    target = Path(path) if path is not None else session.default_bvh_path()
    if session.read_only and _inside(target, session.project.folder):
        raise MarkupActionError("this project is open read-only (another session holds it): "
                                "name a BVH file outside the project folder")
    return target


def compute_bvh(session: MarkupSession, snapshot: ProjectSnapshot, path: str | Path | None = None,
                progress: Progress | None = None) -> tuple[Path, ProjectReconstruction]:
    """Reconstruct the snapshot and write its BVH (the slow part: it touches no state of
    the session, so it may run off the UI thread); :meth:`bvh_written` takes the result
    in. The camera's motion is taken out first as the project's setting says
    (``progress`` reports following the camera through the source when it is not cached)."""
    target = session.bvh_target(path)
    try:
        outcome = reconstruct_project(snapshot, progress=progress)
    except ProjectWorkflowError as error:
        if error.stage == RECONSTRUCTION_STAGE:
            raise MarkupActionError(f"cannot reconstruct yet: {error.message}") from None
        hint = " (C sets it to automatic or off)" if error.stage == CAMERA_STAGE else ""
        raise MarkupActionError(str(error) + hint) from None
    try:
        write_bvh_and_report(outcome.motion, target)
    except OSError as error:
        raise MarkupActionError(f"cannot write {target}: {error.strerror or error}") from None
    except MotionFileError as error:
        raise MarkupActionError(str(error)) from None
    return target, outcome


def bvh_written(session: MarkupSession, written: tuple[Path, ProjectReconstruction]) -> tuple[Path, list[str]]:
    """After :meth:`compute_bvh`: the file and the warnings to show; doubtful depths are
    flagged on the timeline."""
    path, outcome = written
    session.written = outcome.timed
    if outcome.result.doubtful.shape == session.markup.review.shape:
        flag_for_review(session, outcome.result.doubtful)
    return path, list(outcome.warnings)


def write_bvh(session: MarkupSession, path: str | Path | None = None, progress: Progress | None = None) -> tuple[Path, list[str]]:
    """Reconstruct the 3D motion and write it; returns the file and the warnings."""
    return bvh_written(session, compute_bvh(session, snapshot(session), path, progress))


def flag_for_review(session: MarkupSession, doubtful: np.ndarray) -> None:
    """Bones near the image plane (the depth sign is a guess there) and bones drawn
    longer than they are go on the timeline as frames to review. The reconstruction's
    finding, not the user's edit: no undo step, so ``u`` still undoes the user's last
    edit (undoing an edit that covered a flagged point takes its flag back with it)."""
    doubtful = doubtful & session.markup.present & ~session.markup.review
    if doubtful.any():
        session.markup.review |= doubtful
        session._save(markup_changed=True)


def _inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` is ``folder`` or lies under it (links and ``..`` resolved).

    >>> _inside(Path("/a/b.mocap/x.bvh"), Path("/a/b.mocap")), _inside(Path("/a/x.bvh"), Path("/a/b.mocap"))
    (True, False)
    """
    resolved, base = path.resolve(), folder.resolve()
    return resolved == base or base in resolved.parents
