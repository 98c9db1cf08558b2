"""Commands over footage: ``extract`` grabs frames of a video into a project folder,
``stabilize`` writes the camera's own motion per frame."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import MotionFileError
from ..formats.dlc_csv import read_dlc_csv, row_frame_numbers
from ..progress import ProgressBar
from ..project import frame_filename, open_or_create, source_changes
from ..stabilize.camera_motion import CameraMotionError, TrackingSettings
from ..stabilize.source_motion import source_camera_motion
from ..stabilize.subject_mask import SubjectMask, subject_mask_from_points
from ..stabilize.table import camera_motion_csv
from ..video.extract import RangeRequest, choose_frames, clamp_range, grab_into
from ..video.source import open_source
from ..wording import counted
from .output import EXIT_OK, UsageError, refuse_folder, terminal_progress, warn, write_output


SAVE_EVERY_SECONDS = 1.0  # a long grab lists its frames as it goes


def frame_span(first: int, last: int) -> str:
    """0-based source indices ``first..last`` in the numbering of the UI's ``Frame N/M`` (from 1).

    >>> frame_span(100, 129), frame_span(4, 4)
    ('Frame 101-130', 'Frame 5')
    """
    return f"Frame {first + 1}" if first == last else f"Frame {first + 1}-{last + 1}"


def added_files(added: list[int]) -> str:
    """Where the frames grabbed went: the files are named by the 0-based source index, one
    less than the frame number of every message.

    >>> added_files([100, 101, 129])
    'Frame 101-130 in frame_000100.png to frame_000129.png (files named by the 0-based source index)'
    >>> added_files([])
    ''
    """
    if not added:
        return ""
    first, last = min(added), max(added)
    files = frame_filename(first) if first == last else f"{frame_filename(first)} to {frame_filename(last)}"
    return f"{frame_span(first, last)} in {files} (files named by the 0-based source index)"


def stabilized_summary(frame_count: int, start: int, stop: int, model: str, cuts: list[int]) -> str:
    """What ``stabilize`` wrote: frames and cuts numbered as the UI's ``Frame N/M``, with the
    CSV's own 0-based ``frame`` column named where it differs.

    >>> stabilized_summary(3, 0, 3, "similarity", [2])
    '3 frames (Frame 1-3; CSV frame 0-2), similarity, 1 cut (before Frame 3; CSV frame 2)'
    """
    shots = ""
    if cuts:
        frames = ", ".join(str(c + 1) for c in cuts)
        rows = ", ".join(str(c) for c in cuts)
        shots = f", {counted(len(cuts), 'cut')} (before Frame {frames}; CSV frame {rows})"
    return f"{counted(frame_count, 'frame')} ({frame_span(start, stop - 1)}; CSV frame {start}-{stop - 1}), {model}{shots}"


def cmd_extract(args: argparse.Namespace) -> int:
    if args.method and args.count is None:
        raise UsageError("--method chooses how --count frames are picked; give --count N too")
    with open_source(args.video) as source:
        warn(args.video, source.warnings)
        start, stop = clamp_range(args.start, args.end, source.info.frame_count)
        if start >= stop:
            count = source.info.frame_count
            if start >= count:
                raise UsageError(f"--start {args.start} is past the end: the source has {count} frames (--start counts from 0: 0-{count - 1})")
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
    where = f": {added_files(added)}" if added else ""
    print(f"{args.output}: {request.describe()}: added {counted(len(added), 'frame')}{note}, {len(project.frames)} in the project{where}")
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
            raise UsageError(f"--start {start} is past the end: the video has {count} frames (--start counts from 0: 0-{count - 1})")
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
    if args.output not in (None, "-"):
        print(f"{args.output}: {stabilized_summary(motion.frame_count, start, stop, motion.model, list(motion.cuts))}")
    return EXIT_OK
