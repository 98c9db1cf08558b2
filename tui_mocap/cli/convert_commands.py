"""``convert``: one input (a motion file, a project folder or 2D labels, read by
:func:`.reconstruction_commands.load_for_convert`) written as BVH, ASF or AMC; or every
motion file and DeepLabCut labels file of folders written under the ``-o`` folder with the
same layout."""

from __future__ import annotations

import argparse
import json
import os
import sys
from functools import partial
from pathlib import Path

from ..atomic import atomic_write_text
from ..datasets import FileTask, find_motion_files, plan_outputs
from ..datasets.labels import LABELS_EXTENSION, job_skeleton, keeps_found_file
from ..errors import MotionFileError
from ..formats import TAKES_SKELETON as FORMAT_TAKES_SKELETON
from ..formats import WRITERS
from ..formats.bvh import format_bvh
from ..formats.portable import with_channel_layout, writing_notes
from ..motion import Motion
from ..motion_files import motion_extensions, save
from ..reorder import with_rotation_order
from .dataset_commands import run_files
from .output import EXIT_OK, UsageError, print_warnings, refuse_folder, refuse_shared_outputs
from .reconstruction_commands import is_project, load_for_convert


def convert_inputs(args: argparse.Namespace) -> list[str]:
    """The files ``convert`` reads: the input, and its skeleton (given, or an .amc's .asf)."""
    inputs = [args.input] + ([args.skeleton] if args.skeleton else [])
    if not args.skeleton and Path(args.input).suffix.lower() == ".amc":
        from ..formats.amc import find_skeleton  # the Acclaim readers load only for Acclaim files

        try:
            inputs.append(str(find_skeleton(Path(args.input))))
        except MotionFileError:
            pass  # reading the input says so, with the reason
    return inputs


def convert_outputs(args: argparse.Namespace) -> list[tuple[str, str | None]]:
    """Every file ``convert`` writes, with the option that names it: an .amc output's
    skeleton goes beside it unless ``--skeleton-out`` says where."""
    report = getattr(args, "report", None)
    outputs = [(f"-o {args.output}", args.output), (f"--report {report}", report)]
    if args.skeleton_out:
        outputs.append((f"--skeleton-out {args.skeleton_out}", args.skeleton_out))
    elif args.output != "-" and Path(args.output).suffix.lower() == ".amc":
        beside = str(Path(args.output).with_suffix(".asf"))
        outputs.append((f"the skeleton {beside} written beside {args.output}", beside))
    if args.output != "-" and Path(args.output).suffix.lower() == ".gltf":
        buffer = str(Path(args.output).with_suffix(".bin"))  # formats.gltf.buffer_path, without loading pygltflib
        outputs.append((f"the buffer {buffer} written beside {args.output}", buffer))
    return outputs


def convert_file(args: argparse.Namespace) -> tuple[Motion, dict | None]:
    """Read ``args.input``, write ``args.output``: all of single-file convert but its printing;
    the motion written and, for a reconstruction, its report. A dataset run calls it once per
    file, so every option of convert applies to both."""
    refuse_shared_outputs(convert_outputs(args))
    for output in (args.output, args.skeleton_out, getattr(args, "report", None)):
        if output:
            refuse_folder(output, *convert_inputs(args))
    motion, report = load_for_convert(args)
    if args.rotation_order:
        motion = with_rotation_order(motion, args.rotation_order)
    suffix = ".bvh" if args.output == "-" else Path(args.output).suffix.lower()
    if args.skeleton_out and suffix != ".amc":
        raise UsageError("--skeleton-out names the .asf written beside an .amc output")
    options: dict[str, object] = {"precision": args.precision} if suffix in (".bvh", ".asf", ".amc") else {}
    if suffix == ".bvh":
        options["channels"] = args.channels
        motion.warnings.extend(writing_notes(motion, args.channels))
    if suffix == ".amc":
        options.update(force=args.force, skeleton_out=args.skeleton_out)
    options.update(gltf_options(suffix, getattr(args, "units", None)))
    if args.output == "-":
        sys.stdout.write(format_bvh(with_channel_layout(motion, args.channels), args.precision))
    elif report_with_output(args, report):
        from ..workflows import write_bvh_and_report  # the reconstruction loads only for a reconstruction

        write_bvh_and_report(motion, args.output, report, args.report, args.precision, args.channels)
    else:
        save(motion, args.output, **options)
    return motion, report


def gltf_options(suffix: str, units: str | None) -> dict[str, object]:
    """The glTF writer's ``units``; --units with another output is a mistake to point out."""
    if suffix not in (".glb", ".gltf"):
        if units is not None:
            raise UsageError("--units gives the input's length unit for a .glb or .gltf output")
        return {}
    from ..formats.gltf import DEFAULT_UNITS, metres_per_unit  # the glTF writer loads only for glTF

    try:
        metres_per_unit(units or DEFAULT_UNITS)
    except ValueError as error:
        raise UsageError(f"--units: {error}") from None
    return {"units": units or DEFAULT_UNITS}


def report_with_output(args: argparse.Namespace, report: dict | None) -> bool:
    """A BVH file and its ``--report`` are written together: both or neither."""
    return (report is not None and bool(getattr(args, "report", None)) and args.output != "-"
            and Path(args.output).suffix.lower() == ".bvh")


def cmd_convert(args: argparse.Namespace) -> int:
    args.input = args.inputs[0]
    if converts_a_dataset(args):
        if args.report:
            raise UsageError("--report describes one reconstruction: give one project or 2D labels file")
        return convert_dataset(args)
    if args.json:
        task = FileTask(Path(args.input), Path(Path(args.input).name), Path(args.output))
        return run_files(args, [task], partial(convert_job, args), dataset=False)
    motion, report = convert_file(args)
    print_warnings(motion.warnings)
    if args.skeleton_out:
        tell_where_the_skeleton_is(Path(args.output), Path(args.skeleton_out))
    if report is not None:
        from ..reconstruction.report import report_lines  # the reconstruction loads only for a reconstruction

        for line in report_lines(report):
            print(line)
        if args.report and not report_with_output(args, report):
            atomic_write_text(Path(args.report), json.dumps(report, indent=1) + "\n")
    elif args.report:
        raise UsageError("--report describes a reconstruction: give a project or 2D labels")
    return EXIT_OK


def tell_where_the_skeleton_is(amc: Path, skeleton: Path) -> None:
    """A note when the .asf written is not the one an .amc reader would find beside it."""
    from ..formats.amc import find_skeleton  # the Acclaim readers load only for Acclaim files

    try:
        found = find_skeleton(amc)
    except MotionFileError:
        found = None
    if found is None or not os.path.samefile(found, skeleton):
        print(f"note: {amc} reads with --skeleton {skeleton}", file=sys.stderr)


def convert_job(args: argparse.Namespace, task: FileTask) -> Motion:
    """One file of a dataset run: convert's options, this file's input and output."""
    one = argparse.Namespace(**vars(args))
    one.input, one.output = str(task.source), str(task.target)
    try:
        one.skeleton = job_skeleton(task.source, args.skeleton, FORMAT_TAKES_SKELETON)  # for .amc and labels files
        return convert_file(one)[0]
    except UsageError as error:
        raise MotionFileError(task.source, 0, 0, str(error)) from None


def converts_a_dataset(args: argparse.Namespace) -> bool:
    """Several inputs, a folder (other than a project), or --format: -o is then a folder."""
    return (len(args.inputs) > 1 or args.format is not None
            or any(Path(p).is_dir() and not is_project(p) for p in args.inputs))


def convert_dataset(args: argparse.Namespace) -> int:
    out = Path(args.output)
    if args.output == "-" or (out.exists() and not out.is_dir()):
        raise UsageError(f"-o {args.output}: converting folders or several files writes into a folder, not a file")
    if not out.exists() and out.suffix.lower() in WRITERS:
        raise UsageError(f"-o {args.output} looks like a file: give the folder to write into, and --format for the files in it")
    found = find_motion_files(args.inputs, [*motion_extensions(standalone=True), LABELS_EXTENSION], args.skeleton,
                              skip=[out], accept=keeps_found_file)
    tasks = plan_outputs(found, out, f".{args.format or 'bvh'}")
    out.mkdir(parents=True, exist_ok=True)
    return run_files(args, tasks, partial(convert_job, args), dataset=True)
