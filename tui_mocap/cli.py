"""Command line: ``tui-mocap COMMAND ...``.

Exit codes: 0 ok, 1 invalid input (``path:line:col: error: ...`` on stderr), 2 usage.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

from .bandwidth_setting import add_bandwidth_option
from .errors import MotionFileError
from .wording import counted

TYPE_CHECKING = False  # type checkers read this as True
if TYPE_CHECKING:  # numpy and the readers load with the command that needs them, not for --version
    import numpy as np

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
    from .motion_files import TAKES_SKELETON

    options = {}
    skeleton = getattr(args, "skeleton", None) if args is not None else None
    if skeleton and Path(path).suffix.lower() in TAKES_SKELETON:
        options["skeleton"] = Path(skeleton)
    elif skeleton and getattr(args, "command", None) != "validate":  # validate may mix .amc files with others
        raise UsageError(f"--skeleton applies only to {', '.join(sorted(TAKES_SKELETON))} files, not {path}")
    return load(path, **options)


def _refuse_folder(output: str | None, *inputs: str | None) -> None:
    """An output that names a folder, a device or an input is refused before any reading or drawing."""
    from .write_targets import refuse_unsafe_output

    refuse_unsafe_output(output, inputs)


def _write_output(text: str, output: str | None) -> None:
    if output in (None, "-"):
        sys.stdout.write(text)
    else:
        from .atomic import atomic_write_text

        atomic_write_text(Path(output), text)


def _round_list(array: np.ndarray, digits: int = 6) -> list:
    import numpy as np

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

    _refuse_folder(args.output, args.file, args.skeleton)
    motion = _load(args.file, args)
    frames = parse_frame_range(args.frames, motion.frame_count) if args.frames else slice(0, motion.frame_count)
    points = positions(motion, frames)
    names = motion.skeleton.point_names
    if args.format == "json":
        text = json.dumps({"joints": names, "frames": _round_list(points)}, ensure_ascii=False) + "\n"
    else:
        import csv
        import io

        import numpy as np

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


def _convert_settings(args: argparse.Namespace, saved=None):
    """The reconstruction settings: the project's (or the defaults) with the command line's over them."""
    from .reconstruction.settings import ReconstructionSettings, SettingsError

    try:
        settings = saved if saved is not None else ReconstructionSettings()
        return settings.with_overrides(scale=args.scale, side_on_frame=args.side_on_frame, smoothing=args.smoothing,
                                       fov_degrees=args.fov, elevation_degrees=args.elevation,
                                       refine=args.refine)
    except SettingsError as error:
        raise UsageError(str(error)) from None


def _project_image_size(folder: Path, names: list[str]) -> tuple[int, int] | None:
    from PIL import Image

    try:
        with Image.open(folder / names[0]) as image:
            return image.size
    except (OSError, IndexError):
        return None


def _load_for_convert(args: argparse.Namespace):
    """A motion file, a project folder's mark-up, or 2D labels with a skeleton; and the
    reconstruction report (None for a motion file)."""
    from .reconstruction.settings import SettingsError

    if args.scale is not None and not args.scale > 0:
        raise UsageError(f"--scale must be positive, got {args.scale:g}")
    if args.fov is not None and not 0 < args.fov < 180:
        raise UsageError(f"--fov must be between 0 and 180 degrees, got {args.fov:g}")
    if _is_project(args.input):
        from .annotation.markup import suggestion_share
        from .project import read_project_markup
        from .wording import suggestions_left_out
        from .reconstruction.from_points import ReconstructionError, reconstruct, settings_options
        from .reconstruction.report import reconstruction_report
        from .reconstruction.settings import markup_settings

        project = read_project_markup(args.input)
        markup = project.markup
        try:
            settings = _convert_settings(args, markup_settings(markup))
        except SettingsError as error:
            raise MotionFileError(project.path, 0, 0, f"reconstruction settings: {error}") from None
        size = args.image_size or project.project.image_size or _project_image_size(project.path.parent, project.frame_names)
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
        from .reconstruction.from_labels import reconstruct_dlc
        from .reconstruction.from_points import settings_options
        from .reconstruction.report import reconstruction_report

        if not args.skeleton:
            raise UsageError("2D labels (.csv) need --skeleton SKELETON.json")
        from .formats.text import MAX_ABS_VALUE, MAX_FRAME_TIME, MIN_FRAME_TIME

        if not 1 / MAX_FRAME_TIME <= args.fps <= 1 / MIN_FRAME_TIME:
            raise UsageError(f"--fps must be positive, from {1 / MAX_FRAME_TIME:.3g} to {1 / MIN_FRAME_TIME:g}, got {args.fps:g}")
        if args.scale is not None and not 0 < args.scale <= MAX_ABS_VALUE:
            raise UsageError(f"--scale must be positive, up to {MAX_ABS_VALUE:g}, got {args.scale:g}")
        prepare = None
        if args.stabilize:
            if not args.video:
                raise UsageError("--stabilize for 2D labels needs --video VIDEO, the video the labels came from")
            from .stabilize.labels import label_stabilizer

            prepare = label_stabilizer(args.input, args.video, progress=_terminal_progress())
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
    return _load(args.input, args), None


def _terminal_progress():
    """A progress bar on standard error when it is a terminal, else None."""
    if not sys.stderr.isatty():
        return None
    from .progress import ProgressBar

    return ProgressBar()


def _project_points(args: argparse.Namespace, read) -> tuple[np.ndarray | None, list[str]]:
    """The mark-up's points with the camera's motion taken out as the project (or
    --stabilize / --no-stabilize) says; None to use the mark-up as it is."""
    from .stabilize.camera_motion import CameraMotionError
    from .stabilize.project_link import stabilized_points

    if args.stabilize is False:
        return None, []
    project = read.project
    try:
        result = stabilized_points(project, read.markup.present_points, args.stabilize, progress=_terminal_progress())
    except CameraMotionError as error:
        raise MotionFileError(project.folder, 0, 0, f"cannot take the camera's motion out: {error.message}") from None
    return (result.points if result.applied else None), result.notes


def cmd_stabilize(args: argparse.Namespace) -> int:
    from .stabilize.camera_motion import CameraMotionError, TrackingSettings
    from .stabilize.source import source_camera_motion
    from .stabilize.subject_mask import SubjectMask, subject_mask_from_points
    from .stabilize.table import camera_motion_csv
    from .video.source import open_source

    _refuse_folder(args.output)
    if args.model == "rotation" and args.fov is None:
        raise UsageError("--model rotation needs --fov DEGREES, the lens's horizontal field of view")
    try:
        settings = TrackingSettings(model=args.model, fov_degrees=args.fov)
    except ValueError as error:
        raise UsageError(str(error)) from None
    with open_source(args.video) as source:
        _warn(args.video, source.warnings)
        count = source.info.frame_count
        start = args.start or 0
        stop = count if args.end is None else min(args.end, count)
        if start >= count:
            raise UsageError(f"--start {start} is past the end: the video has {count} frames (0-{count - 1})")
        if stop <= start:
            raise UsageError(f"empty range: --end {args.end} must be greater than --start {start} (--end is exclusive)")
        rectangles = tuple(args.exclude or ())
        if args.labels:
            from .formats.dlc_csv import read_dlc_csv, row_frame_numbers

            labels = read_dlc_csv(args.labels)
            subject = subject_mask_from_points(row_frame_numbers(labels, args.labels), labels.points, rectangles=rectangles)
        else:
            subject = SubjectMask(rectangles=rectangles)
        bar = _terminal_progress()
        try:
            motion = source_camera_motion(source, start, stop, subject, settings, bar)
        except CameraMotionError as error:
            raise MotionFileError(args.video, 0, 0, error.message) from None
        finally:
            if bar is not None:
                bar.finish()
    _write_output(camera_motion_csv(motion), args.output)
    for note in motion.notes:
        print(f"{args.video}:0:0: warning: {note}", file=sys.stderr)
    cuts = motion.cuts
    shots = f", {counted(len(cuts), 'cut')} (before frame {', '.join(str(c + 1) for c in cuts)})" if cuts else ""
    if args.output not in (None, "-"):
        print(f"{args.output}: {counted(motion.frame_count, 'frame')} ({start + 1}-{stop}), {motion.model}{shots}")
    return EXIT_OK


def _rectangle(text: str) -> tuple[float, float, float, float]:
    try:
        x, y, w, h = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,W,H in source pixels, got {text!r}") from None
    if not (w > 0 and h > 0):
        raise argparse.ArgumentTypeError(f"width and height must be positive, got {text!r}")
    return x, y, w, h
def _at_source_rate(motion, project):
    """A project's motion with irregularly grabbed frames written at the source's rate (the
    frames between interpolated, and a warning saying how many)."""
    from .reconstruction.resample import at_source_rate

    return at_source_rate(motion, project.indices, project.source.fps).motion


def convert_file(args: argparse.Namespace) -> tuple[Motion, dict | None]:
    """Read ``args.input``, write ``args.output``: all of single-file convert but its printing;
    the motion written and, for a reconstruction, its report. A dataset run calls it once per
    file, so every option of convert applies to both."""
    from . import save
    from .reorder import with_rotation_order

    _refuse_folder(args.output, *_convert_inputs(args))
    if args.skeleton_out:
        _refuse_folder(args.skeleton_out, *_convert_inputs(args))
    motion, report = _load_for_convert(args)
    if args.rotation_order:
        motion = with_rotation_order(motion, args.rotation_order)
    suffix = ".bvh" if args.output == "-" else Path(args.output).suffix.lower()
    if args.skeleton_out and suffix != ".amc":
        raise UsageError("--skeleton-out names the .asf written beside an .amc output")
    options: dict[str, object] = {"precision": args.precision} if suffix in (".bvh", ".asf", ".amc") else {}
    if suffix == ".bvh":
        from .formats.portable import writing_notes

        options["channels"] = args.channels
        motion.warnings.extend(writing_notes(motion, args.channels))
    if suffix == ".amc":
        options.update(force=args.force, skeleton_out=args.skeleton_out)
    if args.output == "-":
        from .formats.bvh import format_bvh
        from .formats.portable import with_channel_layout

        sys.stdout.write(format_bvh(with_channel_layout(motion, args.channels), args.precision))
    else:
        save(motion, args.output, **options)
    return motion, report


def cmd_convert(args: argparse.Namespace) -> int:
    from .datasets import FileTask

    args.input = args.inputs[0]
    if _converts_a_dataset(args):
        if args.report:
            raise UsageError("--report describes one reconstruction: give one project or 2D labels file")
        return _convert_dataset(args)
    if args.json:
        task = FileTask(Path(args.input), Path(Path(args.input).name), Path(args.output))
        return _run_files(args, [task], partial(_convert_job, args), dataset=False)
    motion, report = convert_file(args)
    for warning in motion.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.skeleton_out:
        _tell_where_the_skeleton_is(Path(args.output), Path(args.skeleton_out))
    if report is not None:
        from .reconstruction.report import report_lines

        for line in report_lines(report):
            print(line)
        if args.report:
            import json

            from .atomic import atomic_write_text

            atomic_write_text(Path(args.report), json.dumps(report, indent=1) + "\n")
    elif args.report:
        raise UsageError("--report describes a reconstruction: give a project or 2D labels")
    return EXIT_OK


def _convert_inputs(args: argparse.Namespace) -> list[str]:
    """The files ``convert`` reads: the input, and its skeleton (given, or an .amc's .asf)."""
    inputs = [args.input] + ([args.skeleton] if args.skeleton else [])
    if not args.skeleton and Path(args.input).suffix.lower() == ".amc":
        from .formats.amc import find_skeleton

        try:
            inputs.append(str(find_skeleton(Path(args.input))))
        except MotionFileError:
            pass  # reading the input says so, with the reason
    return inputs


def _tell_where_the_skeleton_is(amc: Path, skeleton: Path) -> None:
    from .formats.amc import find_skeleton

    try:
        found = find_skeleton(amc)
    except MotionFileError:
        found = None
    if found is None or not os.path.samefile(found, skeleton):
        print(f"note: {amc} reads with --skeleton {skeleton}", file=sys.stderr)


def cmd_export(args: argparse.Namespace) -> int:
    from .annotation.export import markup_to_dlc_csv
    from .project import read_project_markup

    _refuse_folder(args.output)
    project = read_project_markup(args.project)
    _write_output(markup_to_dlc_csv(project.markup, project.frame_names, args.scorer), args.output)
    return EXIT_OK


def validate_file(args: argparse.Namespace, path: str) -> Motion:
    """What validate checks of one file; its warnings (the reader's, and for BVH what common
    importers fail on) make the file's ``warning`` status."""
    motion = _load(path, args)
    if motion.format == "bvh":
        from .formats.portable import portability_warnings

        motion.warnings.extend(portability_warnings(motion))
    return motion


def cmd_validate(args: argparse.Namespace) -> int:
    from .datasets import find_motion_files
    from .motion_files import motion_extensions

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
        return convert_file(one)[0]
    except UsageError as error:
        raise MotionFileError(task.source, 0, 0, str(error)) from None


def _converts_a_dataset(args: argparse.Namespace) -> bool:
    """Several inputs, a folder (other than a project), or --format: -o is then a folder."""
    return (len(args.inputs) > 1 or args.format is not None
            or any(Path(p).is_dir() and not _is_project(p) for p in args.inputs))


def _convert_dataset(args: argparse.Namespace) -> int:
    from .datasets import find_motion_files, plan_outputs
    from .formats import WRITERS
    from .motion_files import motion_extensions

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


def _image_size(text: str) -> tuple[int, int]:
    """``WxH`` as two positive whole numbers.

    >>> _image_size("1280x720")
    (1280, 720)
    """
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isascii() and p.strip().isdecimal() and int(p) > 0 for p in parts):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, e.g. 1280x720, got {text!r}")
    return int(parts[0]), int(parts[1])


def _precision(text: str) -> int:
    return _whole_number(text, "a whole number of decimals", 0, 17, "decimals go from 0 to 17")


def _frame_index(text: str) -> int:
    return _whole_number(text, "a 0-based frame index", 0, None, "frame indices start at 0")


def _warn(path: object, messages: Sequence[str]) -> None:
    for message in messages:
        print(f"{path}:0:0: warning: {message}", file=sys.stderr)


SAVE_EVERY_SECONDS = 1.0  # a long grab lists its frames as it goes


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
        project.hold_lock("tui-mocap extract " + str(args.output))
        try:
            _warn(args.video, source_changes(project, source) + project.warnings)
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


def cmd_annotate(args: argparse.Namespace) -> int:
    from .project import ProjectError, default_project_folder, is_project_folder, load_project, open_or_create, source_changes
    from .video.source import SourceError, UnavailableSource, open_source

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
        from .ui.annotate import run_capture

        return run_capture(source, project)
    finally:
        project.close()

def cmd_render(args: argparse.Namespace) -> int:
    from .render.export import parse_size, render_motion

    try:
        size = parse_size(args.size)
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.file is None and not args.demo:
        raise UsageError("give a FILE, or --demo for the bundled procedural horse")
    _refuse_folder(args.output, args.file, args.skeleton)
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

        return run_markup(args.project, args.read_only)  # the session holds the project's lock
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
                         help="OUT.bvh, OUT.asf or OUT.amc (with OUT.asf beside it); - writes BVH to standard output; "
                              "a folder when PATH is a folder, several files, or --format is given")
    convert.add_argument("--format", choices=["bvh", "asf", "amc"],
                         help="what to write into the -o folder, keeping the layout of the input folders (default bvh)")
    convert.add_argument("--channels", choices=["portable", "exact"], default="portable",
                         help="BVH: portable (default) gives every joint 3 rotation channels so every importer reads it; "
                              "exact keeps the source's channels")
    convert.add_argument("--force", action="store_true",
                         help="AMC: replace an existing .asf beside OUT.amc that differs (it may serve other takes)")
    convert.add_argument("--skeleton-out", metavar="FILE.asf", help="AMC: write the skeleton here instead of beside OUT.amc")
    convert.add_argument("--rotation-order", type=_rotation_order, metavar="ORDER",
                         help="re-express every rotation in this order, e.g. ZXY")
    convert.add_argument("--precision", type=_precision, default=6, help="decimals written, 0 to 17 (default 6)")
    _add_skeleton_option(convert)
    convert.add_argument("--likelihood-threshold", type=float, default=0.9, metavar="P",
                         help="2D labels below this likelihood count as absent (default 0.9)")
    convert.add_argument("--fps", type=float, default=30.0, help="frame rate of 2D labels (default 30)")
    convert.add_argument("--scale", type=float, metavar="PX",
                         help="2D labels or project: pixels per unit of bone length (default: the project's, else fitted)")
    convert.add_argument("--side-on-frame", type=int, metavar="N",
                         help="2D labels or project: a frame (from 0) where the animal is side-on")
    convert.add_argument("--fov", type=float, metavar="DEGREES",
                         help="pinhole camera with this horizontal field of view (default: orthographic)")
    convert.add_argument("--image-size", type=_image_size, metavar="WxH",
                         help="size of the labelled images (needed with --fov for 2D labels; a project reads its frames)")
    convert.add_argument("--elevation", type=float, metavar="DEGREES",
                         help="camera angle above the subject (default: estimated from the clip)")
    convert.add_argument("--report", metavar="FILE.json", help="write what the reconstruction decided to FILE.json")
    convert.add_argument("--refine", action=argparse.BooleanOptionalAction, default=None,
                         help="refine the whole clip by least squares after the depth signs: fits the scale and "
                              "solves the signs again on its bones (default: the project's setting, else on; "
                              "always on with --fov)")
    convert.add_argument("--smoothing", type=int, default=None, metavar="FRAMES",
                         help="2D labels or project: moving-average window over frames before reconstruction "
                              "(default: the project's, else 0: off)")
    convert.add_argument("--stabilize", action=argparse.BooleanOptionalAction, default=None,
                         help="take the hand-held camera's motion out of the 2D points before reconstruction "
                              "(a project: default from its setting, automatic; 2D labels: needs --video)")
    convert.add_argument("--video", metavar="VIDEO", help="2D labels: the video they came from; each row's index is its frame number")
    _add_dataset_options(convert)
    convert.set_defaults(handler=cmd_convert)

    stabilize = commands.add_parser("stabilize", help="write the camera's own motion per frame of a video (CSV), from its background")
    stabilize.add_argument("video", metavar="VIDEO")
    stabilize.add_argument("-o", "--output", required=True, metavar="OUT", help="camera.csv (columns: see docs/stabilize.md)")
    stabilize.add_argument("--model", choices=["similarity", "homography", "rotation"], default="similarity",
                           help="similarity (default), homography (a camera moving through a flat scene), "
                                "rotation (a turning pinhole camera; needs --fov)")
    stabilize.add_argument("--fov", type=float, metavar="DEGREES", help="the lens's horizontal field of view, for --model rotation")
    stabilize.add_argument("--start", type=_frame_index, metavar="S", help="first frame, 0-based (default 0)")
    stabilize.add_argument("--end", type=_frame_index, metavar="E", help="stop before this 0-based frame (default: the end)")
    stabilize.add_argument("--labels", metavar="CSV", help="DeepLabCut CSV of the subject: its points are kept out of the background")
    stabilize.add_argument("--exclude", type=_rectangle, action="append", metavar="X,Y,W,H",
                           help="a rectangle (source pixels) kept out of the background on every frame; may repeat")
    stabilize.set_defaults(handler=cmd_stabilize)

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
    annotate.add_argument("--read-only", action="store_true", help="look without changing anything (another session may hold the project)")
    add_bandwidth_option(annotate)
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
    markup.add_argument("--read-only", action="store_true", help="look without changing anything (another session may hold the project)")
    add_bandwidth_option(markup)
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
