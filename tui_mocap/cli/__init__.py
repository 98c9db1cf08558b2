"""Command line: ``tui-mocap COMMAND ...``.

The parser is in :mod:`.parser`; the commands, a few lines each over the core, are grouped
by what they work on: motion files (:mod:`.motion_commands`, :mod:`.convert_commands`,
:mod:`.dataset_commands`), reconstruction (:mod:`.reconstruction_commands`), footage
(:mod:`.footage_commands`) and the screens (:mod:`.screen_commands`, the only ones that load
Textual, when they run). Exit codes and error printing are in :mod:`.output`.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

from .output import EXIT_USAGE, run_reporting_errors
from .parser import build_parser

TYPE_CHECKING = False  # type checkers read this as True
if TYPE_CHECKING:
    import argparse


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    return run_reporting_errors(handler, args)


__all__ = ["build_parser", "main"]
