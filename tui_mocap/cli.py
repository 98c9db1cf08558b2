"""Command line: ``tui-mocap COMMAND ...``.

Exit codes: 0 ok, 1 invalid input (``path:line:col: error: ...`` on stderr), 2 usage.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import MotionFileError
from .wording import counted

if TYPE_CHECKING:
    from .datasets import FileTask
    from .motion import Motion

EXIT_OK, EXIT_INVALID, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """Arguments that parse but make no sense together."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 on usage errors, as we want
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def parse_frame_range(text: str, frame_count: int) -> slice:
    """``START:STOP`` (0-based, STOP exclusive, either may be empty or negative) to a slice.

    >>> parse_frame_range("10:20", 100)
    slice(10, 20, None)
    >>> parse_frame_range(":-1", 100)
    slice(0, 99, None)
    >>> parse_frame_range("100:", 100)
    Traceback (most recent call last):
    ...
    tui_mocap.cli.UsageError: --frames 100: selects no frame of the 100 frames (0-based, STOP exclusive)
    """
    if ":" not in text:
        raise UsageError(f"--frames expects START:STOP, got {text!r}")
    start_text, stop_text = text.split(":", 1)
    try:
        start = int(start_text) if start_text.strip() else 0
        stop = int(stop_text) if stop_text.strip() else frame_count
    except ValueError:
        raise UsageError(f"--frames expects whole numbers START:STOP, got {text!r}") from None
    start, stop, _ = slice(start, stop).indices(frame_count)
    if stop <= start:
        raise UsageError(f"--frames {text} selects no frame of the {frame_count} frames (0-based, STOP exclusive)")
    return slice(start, stop)


def _load(path: str | None, args: argparse.Namespace | None = None):
    from . import load

    if path is None:
        from .synthetic import trotting_horse

        return trotting_horse()
    from .formats import TAKES_SKELETON

    options = {}
    skeleton = getattr(args, "skeleton", None) if args is not None else None
    if skeleton and Path(path).suffix.lower() in TAKES_SKELETON:
        options["skeleton"] = Path(skeleton)
    elif skeleton and getattr(args, "command", None) != "validate":  # validate may mix .amc files with others
        raise UsageError(f"--skeleton applies only to {', '.join(sorted(TAKES_SKELETON))} files, not {path}")
    return load(path, **options)


def _refuse_folder(output: str | None) -> None:
    """An output that names a folder is refused before any reading or drawing."""
    if output not in (None, "-") and Path(output).is_dir():
        raise MotionFileError(output, 0, 0, "is a folder, not a file to write")


def _write_output(text: str, output: str | None) -> None:
    if output in (None, "-"):
        sys.stdout.write(text)
    else:
        from .atomic import atomic_write_text

        atomic_write_text(Path(output), text)


def _round_list(array: np.ndarray, digits: int = 6) -> list:
    return np.round(array, digits).tolist()


def motion_summary(motion) -> dict:
    """The JSON ``info`` prints: everything about a file but its frames."""
    skeleton = motion.skeleton
    return {
        "path": str(motion.source) if motion.source else None,
        "format": motion.format,
        "frames": motion.frame_count,
        "frame_time": motion.frame_time,
        "fps": motion.fps,
        "duration": motion.duration,
        "joint_count": len(skeleton.joints),
        "channel_count": skeleton.channel_count,
        "joints": [
            {"name": j.name, "parent": None if j.parent < 0 else skeleton.joints[j.parent].name,
             "offset": _round_list(j.offset), "channels": list(j.channels)}
            for j in skeleton.joints
        ],
        "end_sites": [
            {"parent": skeleton.joints[s.parent].name, "offset": _round_list(s.offset)} for s in skeleton.end_sites
        ],
        "warnings": list(motion.warnings),
    }


def cmd_info(args: argparse.Namespace) -> int:
    if args.file is None and not args.demo:
        raise UsageError("give a FILE, or --demo for the bundled procedural horse")
    motion = _load(None if args.demo else args.file, args)
    summary = motion_summary(motion)
    label = "procedural horse (--demo)" if args.demo else args.file
    if args.json:
        print(json.dumps(summary, indent=2, ensure_ascii=False))
        return EXIT_OK
    print(f"{label}: {summary['format'].upper()}")
    print(f"  frames      {summary['frames']}")
    print(f"  frame time  {summary['frame_time']:.6g} s ({summary['fps']:.4g} fps)")
    print(f"  duration    {summary['duration']:.3f} s")
    print(f"  joints      {summary['joint_count']} ({counted(summary['channel_count'], 'channel')}, {counted(len(summary['end_sites']), 'End Site')})")
    depth = motion.skeleton.depth()
    for joint, level in zip(summary["joints"], depth):
        offset = " ".join(f"{v:g}" for v in joint["offset"])
        channels = " ".join(joint["channels"]) or "-"
        print(f"  {'  ' * int(level)}{joint['name']}  offset ({offset})  channels {channels}")
    for site in summary["end_sites"]:
        print(f"  End Site of {site['parent']}  offset ({' '.join(f'{v:g}' for v in site['offset'])})")
    for warning in summary["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)
    return EXIT_OK


def cmd_positions(args: argparse.Namespace) -> int:
    from .kinematics import positions

    _refuse_folder(args.output)
    motion = _load(args.file, args)
    frames = parse_frame_range(args.frames, motion.frame_count) if args.frames else slice(0, motion.frame_count)
    points = positions(motion, frames)
    names = motion.skeleton.point_names
    if args.format == "json":
        text = json.dumps({"joints": names, "frames": _round_list(points)}, ensure_ascii=False) + "\n"
    else:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["frame"] + [f"{n}.{a}" for n in names for a in "xyz"])
        flat = np.round(points.reshape(points.shape[0], -1), 6)
        for number, row in zip(range(frames.start, frames.stop), flat.tolist()):
            writer.writerow([number] + [f"{v:.6f}".rstrip("0").rstrip(".") for v in row])
        text = buffer.getvalue()
    _write_output(text, args.output)
    return EXIT_OK


def _is_project(path: str) -> bool:
    return Path(path).is_dir() and (Path(path) / "project.json").exists()


def _load_for_convert(args: argparse.Namespace):
    """A motion file, a project folder's mark-up, or 2D labels with a skeleton."""
    if _is_project(args.input):
        from .annotation.project import read_project_markup
        from .reconstruction.from_points import ReconstructionError, reconstruct_markup

        project = read_project_markup(args.input)
        try:
            motion = reconstruct_markup(project.markup, project.frame_time).motion
        except ReconstructionError as error:
            raise MotionFileError(project.path, 0, 0, str(error)) from None
        motion.source = project.path
        return motion
    if Path(args.input).suffix.lower() == ".csv":
        from .formats.dlc_motion import read_dlc_motion

        if not args.skeleton:
            raise UsageError("2D labels (.csv) need --skeleton SKELETON.json")
        if not args.fps > 0:
            raise UsageError(f"--fps must be positive, got {args.fps:g}")
        if args.scale is not None and not args.scale > 0:
            raise UsageError(f"--scale must be positive, got {args.scale:g}")
        return read_dlc_motion(args.input, args.skeleton, args.likelihood_threshold, args.fps,
                               args.scale, args.side_on_frame, args.smoothing)
    return _load(args.input, args)


def convert_file(args: argparse.Namespace) -> Motion:
    """Read ``args.input``, write ``args.output``: all of single-file convert but its printing.
    A dataset run calls it once per file, so every option of convert applies to both."""
    from . import save
    from .reorder import with_rotation_order

    _refuse_folder(args.output)
    motion = _load_for_convert(args)
    if args.rotation_order:
        motion = with_rotation_order(motion, args.rotation_order)
    options = {"precision": args.precision} if Path(args.output).suffix.lower() in (".bvh", ".asf", ".amc") else {}
    save(motion, args.output, **options)
    return motion


def cmd_convert(args: argparse.Namespace) -> int:
    from .datasets import FileTask

    args.input = args.inputs[0]
    if _converts_a_dataset(args):
        return _convert_dataset(args)
    if args.json:
        task = FileTask(Path(args.input), Path(Path(args.input).name), Path(args.output))
        return _run_files(args, [task], partial(_convert_job, args), dataset=False)
    motion = convert_file(args)
    for warning in motion.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return EXIT_OK


def cmd_export(args: argparse.Namespace) -> int:
    from .annotation.export import markup_to_dlc_csv
    from .annotation.project import read_project_markup

    _refuse_folder(args.output)
    project = read_project_markup(args.project)
    _write_output(markup_to_dlc_csv(project.markup, project.frame_names, args.scorer), args.output)
    return EXIT_OK


def validate_file(args: argparse.Namespace, path: str) -> Motion:
    """What validate checks of one file; its warnings make the file's ``warning`` status."""
    return _load(path, args)


def cmd_validate(args: argparse.Namespace) -> int:
    from .datasets import find_motion_files
    from .formats import motion_extensions

    tasks = find_motion_files(args.files, motion_extensions(standalone=True), args.skeleton)
    dataset = len(tasks) > 1 or any(Path(p).is_dir() for p in args.files)
    return _run_files(args, tasks, partial(_validate_job, args), dataset)


# ---------------------------------------------------------------- datasets: the core runs, this wires and prints

def _validate_job(args: argparse.Namespace, task: FileTask) -> Motion:
    try:
        return validate_file(args, str(task.source))
    except UsageError as error:  # an option that does not fit this one file is this file's error
        raise MotionFileError(task.source, 0, 0, str(error)) from None


def _convert_job(args: argparse.Namespace, task: FileTask) -> Motion:
    from .formats import TAKES_SKELETON

    one = argparse.Namespace(**vars(args))
    one.input, one.output = str(task.source), str(task.target)
    if task.source.suffix.lower() not in TAKES_SKELETON:
        one.skeleton = None  # --skeleton in a folder run is for its .amc (and labels) files
    try:
        return convert_file(one)
    except UsageError as error:
        raise MotionFileError(task.source, 0, 0, str(error)) from None


def _converts_a_dataset(args: argparse.Namespace) -> bool:
    """Several inputs, a folder (other than a project), or --format: -o is then a folder."""
    return (len(args.inputs) > 1 or args.format is not None
            or any(Path(p).is_dir() and not _is_project(p) for p in args.inputs))


def _convert_dataset(args: argparse.Namespace) -> int:
    from .datasets import find_motion_files, plan_outputs
    from .formats import WRITERS, motion_extensions

    out = Path(args.output)
    if args.output == "-" or (out.exists() and not out.is_dir()):
        raise UsageError(f"-o {args.output}: converting folders or several files writes into a folder, not a file")
    if not out.exists() and out.suffix.lower() in WRITERS:
        raise UsageError(f"-o {args.output} looks like a file: give the folder to write into, and --format for the files in it")
    found = find_motion_files(args.inputs, motion_extensions(standalone=True), args.skeleton, skip=[out])
    tasks = plan_outputs(found, out, f".{args.format or 'bvh'}")
    out.mkdir(parents=True, exist_ok=True)
    return _run_files(args, tasks, partial(_convert_job, args), dataset=True)


def _run_files(args: argparse.Namespace, tasks: list[FileTask], job: Callable[[FileTask], Motion], dataset: bool) -> int:
    """Run ``job`` on every task; print each file's line (or ``--json`` record) in input order
    on standard output, a progress bar and the summary table on standard error."""
    import time

    from .datasets.records import record_line, summary_table
    from .datasets.runner import RunnerUnavailable, default_jobs, in_task_order, run_tasks, workers_label
    from .progress import ProgressBar

    jobs = args.jobs or default_jobs()
    bar = ProgressBar() if dataset and len(tasks) > 1 and sys.stderr.isatty() else None
    shares_terminal = bar is not None and sys.stdout.isatty()

    def finished(done: int) -> None:
        if bar is not None:
            bar(done, len(tasks), "files")

    records = []
    start = time.perf_counter()
    try:
        for record in in_task_order(run_tasks(tasks, job, jobs, args.scheduler), finished):
            if shares_terminal:
                bar.clear()
            print(json.dumps(record.as_json(), ensure_ascii=False) if args.json else record_line(record), flush=True)
            records.append(record)
    except RunnerUnavailable as error:
        raise UsageError(str(error)) from None
    finally:
        if bar is not None:
            bar.finish()
    if dataset:
        print(summary_table(records, time.perf_counter() - start, workers_label(jobs, len(tasks), args.scheduler)),
              file=sys.stderr)
    return EXIT_INVALID if any(r.failed for r in records) else EXIT_OK


def _add_dataset_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--jobs", type=_positive, metavar="N", help="files read at once, in N processes (default: the number of cores)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="run the files on this Dask distributed scheduler instead (needs tui-mocap[dask]; "
                             "the workers must see the files at the same paths)")
    parser.add_argument("--json", action="store_true", help="one JSON record per file on standard output")


def _add_skeleton_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--skeleton", metavar="FILE",
                        help="skeleton file for the input: the .asf of an .amc (default: found beside it), "
                             "or SKELETON.json for 2D labels (.csv)")


def _whole_number(text: str, expected: str, low: int, high: int | None, out_of_range: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if value < low or (high is not None and value > high):
        raise argparse.ArgumentTypeError(f"{out_of_range}, got {value}")
    return value


def _positive(text: str) -> int:
    return _whole_number(text, "a whole number", 1, None, "must be at least 1")


def _rotation_order(text: str) -> str:
    order = text.strip().upper()
    if sorted(order) != ["X", "Y", "Z"]:
        raise argparse.ArgumentTypeError(f"an order names X, Y and Z once each, e.g. ZXY, got {text!r}")
    return order


def _precision(text: str) -> int:
    return _whole_number(text, "a whole number of decimals", 0, 17, "decimals go from 0 to 17")


def _frame_index(text: str) -> int:
    return _whole_number(text, "a 0-based frame index", 0, None, "frame indices start at 0")


def _warn(path: object, messages: Sequence[str]) -> None:
    for message in messages:
        print(f"{path}:0:0: warning: {message}", file=sys.stderr)


def cmd_extract(args: argparse.Namespace) -> int:
    from .progress import ProgressBar
    from .project import open_or_create, source_changes
    from .video.extract import RangeRequest, choose_frames, clamp_range, grab_into
    from .video.source import open_source

    if args.method and args.count is None:
        raise UsageError("--method chooses how --count frames are picked; give --count N too")
    with open_source(args.video) as source:
        _warn(args.video, source.warnings)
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
        _warn(args.video, source_changes(project, source))
        bar = ProgressBar()
        indices = choose_frames(source, request, bar)
        bar.finish()
        try:
            added = grab_into(project, source, indices, bar)
        finally:
            bar.finish()
            project.save()
    already = len(indices) - len(added)
    note = f" ({already} {'was' if already == 1 else 'were'} already there)" if already else ""
    print(f"{args.output}: {request.describe()}: added {counted(len(added), 'frame')}{note}, {len(project.frames)} in the project")
    return EXIT_OK


def cmd_annotate(args: argparse.Namespace) -> int:
    from .project import ProjectError, default_project_folder, is_project_folder, load_project, open_or_create, source_changes
    from .video.source import SourceError, UnavailableSource, open_source

    given = Path(args.source)
    if is_project_folder(given):
        if args.project:
            raise UsageError("SOURCE is already a project folder; -o/--project is for a video or image folder")
        project = load_project(given)
        try:
            source = open_source(project.source.path)
        except SourceError as error:
            if not project.frames:
                raise ProjectError(given / "project.json", 0, 0, f"cannot open the project's source: {error.message} ({error.path})") from None
            source = UnavailableSource(project.source, f"{error.path}: {error.message}")
    else:
        source = open_source(given)
        project = open_or_create(Path(args.project) if args.project else default_project_folder(given), source.info)
    if source.available:
        source.warnings.extend(source_changes(project, source))
    from .ui.capture import run_capture

    return run_capture(source, project)

def cmd_render(args: argparse.Namespace) -> int:
    from .render.export import parse_size, render_motion

    try:
        size = parse_size(args.size)
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.file is None and not args.demo:
        raise UsageError("give a FILE, or --demo for the bundled procedural horse")
    _refuse_folder(args.output)
    motion = _load(None if args.demo else args.file, args)
    frames = parse_frame_range(args.frames, motion.frame_count) if args.frames else None
    from .progress import ProgressBar

    bar = ProgressBar() if sys.stderr.isatty() else None

    def report(done: int, total: int) -> None:
        if bar is not None and total > 1:
            bar(done, total, "frames")

    try:
        written = render_motion(motion, args.output, frames, args.view, size, report)
    except ValueError as error:
        raise UsageError(str(error)) from None
    print(f"{args.output}: {counted(written, 'frame')}, {size[0]}x{size[1]}")
    return EXIT_OK


def cmd_play(args: argparse.Namespace) -> int:
    from concurrent.futures import ThreadPoolExecutor

    from .kinematics import positions

    def load_and_pose():
        motion = _load(getattr(args, "file", None), args)
        return motion, positions(motion)

    # Reading the file and FK overlap importing Textual (numpy lets go of the GIL), which
    # shortens the time to the first frame of a large file.
    with ThreadPoolExecutor(max_workers=1) as pool:
        pending = pool.submit(load_and_pose)
        from .ui.player import run_player  # imported here so other commands never load Textual

        motion, points = pending.result()  # a reader's error is raised here, in the main thread
    return run_player(motion, renderer=args.renderer, points=points)


def cmd_markup(args: argparse.Namespace) -> int:
    from .markup_editor.session import MarkupActionError

    try:
        from .ui.markup import run_markup

        return run_markup(args.project)
    except MarkupActionError as error:
        raise UsageError(f"{args.project}: {error.message}") from None


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(prog="tui-mocap", description="Markerless motion capture and motion playback in the terminal.")
    parser.add_argument("--version", action="version", version=f"tui-mocap {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    info = commands.add_parser("info", help="describe a motion file")
    info.add_argument("file", nargs="?")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.add_argument("--demo", action="store_true", help="describe the bundled procedural horse")
    _add_skeleton_option(info)
    info.set_defaults(handler=cmd_info)

    pos = commands.add_parser("positions", help="world positions of every joint")
    pos.add_argument("file")
    pos.add_argument("--frames", metavar="START:STOP", help="0-based frame range, STOP exclusive")
    pos.add_argument("--format", choices=["json", "csv"], default="json")
    pos.add_argument("-o", "--output", metavar="OUT", help="write here instead of standard output")
    _add_skeleton_option(pos)
    pos.set_defaults(handler=cmd_positions)

    convert = commands.add_parser("convert", help="re-write a motion file (e.g. to BVH), or every file of folders")
    convert.add_argument("inputs", nargs="+", metavar="PATH",
                         help="a motion file, project folder or 2D labels; or several files and folders "
                              "(searched recursively), whose outputs go into the -o folder")
    convert.add_argument("-o", "--output", required=True, metavar="OUT",
                         help="the file to write; a folder when PATH is a folder, several files, or --format is given")
    convert.add_argument("--format", choices=["bvh", "asf", "amc"],
                         help="what to write into the -o folder, keeping the layout of the input folders (default bvh)")
    convert.add_argument("--rotation-order", type=_rotation_order, metavar="ORDER",
                         help="re-express every rotation in this order, e.g. ZXY")
    convert.add_argument("--precision", type=_precision, default=6, help="decimals written, 0 to 17 (default 6)")
    _add_skeleton_option(convert)
    convert.add_argument("--likelihood-threshold", type=float, default=0.9, metavar="P",
                         help="2D labels below this likelihood count as absent (default 0.9)")
    convert.add_argument("--fps", type=float, default=30.0, help="frame rate of 2D labels (default 30)")
    convert.add_argument("--scale", type=float, metavar="PX", help="2D labels: pixels per unit of bone length (default: estimated)")
    convert.add_argument("--side-on-frame", type=int, metavar="N", help="2D labels: a frame (from 0) where the animal is side-on")
    convert.add_argument("--smoothing", type=int, default=0, metavar="FRAMES",
                         help="2D labels: moving-average window over frames before reconstruction (default 0: off)")
    _add_dataset_options(convert)
    convert.set_defaults(handler=cmd_convert)

    export = commands.add_parser("export", help="write a project's 2D mark-up for other tools")
    export.add_argument("project", metavar="PROJECT", help="a NAME.mocap project folder")
    export.add_argument("--format", choices=["dlc-csv"], required=True, help="dlc-csv: DeepLabCut's CSV layout")
    export.add_argument("-o", "--output", required=True, metavar="OUT")
    export.add_argument("--scorer", default="tui-mocap", help="the scorer name in the header (default tui-mocap)")
    export.set_defaults(handler=cmd_export)

    validate = commands.add_parser("validate", help="check motion files or folders of them: one line per file")
    validate.add_argument("files", nargs="+", metavar="PATH", help="motion files, or folders searched recursively by extension")
    _add_skeleton_option(validate)
    _add_dataset_options(validate)
    validate.set_defaults(handler=cmd_validate)

    extract = commands.add_parser("extract", help="grab frames of a video into a project folder, without the UI")
    extract.add_argument("video", metavar="VIDEO", help="video file or folder of images")
    extract.add_argument("-o", "--output", metavar="DIR", required=True, help="project folder, e.g. horse.mocap")
    extract.add_argument("--start", type=_frame_index, metavar="S", help="first frame, 0-based (default 0)")
    extract.add_argument("--end", type=_frame_index, metavar="E", help="stop before this 0-based frame (default: the end)")
    choice = extract.add_mutually_exclusive_group()
    choice.add_argument("--step", type=_positive, metavar="K", help="every K-th frame (default 1: every frame)")
    choice.add_argument("--count", type=_positive, metavar="N", help="N frames, see --method")
    extract.add_argument("--method", choices=["uniform", "kmeans"], help="spread N uniformly (default) or pick them by k-means for variety")
    extract.set_defaults(handler=cmd_extract)

    annotate = commands.add_parser("annotate", help="watch footage, grab frames, edit the sequence (opens the capture screen)")
    annotate.add_argument("source", metavar="SOURCE", help="video file, folder of images, or an existing project folder to resume")
    annotate.add_argument("-o", "--project", metavar="DIR", help="project folder (default: NAME.mocap in the working folder)")
    annotate.set_defaults(handler=cmd_annotate)

    renderers = ["braille", "ascii", "matplotlib"]
    play = commands.add_parser("play", help="play a motion file as a 3D skeleton (no FILE: the demo)")
    play.add_argument("file", nargs="?")
    play.add_argument("--renderer", choices=renderers, default="braille", help="how the 3D view is drawn")
    _add_skeleton_option(play)
    play.set_defaults(handler=cmd_play)

    demo = commands.add_parser("demo", help="play the bundled procedural trotting horse")
    demo.add_argument("--renderer", choices=renderers, default="braille", help="how the 3D view is drawn")
    demo.set_defaults(handler=cmd_play, file=None)

    render = commands.add_parser("render", help="draw a motion to PNG, GIF or MP4 with matplotlib")
    render.add_argument("file", nargs="?", help="a motion file")
    render.add_argument("--demo", action="store_true", help="render the bundled procedural horse")
    render.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.png (first frame), OUT.gif or OUT.mp4")
    render.add_argument("--frames", metavar="START:STOP", help="0-based frame range, STOP exclusive")
    render.add_argument("--view", choices=["front", "side", "top"], default="front")
    render.add_argument("--size", default="640x480", metavar="WxH", help="pixels (default 640x480)")
    _add_skeleton_option(render)
    render.set_defaults(handler=cmd_render)

    markup = commands.add_parser("markup", help="mark up the skeleton on a project's frames and write BVH (the mark-up screen)")
    markup.add_argument("project", metavar="PROJECT", help="a NAME.mocap project folder with grabbed frames")
    markup.set_defaults(handler=cmd_markup)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        return handler(args)
    except MotionFileError as error:
        print(error, file=sys.stderr)
        return EXIT_INVALID
    except UsageError as error:
        print(f"tui-mocap {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        return EXIT_OK
    except KeyboardInterrupt:
        return 130
    except OSError as error:
        name = getattr(error, "filename", None) or "tui-mocap"
        print(f"{name}:0:0: error: {error.strerror or error}", file=sys.stderr)
        return EXIT_INVALID
    except Exception as error:  # a bug of ours: still no traceback for the user
        print(f"tui-mocap {args.command}: internal error: {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_INVALID


if __name__ == "__main__":
    raise SystemExit(main())
