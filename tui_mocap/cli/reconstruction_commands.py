"""Commands over a reconstruction or a project's mark-up: ``convert`` of a project folder
or of 2D labels (how the input becomes motion; writing it is :mod:`.convert_commands`'),
and ``export`` of a project's 2D mark-up."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import MotionFileError
from .motion_commands import load_motion
from .output import EXIT_OK, UsageError, refuse_folder, terminal_progress, write_output

TYPE_CHECKING = False  # type checkers read this as True
if TYPE_CHECKING:
    import numpy as np


def is_project(path: str) -> bool:
    """A project folder given on the command line (what ``convert`` reconstructs, not a folder of files)."""
    return Path(path).is_dir() and (Path(path) / "project.json").exists()


def _convert_settings(args: argparse.Namespace, saved=None):
    """The reconstruction settings: the project's (or the defaults) with the command line's over them."""
    from ..reconstruction.settings import ReconstructionSettings, SettingsError

    try:
        settings = saved if saved is not None else ReconstructionSettings()
        return settings.with_overrides(scale=args.scale, side_on_frame=args.side_on_frame, smoothing=args.smoothing,
                                       fov_degrees=args.fov, elevation_degrees=args.elevation,
                                       refine=args.refine)
    except SettingsError as error:
        raise UsageError(str(error)) from None


def load_for_convert(args: argparse.Namespace):
    """A motion file, a project folder's mark-up, or 2D labels with a skeleton; and the
    reconstruction report (None for a motion file)."""
    from ..reconstruction.settings import SettingsError

    if args.scale is not None and not args.scale > 0:
        raise UsageError(f"--scale must be positive, got {args.scale:g}")
    if args.fov is not None and not 0 < args.fov < 180:
        raise UsageError(f"--fov must be between 0 and 180 degrees, got {args.fov:g}")
    if is_project(args.input):
        from ..annotation.markup import suggestion_share
        from ..project import first_frame_size, read_project_markup
        from ..wording import suggestions_left_out
        from ..reconstruction.from_points import ReconstructionError, reconstruct, settings_options
        from ..reconstruction.report import reconstruction_report
        from ..reconstruction.settings import markup_settings

        project = read_project_markup(args.input)
        markup = project.markup
        try:
            settings = _convert_settings(args, markup_settings(markup))
        except SettingsError as error:
            raise MotionFileError(project.path, 0, 0, f"reconstruction settings: {error}") from None
        size = args.image_size or project.project.image_size or first_frame_size(project.path.parent, project.frame_names)
        points, notes = _project_points(args, project)
        try:
            options = settings_options(settings, size, project.frame_time, markup.depth_signs, markup.typed_depth)
            result = reconstruct(markup.points if points is None else points, markup.skeleton, markup.used, options)
        except SettingsError as error:
            raise UsageError(f"{error}: add --image-size WxH") from None
        except ReconstructionError as error:
            raise MotionFileError(project.path, 0, 0, str(error)) from None
        motion = _at_source_rate(result.motion, project.project)
        motion.source = project.path
        motion.warnings[:0] = notes
        left_out = suggestions_left_out(suggestion_share(markup))
        if left_out is not None:
            motion.warnings.insert(0, left_out)
        return motion, reconstruction_report(result, markup.skeleton)
    if Path(args.input).suffix.lower() == ".csv":
        from ..reconstruction.from_labels import reconstruct_dlc
        from ..reconstruction.from_points import settings_options
        from ..reconstruction.report import reconstruction_report

        if not args.skeleton:
            raise UsageError("2D labels (.csv) need --skeleton SKELETON.json")
        from ..formats.text import MAX_ABS_VALUE, MAX_FRAME_TIME, MIN_FRAME_TIME

        if not 1 / MAX_FRAME_TIME <= args.fps <= 1 / MIN_FRAME_TIME:
            raise UsageError(f"--fps must be positive, from {1 / MAX_FRAME_TIME:.3g} to {1 / MIN_FRAME_TIME:g}, got {args.fps:g}")
        if args.scale is not None and not 0 < args.scale <= MAX_ABS_VALUE:
            raise UsageError(f"--scale must be positive, up to {MAX_ABS_VALUE:g}, got {args.scale:g}")
        prepare = None
        if args.stabilize:
            if not args.video:
                raise UsageError("--stabilize for 2D labels needs --video VIDEO, the video the labels came from")
            from ..stabilize.labels import label_stabilizer

            prepare = label_stabilizer(args.input, args.video, progress=terminal_progress())
        elif args.video:
            raise UsageError("--video is used with --stabilize (to take the camera's motion out of the labels)")
        settings = _convert_settings(args)
        try:
            options = settings_options(settings, args.image_size, 1.0 / args.fps)
        except SettingsError as error:
            raise UsageError(f"--fov needs --image-size WxH ({error})") from None
        result, definition = reconstruct_dlc(args.input, args.skeleton, args.likelihood_threshold, options, prepare)
        return result.motion, reconstruction_report(result, definition)
    if args.stabilize is not None or args.video:
        raise UsageError("--stabilize, --no-stabilize and --video apply to a project folder or 2D labels (.csv)")
    return load_motion(args.input, args), None


def _project_points(args: argparse.Namespace, read) -> tuple[np.ndarray | None, list[str]]:
    """The mark-up's points with the camera's motion taken out as the project (or
    --stabilize / --no-stabilize) says; None to use the mark-up as it is."""
    from ..stabilize.camera_motion import CameraMotionError
    from ..stabilize.project_link import stabilized_points

    if args.stabilize is False:
        return None, []
    project = read.project
    try:
        result = stabilized_points(project, read.markup.present_points, args.stabilize, progress=terminal_progress())
    except CameraMotionError as error:
        raise MotionFileError(project.folder, 0, 0, f"cannot take the camera's motion out: {error.message}") from None
    return (result.points if result.applied else None), result.notes


def _at_source_rate(motion, project):
    """A project's motion with irregularly grabbed frames written at the source's rate (the
    frames between interpolated, and a warning saying how many)."""
    from ..reconstruction.resample import at_source_rate

    return at_source_rate(motion, project.indices, project.source.fps).motion


def cmd_export(args: argparse.Namespace) -> int:
    from ..annotation.export import markup_to_dlc_csv
    from ..project import read_project_markup

    refuse_folder(args.output)
    project = read_project_markup(args.project)
    write_output(markup_to_dlc_csv(project.markup, project.frame_names, args.scorer), args.output)
    return EXIT_OK
