"""``prelabel``: learn from the frames labelled by hand and pre-label the others, in a
project folder (as suggestions) or in a DeepLabCut labelled-data folder (a CSV)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..errors import MotionFileError
from ..wording import counted
from .output import EXIT_OK, UsageError, print_warnings, refuse_folder, terminal_progress, write_output

_RANGE = re.compile(r"^\s*([0-9]{1,9})\s*(?:-\s*([0-9]{1,9})\s*)?$")


class PrelabelError(MotionFileError):
    """Pre-labelling could not go on: the folder or file, and what to do."""


def frame_range(text: str, frame_count: int) -> range:
    """Rows (0-based) of ``START-END`` or ``N``, frame numbers as the mark-up shows them
    (1-based, END included); a usage error otherwise.

    >>> frame_range("2-4", 10), frame_range("7", 10)
    (range(1, 4), range(6, 7))
    """
    match = _RANGE.match(text)
    if not match:
        raise UsageError(f"--frames {text!r}: expected START-END or N (frame numbers from 1)")
    start = int(match.group(1))
    end = int(match.group(2) or start)
    if start < 1 or end < start:
        raise UsageError(f"--frames {text!r}: START must be at least 1 and END at least START")
    if start > frame_count:
        raise UsageError(f"--frames {text!r}: the project has {frame_count} frames")
    return range(start - 1, min(end, frame_count))


def cmd_prelabel(args: argparse.Namespace) -> int:
    target = Path(args.target)
    if target.suffix.lower() == ".csv":
        return _prelabel_csv(args, target)
    if args.output or args.images:
        raise UsageError("-o and --images are for a DeepLabCut CSV; a project keeps its predictions as suggestions")
    return _prelabel_project(args, target)


def _progress_reporter():
    bar = terminal_progress()
    if bar is None:
        return None, lambda fraction, what: None
    return bar, lambda fraction, what: bar(round(fraction * 1000), 1000, what)


def _prelabel_csv(args: argparse.Namespace, csv_path: Path) -> int:
    from ..learning.labelled_folder import format_result, least_sure_rows, prelabel_folder
    from ..learning.learners import model_said
    from ..learning.model import LearningError

    if args.output is None:
        raise UsageError("a DeepLabCut CSV needs -o PREDICTED.csv")
    if args.frames:
        raise UsageError("--frames is for a project; a CSV's rows to predict are those with no labels")
    refuse_folder(args.output, str(csv_path))
    if args.images is not None and not Path(args.images).is_dir():
        raise UsageError(f"--images {args.images}: not a folder")
    bar, report = _progress_reporter()
    try:
        result = prelabel_folder(csv_path, args.images, report, args.method)
    except LearningError as error:
        raise PrelabelError(csv_path, 0, 0, str(error)) from None
    finally:
        if bar is not None:
            bar.finish()
    print_warnings(result.warnings)
    write_output(format_result(result), args.output)
    print(f"{args.output}: learnt from {counted(result.model.frames_learnt, 'frame')}, "
          f"predicted {counted(len(result.predicted_rows), 'row')} ({model_said(result.model)})", file=sys.stderr)
    told = sys.stderr if args.output == "-" else sys.stdout  # never into the CSV written to standard output
    for index, confidence in least_sure_rows(result, args.suggest_frames):
        print(f"label next: {index} (least sure point {confidence:.2f})", file=told)
    return EXIT_OK


def _prelabel_project(args: argparse.Namespace, folder: Path) -> int:
    from ..learning.model import LearningError
    from ..markup_editor.session import MarkupActionError, MarkupSession
    from ..playback import frame_label

    if not (folder / "project.json").exists():
        raise UsageError(f"{folder}: neither a project folder (no project.json) nor a DeepLabCut CSV")
    session = MarkupSession.open(folder)
    bar, report = _progress_reporter()
    try:
        frames = frame_range(args.frames, session.frame_count) if args.frames else None
        plan = session.plan_prelabel(frames)
        result = session.compute_prelabel(plan, report, args.method)
        message = session.apply_prelabel(result)
        session.flush()
    except (LearningError, MarkupActionError) as error:
        raise PrelabelError(folder, 0, 0, str(error)) from None
    finally:
        if bar is not None:
            bar.finish()
        session.project.close()
    print(f"{folder}: {message}")
    for row in session.frames_to_label(result, args.suggest_frames):
        print(f"label next: {frame_label(row, session.frame_count)}")
    return EXIT_OK
