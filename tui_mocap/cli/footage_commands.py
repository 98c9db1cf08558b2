"""Commands over footage: ``extract`` grabs frames of a video into a project folder,
``stabilize`` writes the camera's own motion per frame."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import MotionFileError
from ..formats.dlc_csv import read_dlc_csv, row_frame_numbers
from ..progress import ProgressBar
from ..project import open_or_create, source_changes
from ..stabilize.camera_motion import CameraMotionError, TrackingSettings
from ..stabilize.source import source_camera_motion
from ..stabilize.subject_mask import SubjectMask, subject_mask_from_points
from ..stabilize.table import camera_motion_csv
from ..video.extract import RangeRequest, choose_frames, clamp_range, grab_into
from ..video.source import open_source
from ..wording import counted
from .output import EXIT_OK, UsageError, refuse_folder, terminal_progress, warn, write_output


SAVE_EVERY_SECONDS = 1.0  # a long grab lists its frames as it goes


def cmd_extract(args: argparse.Namespace) -> int:
    if args.method and args.count is None:
        raise UsageError("--method chooses how --count frames are picked; give --count N too")
    with open_source(args.video) as source:
        warn(args.video, source.warnings)
        start, stop = clamp_range(args.start, args.end, source.info.frame_count)
        if start >= stop:
            count = source.info.frame_count
            if start >= count:
                raise UsageError(f"--start {args.start} is past the end: the source has {count} frames (0-{count - 1})")
            raise UsageError(f"empty range: --end {args.end} must be greater than --start {start} (--end is exclusive)")
        if args.count is not None:
            request = RangeRequest(start, stop, args.method or "uniform", args.count)
        else:
            request = RangeRequest(start, stop, "step", args.step or 1)
        project = open_or_create(Path(args.output), source.info)
        project.hold_lock("tui-mocap extract " + str(args.output))
        try:
            warn(args.video, source_changes(project, source) + project.warnings)
            project.save()  # the folder is a project from the start: an interrupted grab can be run again
            bar = ProgressBar()
            indices = choose_frames(source, request, bar)
            bar.finish()
            try:
                added = grab_into(project, source, indices, bar, save_every=SAVE_EVERY_SECONDS)
            finally:
                bar.finish()
                project.save()
        finally:
            project.close()
    already = len(indices) - len(added)
    note = f" ({already} {'was' if already == 1 else 'were'} already there)" if already else ""
    print(f"{args.output}: {request.describe()}: added {counted(len(added), 'frame')}{note}, {len(project.frames)} in the project")
    return EXIT_OK


def cmd_stabilize(args: argparse.Namespace) -> int:
    refuse_folder(args.output)
    if args.model == "rotation" and args.fov is None:
        raise UsageError("--model rotation needs --fov DEGREES, the lens's horizontal field of view")
    try:
        settings = TrackingSettings(model=args.model, fov_degrees=args.fov)
    except ValueError as error:
        raise UsageError(str(error)) from None
    with open_source(args.video) as source:
        warn(args.video, source.warnings)
        count = source.info.frame_count
        start = args.start or 0
        stop = count if args.end is None else min(args.end, count)
        if start >= count:
            raise UsageError(f"--start {start} is past the end: the video has {count} frames (0-{count - 1})")
        if stop <= start:
            raise UsageError(f"empty range: --end {args.end} must be greater than --start {start} (--end is exclusive)")
        rectangles = tuple(args.exclude or ())
        if args.labels:
            labels = read_dlc_csv(args.labels)
            subject = subject_mask_from_points(row_frame_numbers(labels, args.labels), labels.points, rectangles=rectangles)
        else:
            subject = SubjectMask(rectangles=rectangles)
        bar = terminal_progress()
        try:
            motion = source_camera_motion(source, start, stop, subject, settings, bar)
        except CameraMotionError as error:
            raise MotionFileError(args.video, 0, 0, error.message) from None
        finally:
            if bar is not None:
                bar.finish()
    write_output(camera_motion_csv(motion), args.output)
    warn(args.video, motion.notes)
    cuts = motion.cuts
    shots = f", {counted(len(cuts), 'cut')} (before frame {', '.join(str(c + 1) for c in cuts)})" if cuts else ""
    if args.output not in (None, "-"):
        print(f"{args.output}: {counted(motion.frame_count, 'frame')} ({start + 1}-{stop}), {motion.model}{shots}")
    return EXIT_OK
