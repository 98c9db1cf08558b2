"""``tui-mocap render PROJECT -o OUT --overlay``: the reconstruction drawn over the grabbed
frames (marks, the skeleton projected back, the error per joint, a turned view beside it),
to an MP4 or a GIF of every frame, or a PNG contact sheet."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from ..errors import MotionFileError
from ..wording import counted
from .motion_commands import frames_option
from .output import EXIT_OK, UsageError, refuse_folder, terminal_progress

OVERLAY_TYPES = (".png", ".gif", ".mp4")
SHEET_FRAMES = 12  # a contact sheet shows this many frames, spread over the range
SHEET_COLUMNS = 3


def sheet_rows(rows: range, count: int = SHEET_FRAMES) -> list[int]:
    """At most ``count`` rows spread evenly over ``rows``, first and last included.

    >>> sheet_rows(range(0, 100), 4), sheet_rows(range(2, 5), 12)
    ([0, 33, 66, 99], [2, 3, 4])
    """
    if len(rows) <= count:
        return list(rows)
    picks = np.linspace(0, len(rows) - 1, count).astype(int)
    return [rows[int(pick)] for pick in picks]


def output_seconds(source_frames: list[int], frame_time: float) -> float:
    """Seconds per overlay picture: the source's time between grabbed frames (their median step).

    >>> output_seconds([0, 3, 6, 12], 1 / 30)
    0.1
    """
    steps = np.diff(np.asarray(source_frames, np.float64))
    step = float(np.median(steps)) if steps.size else 1.0
    return max(step, 1.0) * frame_time


def cmd_render_overlay(args: argparse.Namespace) -> int:
    from ..project import PROJECT_FILE, is_project_folder
    from ..workflows import CAMERA_STAGE, ProjectWorkflowError, open_project, reconstruct_project

    output = Path(args.output)
    suffix = output.suffix.lower()
    if suffix not in OVERLAY_TYPES:
        raise UsageError(f"cannot render an overlay to {suffix or 'a file without an extension'!r}; use .png, .gif or .mp4")
    if args.file is None or not is_project_folder(Path(args.file)):
        raise UsageError("--overlay draws a project's reconstruction over its frames: give a project folder")
    refuse_folder(args.output, args.file)
    project, _ = open_project(args.file)
    try:
        outcome = reconstruct_project(project, progress=terminal_progress())
        frame_files = [project.folder / frame.file for frame in project.frames]
        fps = project.source.fps
    except ProjectWorkflowError as error:
        where = project.folder if error.stage == CAMERA_STAGE else project.folder / PROJECT_FILE
        raise MotionFileError(where, 0, 0, error.message) from None
    finally:
        project.close()
    written = write_overlay(outcome, frame_files, output, args.frames, 1.0 / fps if fps > 0 else 1 / 30)
    print(f"{args.output}: {counted(written, 'frame')} with the reconstruction drawn over them")
    return EXIT_OK


def write_overlay(outcome, frame_files: list[Path], output: Path, frames_text: str | None,
                  frame_time: float) -> int:
    """Write the overlay of the rows ``frames_text`` names (all by default); returns pictures written."""
    from ..render.overlay import contact_sheet
    from ..render.picture_files import _write_gif, _write_mp4
    from ..workflows.overlay_check import overlay_check, overlay_pictures

    check = overlay_check(outcome)
    chosen = frames_option(frames_text, check.frame_count) if frames_text else slice(None)
    rows = range(*chosen.indices(check.frame_count))
    if len(rows) == 0:
        raise UsageError("the frame range is empty")
    suffix = output.suffix.lower()
    if suffix == ".png":
        from PIL import Image

        picked = sheet_rows(rows)
        sheet = contact_sheet(list(overlay_pictures(check, frame_files, picked)), columns=min(SHEET_COLUMNS, len(picked)))
        temporary = output.with_name(output.name + ".part")
        try:
            Image.fromarray(sheet).save(temporary, format="PNG")
            temporary.replace(output)
        finally:
            temporary.unlink(missing_ok=True)
        return len(picked)
    pictures = _progress(overlay_pictures(check, frame_files, rows), len(rows))
    seconds = output_seconds([check.source_frames[row] for row in rows], frame_time)
    if suffix == ".gif":
        return _write_gif(output, pictures, seconds, len(rows))
    first = _even_sized(next(pictures))
    height, width = first.shape[:2]
    return _write_mp4(output, _chain(first, (_even_sized(picture) for picture in pictures)), seconds, (width, height))


def _chain(first: np.ndarray, rest):
    yield first
    yield from rest


def _even_sized(picture: np.ndarray) -> np.ndarray:
    """``picture`` with a black row or column added where a side is odd (MPEG-4 wants even sides).

    >>> _even_sized(np.zeros((3, 4, 3), np.uint8)).shape
    (4, 4, 3)
    """
    height, width = picture.shape[:2]
    return np.pad(picture, ((0, _even(height) - height), (0, _even(width) - width), (0, 0)))


def _progress(pictures, total: int):
    bar = terminal_progress()
    for count, picture in enumerate(pictures, start=1):
        yield picture
        if bar is not None and total > 1:
            bar(count, total, "frames")


def _even(size: int) -> int:
    """Video encoders want even sizes.

    >>> _even(301), _even(300)
    (302, 300)
    """
    return 2 * math.ceil(size / 2)
