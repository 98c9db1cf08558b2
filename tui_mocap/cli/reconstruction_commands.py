"""Commands over a reconstruction or a project's mark-up: ``convert`` of a project folder
or of 2D labels (how the input becomes motion; writing it is :mod:`.convert_commands`'),
and ``export`` of a project's 2D mark-up."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import MotionFileError
from ..motion import Motion
from .motion_commands import load_motion
from .output import EXIT_OK, UsageError, refuse_folder, terminal_progress, write_output

def is_project(path: str) -> bool:
    """A project folder given on the command line (what ``convert`` reconstructs, not a folder of files)."""
    return Path(path).is_dir() and (Path(path) / "project.json").exists()


# The command line's name of each reconstruction setting, for the settings table's messages.
SETTING_OPTIONS = {"scale": "--scale", "side_on_frame": "--side-on-frame", "smoothing": "--smoothing",
                   "fov_degrees": "--fov", "elevation_degrees": "--elevation", "refine": "--refine", "camera": "--fov"}


def setting_overrides(args: argparse.Namespace) -> dict[str, object]:
    """The reconstruction settings given on the command line (None: the project's, else the default)."""
    return {"scale": args.scale, "side_on_frame": args.side_on_frame, "smoothing": args.smoothing,
            "fov_degrees": args.fov, "elevation_degrees": args.elevation, "refine": args.refine}


def _refused(setting: str | None, message: str) -> UsageError:
    """A setting the settings' table refused, named as the command line spells it."""
    return UsageError(f"{SETTING_OPTIONS.get(setting, setting)}: {message}" if setting else message)


def load_for_convert(args: argparse.Namespace):
    """A motion file, a project folder's mark-up, or 2D labels with a skeleton; and the
    reconstruction report (None for a motion file)."""
    if is_project(args.input):
        return _reconstruct_project(args)
    if Path(args.input).suffix.lower() == ".csv":
        return _reconstruct_labels(args)
    if args.stabilize is not None or args.video:
        raise UsageError("--stabilize, --no-stabilize and --video apply to a project folder or 2D labels (.csv)")
    return load_motion(args.input, args), None


def _reconstruct_project(args: argparse.Namespace):
    """A project folder's mark-up through the one project workflow (what the mark-up's
    ``w`` writes too); the camera motion it follows is kept in the project's cache."""
    from ..project import PROJECT_FILE
    from ..workflows import (CAMERA_STAGE, SETTINGS_STAGE, ProjectWorkflowError, camera_motion_needed, open_project,
                             reconstruct_project, take_snapshot)

    project, cache_note = open_project(args.input)
    try:
        snapshot = take_snapshot(project)
        overrides = setting_overrides(args)
        following = cache_note is not None and camera_motion_needed(snapshot, overrides, args.stabilize)
        outcome = reconstruct_project(snapshot, overrides, stabilize=args.stabilize, image_size=args.image_size,
                                      progress=terminal_progress())
    except ProjectWorkflowError as error:
        if error.stage == SETTINGS_STAGE:
            raise _refused(error.setting, error.message) from None
        where = project.folder if error.stage == CAMERA_STAGE else project.folder / PROJECT_FILE
        raise MotionFileError(where, 0, 0, error.message) from None
    finally:
        project.close()
    motion = outcome.motion
    motion.source = project.folder / PROJECT_FILE
    if following and outcome.steady.applied:
        motion.warnings.append(cache_note)
    return motion, outcome.report()


def _reconstruct_labels(args: argparse.Namespace):
    """2D labels and a skeleton through the labels workflow."""
    from ..formats.text import MAX_FRAME_TIME, MIN_FRAME_TIME
    from ..reconstruction.report import reconstruction_report
    from ..reconstruction.settings import ReconstructionSettings, SettingsError
    from ..workflows import reconstruct_labels

    if not args.skeleton:
        raise UsageError("2D labels (.csv) need --skeleton SKELETON.json")
    fps = LABELS_FPS if args.fps is None else args.fps
    if not 1 / MAX_FRAME_TIME <= fps <= 1 / MIN_FRAME_TIME:
        raise UsageError(f"--fps must be positive, from {1 / MAX_FRAME_TIME:.3g} to {1 / MIN_FRAME_TIME:g}, got {fps:g}")
    try:
        settings = ReconstructionSettings().with_overrides(**setting_overrides(args))
    except SettingsError as error:
        raise _refused(error.name, error.message) from None
    if args.stabilize and not args.video:
        raise UsageError("--stabilize for 2D labels needs --video VIDEO, the video the labels came from")
    if args.video and not args.stabilize:
        raise UsageError("--video is used with --stabilize (to take the camera's motion out of the labels)")
    try:
        result, definition = reconstruct_labels(args.input, args.skeleton, settings, fps, args.likelihood_threshold,
                                                args.image_size, args.video if args.stabilize else None,
                                                terminal_progress())
    except SettingsError as error:
        raise UsageError(f"--fov needs --image-size WxH ({error.message})") from None
    return on_the_source_timeline(result.motion, args.input, fps, args.fps is not None), reconstruction_report(result, definition)


LABELS_FPS = 30.0  # 2D labels carry no frame rate


def on_the_source_timeline(motion: Motion, labels: str, fps: float, fps_given: bool) -> Motion:
    """Labels exported from a project (rows named by the project's frame files,
    ``frames/frame_000120.png``) laid on the video's timeline as ``convert PROJECT`` lays the
    project: every k-th frame a frame ``k / fps`` apart, irregular grabs at the source rate
    with the frames between interpolated. Other labels stay one frame a row. Without
    ``--fps`` the rate is a guess, and the warnings say so."""
    from ..formats.dlc_csv import read_dlc_csv, row_frame_numbers
    from ..project import frame_filename
    from ..reconstruction.resample import at_source_rate

    try:
        rows = read_dlc_csv(labels)
        frames = row_frame_numbers(rows, labels)
    except MotionFileError:
        return motion  # rows not named by frame: one frame per row, as before
    exported = all(Path(name).name == frame_filename(int(number)) for name, number in zip(rows.index, frames))
    if not exported or frames.size != motion.frame_count:
        return motion
    timed = at_source_rate(motion, frames.tolist(), fps)
    if not fps_given and frames.size > 1:
        timed.motion.warnings.append(
            f"the labels do not say their video's frame rate: read at {LABELS_FPS:g} fps (--fps's default), their rows "
            f"{rows.index[0]} to {rows.index[-1]} span {(frames[-1] - frames[0]) / LABELS_FPS:.3g} s; give --fps RATE of "
            "that video, as convert of its project reads it")
    return timed.motion


def cmd_export(args: argparse.Namespace) -> int:
    from ..annotation.markup_export import markup_to_dlc_csv
    from ..project import read_project_markup

    refuse_folder(args.output)
    project = read_project_markup(args.project)
    write_output(markup_to_dlc_csv(project.markup, project.frame_names, args.scorer), args.output)
    return EXIT_OK
