"""Commands that open a screen (``annotate``, ``markup``, ``play`` and ``demo``), and
``render``, which draws the player's view to pictures. Each imports its screen, and with
it Textual, only when it runs, so no other command loads them; and what only one of them
needs (the project package, matplotlib) is imported in that one, so the player does not
wait for it."""

from __future__ import annotations

import argparse
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..kinematics import positions
from ..wording import counted
from .motion_commands import DEMO_HELP, frames_option, load_motion
from .output import EXIT_OK, UsageError, refuse_folder, terminal_progress


def cmd_annotate(args: argparse.Namespace) -> int:
    from ..project import ProjectError, default_project_folder, is_project_folder, load_project, open_or_create, source_changes
    from ..video.source import SourceError, UnavailableSource, open_source

    given = Path(args.source)
    read_only = args.read_only
    if is_project_folder(given):
        if args.project:
            raise UsageError("SOURCE is already a project folder; -o/--project is for a video or image folder")
        project = load_project(given, read_only)
        try:
            source = open_source(project.source.path)
        except SourceError as error:
            if not project.frames:
                raise ProjectError(given / "project.json", 0, 0, f"cannot open the project's source: {error.message} ({error.path})") from None
            source = UnavailableSource(project.source, f"{error.path}: {error.message}")
    else:
        source = open_source(given)
        project = open_or_create(Path(args.project) if args.project else default_project_folder(given), source.info,
                                 read_only)
    try:
        if not read_only:
            project.hold_lock()
        if source.available:
            source.warnings.extend(source_changes(project, source))
        source.warnings.extend(project.warnings)
        from ..ui.annotate import run_capture

        return run_capture(source, project)
    finally:
        project.close()


def cmd_markup(args: argparse.Namespace) -> int:
    from ..markup_editor.session import MarkupActionError

    try:
        from ..ui.markup import run_markup

        return run_markup(args.project, args.read_only)  # the session holds the project's lock
    except MarkupActionError as error:
        raise UsageError(f"{args.project}: {error.message}") from None


def cmd_play(args: argparse.Namespace) -> int:
    def load_and_pose():
        motion = load_motion(getattr(args, "file", None), args)
        return motion, positions(motion)

    # Reading the file and FK overlap importing Textual (numpy lets go of the GIL), which
    # shortens the time to the first frame of a large file.
    with ThreadPoolExecutor(max_workers=1) as pool:
        pending = pool.submit(load_and_pose)
        from ..ui.player import run_player  # imported here so other commands never load Textual

        motion, points = pending.result()  # a reader's error is raised here, in the main thread
    return run_player(motion, renderer=args.renderer, points=points)


def cmd_render(args: argparse.Namespace) -> int:
    if getattr(args, "overlay", False):
        from .overlay_commands import cmd_render_overlay

        return cmd_render_overlay(args)
    from ..render.picture_files import parse_size, render_motion  # matplotlib's pictures, for this command only

    try:
        size = parse_size(args.size)
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.file is None and not args.demo:
        raise UsageError(DEMO_HELP)
    refuse_folder(args.output, args.file, args.skeleton)
    motion = load_motion(None if args.demo else args.file, args)
    frames = frames_option(args.frames, motion.frame_count) if args.frames else None
    bar = terminal_progress()

    def report(done: int, total: int) -> None:
        if bar is not None and total > 1:
            bar(done, total, "frames")

    try:
        written = render_motion(motion, args.output, frames, args.view, size, report)
    except ValueError as error:
        raise UsageError(str(error)) from None
    print(f"{args.output}: {counted(written, 'frame')}, {size[0]}x{size[1]}")
    return EXIT_OK
