"""Commands that read one motion file: ``info`` and ``positions``; and how every command
opens its motion file (the demo horse, ``--skeleton`` for the readers that take one)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..motion import FrameRangeError, Motion, motion_summary, parse_frame_range
from ..motion_files import TAKES_SKELETON, load
from ..wording import counted
from .output import EXIT_OK, UsageError, print_warnings, refuse_folder, write_output

DEMO_HELP = "give a FILE, or --demo for the bundled procedural horse"


def load_options(path: str, args: argparse.Namespace | None) -> dict[str, object]:
    """The reader's options from the command line: ``--skeleton`` for a file that takes one."""
    skeleton = getattr(args, "skeleton", None) if args is not None else None
    if skeleton and Path(path).suffix.lower() in TAKES_SKELETON:
        return {"skeleton": Path(skeleton)}
    if skeleton and getattr(args, "command", None) != "validate":  # validate may mix .amc files with others
        raise UsageError(f"--skeleton applies only to {', '.join(sorted(TAKES_SKELETON))} files, not {path}")
    return {}


def load_motion(path: str | None, args: argparse.Namespace | None = None) -> Motion:
    """The motion file at ``path``, or the procedural horse when there is none."""
    if path is None:
        from ..synthetic import trotting_horse  # the demo only

        return trotting_horse()
    return load(path, **load_options(path, args))


def frames_option(text: str, frame_count: int) -> slice:
    """``--frames START:STOP`` of a motion."""
    try:
        return parse_frame_range(text, frame_count)
    except FrameRangeError as error:
        raise UsageError(f"--frames {error}") from None


def info_lines(label: str, summary: dict, depths: list[int]) -> list[str]:
    """``info``'s text: the file's format and timing, then its joints indented by depth."""
    lines = [
        f"{label}: {summary['format'].upper()}",
        f"  frames      {summary['frames']}",
        f"  frame time  {summary['frame_time']:.6g} s ({summary['fps']:.4g} fps)",
        f"  duration    {summary['duration']:.3f} s",
        f"  joints      {summary['joint_count']} ({counted(summary['channel_count'], 'channel')}, "
        f"{counted(len(summary['end_sites']), 'End Site')})",
    ]
    for joint, level in zip(summary["joints"], depths):
        offset = " ".join(f"{v:g}" for v in joint["offset"])
        channels = " ".join(joint["channels"]) or "-"
        lines.append(f"  {'  ' * int(level)}{joint['name']}  offset ({offset})  channels {channels}")
    for site in summary["end_sites"]:
        lines.append(f"  End Site of {site['parent']}  offset ({' '.join(f'{v:g}' for v in site['offset'])})")
    return lines


def cmd_info(args: argparse.Namespace) -> int:
    if args.file is None and not args.demo:
        raise UsageError(DEMO_HELP)
    motion = load_motion(None if args.demo else args.file, args)
    summary = motion_summary(motion)
    if args.json:
        print(json.dumps(summary, indent=2, ensure_ascii=False))
        return EXIT_OK
    label = "procedural horse (--demo)" if args.demo else args.file
    print("\n".join(info_lines(label, summary, list(motion.skeleton.depth()))))
    print_warnings(summary["warnings"])
    return EXIT_OK


def cmd_positions(args: argparse.Namespace) -> int:
    # Imported here: forward kinematics costs more to import than info takes to read a file.
    from ..formats.positions import positions_csv, positions_json
    from ..kinematics import positions

    refuse_folder(args.output, args.file, args.skeleton)
    motion = load_motion(args.file, args)
    frames = frames_option(args.frames, motion.frame_count) if args.frames else slice(0, motion.frame_count)
    points = positions(motion, frames)
    names = motion.skeleton.point_names
    if args.format == "json":
        text = positions_json(names, points)
    else:
        text = positions_csv(names, points, frames.start)
    write_output(text, args.output)
    return EXIT_OK


__all__ = ["cmd_info", "cmd_positions", "frames_option", "info_lines", "load_motion", "load_options"]
