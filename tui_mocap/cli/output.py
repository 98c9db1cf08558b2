"""What every command shares: exit codes, the usage error, writing to a file or standard
output, warnings and located errors on standard error, and the progress bar.

Exit codes: 0 ok, 1 invalid input (``path:line:col: error: ...`` on stderr, ``path: error: ...``
for a whole file), 2 usage.
The writers and the progress bar are imported on use: ``--version``, ``--help`` and a
mistyped option load neither (they cost more than the rest of the start-up).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from ..errors import MotionFileError

TYPE_CHECKING = False  # type checkers read this as True
if TYPE_CHECKING:
    from ..progress import ProgressBar

EXIT_OK, EXIT_INVALID, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(Exception):
    """Arguments that parse but make no sense together."""


def run_reporting_errors(handler: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Run a command; what goes wrong is one line on standard error and an exit code, never
    a traceback."""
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
        return EXIT_INTERRUPTED
    except OSError as error:
        print(os_error_line(error, f"tui-mocap {args.command}"), file=sys.stderr)
        return EXIT_INVALID
    except Exception as error:  # a bug of ours: still no traceback for the user
        print(f"tui-mocap {args.command}: internal error: {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_INVALID


def os_error_line(error: OSError, fallback: str) -> str:
    """``path: error: reason`` for an error of the operating system about a whole file (no
    made-up ``:0:0:`` position); ``fallback`` stands for the path when the error names none.

    >>> os_error_line(PermissionError(13, "Permission denied", "out/walk.bvh"), "tui-mocap convert")
    'out/walk.bvh: error: Permission denied'
    >>> os_error_line(OSError(28, "No space left on device"), "tui-mocap convert")
    'tui-mocap convert: error: No space left on device'
    """
    return f"{error.filename or fallback}: error: {error.strerror or error}"


def refuse_folder(output: str | None, *inputs: str | None) -> None:
    """An output that names a folder, a device or an input is refused before any reading or
    drawing; naming an input is a usage error (the command line is wrong, not a file)."""
    from ..write_targets import STANDARD_OUTPUT, refuse_unsafe_output, same_file

    if output is not None and output != STANDARD_OUTPUT:
        for given in inputs:
            if given is not None and same_file(output, given):
                shown = "" if os.path.abspath(output) == os.path.abspath(given) else f" ({given})"
                raise UsageError(f"-o {output} is an input of this command{shown}; write to another name")
    refuse_unsafe_output(output, inputs)


def refuse_shared_outputs(outputs: Sequence[tuple[str, str | None]]) -> None:
    """A usage error, before anything is read or written, when two outputs of one command
    name one file (after following links and ``..``): the second would replace the first.
    ``outputs`` are ``(how the user named it, path)`` pairs; None and ``-`` (standard output)
    are skipped.

    >>> refuse_shared_outputs([("-o y.amc", "y.amc"), ("--skeleton-out y.asf", "y.asf"), ("--report", None)])
    >>> refuse_shared_outputs([("-o y.amc", "y.amc"), ("--skeleton-out sub/../y.amc", "sub/../y.amc")])
    Traceback (most recent call last):
    ...
    tui_mocap.cli.output.UsageError: -o y.amc and --skeleton-out sub/../y.amc are the same file: give each output a name of its own
    """
    seen: list[tuple[str, str, str]] = []  # (how it was named, path, resolved)
    for named, path in outputs:
        if path is None or path == "-":
            continue
        here = os.path.realpath(path)
        for other_named, other_path, other in seen:
            if here == other or _same_existing_file(path, other_path):
                raise UsageError(f"{other_named} and {named} are the same file: give each output a name of its own")
        seen.append((named, path, here))


def _same_existing_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)  # hard links too
    except OSError:
        return False


def write_output(text: str, output: str | None) -> None:
    """``text`` to standard output (no output, or ``-``) or atomically to the file named."""
    if output in (None, "-"):
        sys.stdout.write(text)
    else:
        from ..atomic import atomic_write_text

        atomic_write_text(Path(output), text)


def warn(path: object, messages: Sequence[str]) -> None:
    """Each message as ``path: warning: ...`` on standard error."""
    for message in messages:
        print(f"{path}: warning: {message}", file=sys.stderr)


def print_warnings(messages: Sequence[str]) -> None:
    """Each message as ``warning: ...`` on standard error (warnings about what was read, not where)."""
    for message in messages:
        print(f"warning: {message}", file=sys.stderr)


def terminal_progress() -> ProgressBar | None:
    """A progress bar on standard error when it is a terminal, else None."""
    if not sys.stderr.isatty():
        return None
    from ..progress import ProgressBar

    return ProgressBar()
