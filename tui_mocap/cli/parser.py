"""The ``tui-mocap`` argument parser: every command, its options and their ``--help``.

A command's function is named by its module here and imported when the command runs, so
``--version``, ``--help`` and a usage error load no reader, numpy or screen.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable
from functools import partial

from .. import __version__
from ..bandwidth_setting import add_bandwidth_option
from .output import EXIT_USAGE


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 on usage errors, as we want
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _run_command(module: str, function: str, args: argparse.Namespace) -> int:
    return getattr(importlib.import_module(f"{__package__}.{module}"), function)(args)


def _command(module: str, function: str) -> Callable[[argparse.Namespace], int]:
    """``tui_mocap.cli.module.function``, imported when the command runs; a partial, not a
    closure, since a dataset run sends the parsed arguments to worker processes."""
    return partial(_run_command, module, function)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="tui-mocap", description="Markerless motion capture and motion playback in the terminal.")
    parser.add_argument("--version", action="version", version=f"tui-mocap {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    info = commands.add_parser("info", help="describe a motion file")
    info.add_argument("file", nargs="?")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.add_argument("--demo", action="store_true", help="describe the bundled procedural horse")
    _add_skeleton_option(info)
    info.set_defaults(handler=_command("motion_commands", "cmd_info"))

    pos = commands.add_parser("positions", help="world positions of every joint")
    pos.add_argument("file")
    pos.add_argument("--frames", metavar="START:STOP", help="0-based frame range, STOP exclusive")
    pos.add_argument("--format", choices=["json", "csv"], default="json")
    pos.add_argument("-o", "--output", metavar="OUT", help="write here instead of standard output")
    _add_skeleton_option(pos)
    pos.set_defaults(handler=_command("motion_commands", "cmd_positions"))

    convert = commands.add_parser("convert", help="re-write a motion file (e.g. to BVH), or every file of folders")
    convert.add_argument("inputs", nargs="+", metavar="PATH",
                         help="a motion file, project folder or 2D labels; or several files and folders "
                              "(searched recursively for motion files and DeepLabCut CSVs), whose outputs go into "
                              "the -o folder")
    convert.add_argument("-o", "--output", required=True, metavar="OUT",
                         help="OUT.bvh, OUT.asf or OUT.amc (with OUT.asf beside it), OUT.glb or OUT.gltf (with OUT.bin "
                              "beside it); - writes BVH to standard output; "
                              "a folder when PATH is a folder, several files, or --format is given")
    convert.add_argument("--format", choices=["bvh", "asf", "amc", "glb", "gltf"],
                         help="what to write into the -o folder, keeping the layout of the input folders (default bvh)")
    convert.add_argument("--channels", choices=["portable", "exact"], default="portable",
                         help="BVH: portable (default) gives every joint 3 rotation channels so every importer reads it; "
                              "exact keeps the source's channels")
    convert.add_argument("--force", action="store_true",
                         help="AMC: replace an existing .asf beside OUT.amc that differs (it may serve other takes)")
    convert.add_argument("--skeleton-out", metavar="FILE.asf", help="AMC: write the skeleton here instead of beside OUT.amc")
    convert.add_argument("--rotation-order", type=_rotation_order, metavar="ORDER",
                         help="re-express every rotation in this order, e.g. ZXY")
    convert.add_argument("--units", metavar="UNIT",
                         help="glTF: the length unit of the input, scaled to glTF's metres: m, cm (default), mm, inch, ft, "
                              "or metres per unit (CMU's ASF/AMC: 0.056444); axes are kept (Y up, as glTF)")
    convert.add_argument("--precision", type=_precision, default=6, help="decimals written, 0 to 17 (default 6)")
    _add_skeleton_option(convert)
    convert.add_argument("--likelihood-threshold", type=float, default=0.9, metavar="P",
                         help="2D labels below this likelihood count as absent (default 0.9)")
    convert.add_argument("--fps", type=float, help="frame rate of the video 2D labels came from (default 30)")
    convert.add_argument("--scale", type=float, metavar="PX",
                         help="2D labels or project: pixels per unit of bone length (default: the project's, else fitted)")
    convert.add_argument("--side-on-frame", type=int, metavar="N",
                         help="2D labels or project: a frame (from 0) where the animal is side-on; of a project, "
                              "source frame N (the frame numbers of project.json), which must be grabbed")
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
                         help="2D labels or project: centred moving-average window over frames before reconstruction, "
                              "0 (off) or odd, up to 1001 (default: the project's, else 0)")
    convert.add_argument("--stabilize", action=argparse.BooleanOptionalAction, default=None,
                         help="take the hand-held camera's motion out of the 2D points before reconstruction "
                              "(a project: default from its setting, automatic; 2D labels: needs --video)")
    convert.add_argument("--video", metavar="VIDEO", help="2D labels: the video they came from; each row's index is its frame number")
    _add_dataset_options(convert)
    convert.set_defaults(handler=_command("convert_commands", "cmd_convert"))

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
    stabilize.set_defaults(handler=_command("footage_commands", "cmd_stabilize"))

    export = commands.add_parser("export", help="write a project's 2D mark-up for other tools")
    export.add_argument("project", metavar="PROJECT", help="a NAME.mocap project folder")
    export.add_argument("--format", choices=["dlc-csv"], required=True, help="dlc-csv: DeepLabCut's CSV layout")
    export.add_argument("-o", "--output", required=True, metavar="OUT")
    export.add_argument("--scorer", default="tui-mocap", help="the scorer name in the header (default tui-mocap)")
    export.set_defaults(handler=_command("reconstruction_commands", "cmd_export"))

    validate = commands.add_parser("validate", help="check motion files or folders of them: one line per file")
    validate.add_argument("files", nargs="+", metavar="PATH", help="motion files, or folders searched recursively by extension")
    _add_skeleton_option(validate)
    _add_dataset_options(validate)
    validate.set_defaults(handler=_command("dataset_commands", "cmd_validate"))

    extract = commands.add_parser("extract", help="grab frames of a video into a project folder, without the UI")
    extract.add_argument("video", metavar="VIDEO", help="video file or folder of images")
    extract.add_argument("-o", "--output", metavar="DIR", required=True, help="project folder, e.g. horse.mocap")
    extract.add_argument("--start", type=_frame_index, metavar="S", help="first frame, 0-based (default 0)")
    extract.add_argument("--end", type=_frame_index, metavar="E", help="stop before this 0-based frame (default: the end)")
    choice = extract.add_mutually_exclusive_group()
    choice.add_argument("--step", type=_positive, metavar="K", help="every K-th frame (default 1: every frame)")
    choice.add_argument("--count", type=_positive, metavar="N", help="N frames, see --method")
    extract.add_argument("--method", choices=["uniform", "kmeans"], help="spread N uniformly (default) or pick them by k-means for variety")
    extract.set_defaults(handler=_command("footage_commands", "cmd_extract"))

    annotate = commands.add_parser("annotate", help="watch footage, grab frames, edit the sequence (opens the capture screen)")
    annotate.add_argument("source", metavar="SOURCE", help="video file, folder of images, or an existing project folder to resume")
    annotate.add_argument("-o", "--project", metavar="DIR", help="project folder (default: NAME.mocap in the working folder)")
    annotate.add_argument("--read-only", action="store_true", help="look without changing anything (another session may hold the project)")
    add_bandwidth_option(annotate)
    annotate.set_defaults(handler=_command("screen_commands", "cmd_annotate"))

    renderers = ["braille", "ascii", "matplotlib"]
    play = commands.add_parser("play", help="play a motion file as a 3D skeleton (no FILE: the demo)")
    play.add_argument("file", nargs="?")
    play.add_argument("--renderer", choices=renderers, default="braille", help="how the 3D view is drawn")
    _add_skeleton_option(play)
    play.set_defaults(handler=_command("screen_commands", "cmd_play"))

    demo = commands.add_parser("demo", help="play the bundled procedural trotting horse")
    demo.add_argument("--renderer", choices=renderers, default="braille", help="how the 3D view is drawn")
    demo.set_defaults(handler=_command("screen_commands", "cmd_play"), file=None)

    render = commands.add_parser("render", help="draw a motion to PNG, GIF or MP4 with matplotlib")
    render.add_argument("file", nargs="?", help="a motion file (a project folder with --overlay)")
    render.add_argument("--demo", action="store_true", help="render the bundled procedural horse")
    render.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.png (first frame), OUT.gif or OUT.mp4")
    render.add_argument("--frames", metavar="START:STOP", help="0-based frame range, STOP exclusive")
    render.add_argument("--view", choices=["front", "side", "top"], default="front")
    render.add_argument("--size", default="640x480", metavar="WxH", help="pixels (default 640x480)")
    render.add_argument("--overlay", action="store_true",
                        help="FILE is a project: draw its reconstruction over the grabbed frames (a contact sheet for .png)")
    _add_skeleton_option(render)
    render.set_defaults(handler=_command("screen_commands", "cmd_render"))

    markup = commands.add_parser("markup", help="mark up the skeleton on a project's frames and write BVH (the mark-up screen)")
    markup.add_argument("project", metavar="PROJECT", help="a NAME.mocap project folder with grabbed frames")
    markup.add_argument("--read-only", action="store_true", help="look without changing anything (another session may hold the project)")
    add_bandwidth_option(markup)
    markup.set_defaults(handler=_command("screen_commands", "cmd_markup"))

    prelabel = commands.add_parser("prelabel", help="learn from the frames labelled by hand and pre-label the others")
    prelabel.add_argument("target", metavar="PROJECT|LABELS.csv", help="a project folder, or a DeepLabCut labelled-data CSV")
    prelabel.add_argument("-o", "--output", metavar="PREDICTED.csv", help="CSV: where the DeepLabCut CSV of predictions goes")
    prelabel.add_argument("--images", metavar="DIR", help="CSV: also predict every image of this folder")
    prelabel.add_argument("--frames", metavar="RANGE", help="project: pre-label only frames START-END (from 1)")
    prelabel.add_argument("--suggest-frames", type=_positive, default=5, metavar="K",
                          help="list the K frames to label next, least sure first (default 5)")
    prelabel.add_argument("--method", choices=("auto", "network", "patches"), default="auto",
                          help="the learner: the convolutional network (needs the learn extra), the patch matcher, "
                               "or auto, the network when PyTorch is installed (default)")
    prelabel.set_defaults(handler=_command("prelabel_commands", "cmd_prelabel"))
    return parser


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


def _rectangle(text: str) -> tuple[float, float, float, float]:
    try:
        x, y, w, h = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,W,H in source pixels, got {text!r}") from None
    if not (w > 0 and h > 0):
        raise argparse.ArgumentTypeError(f"width and height must be positive, got {text!r}")
    return x, y, w, h
