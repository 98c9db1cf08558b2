"""Where a command may write: never over a device, a folder or one of its own inputs.

``-o -`` means standard output and is always allowed. Everything else must be, or become,
a regular file that is not one of the files being read (compared by identity, so a hard
link or a symbolic link to the input is caught too).
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from .atomic import NotAFileError, refuse_special
from .errors import MotionFileError

STANDARD_OUTPUT = "-"


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name one existing file.

    >>> same_file(__file__, __file__), same_file(__file__, "/no/such/file")
    (True, False)
    """
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def refuse_unsafe_output(output: str | Path | None, inputs: Iterable[str | Path | None] = ()) -> None:
    """Raise :class:`MotionFileError` if writing ``output`` would replace a device, a fifo,
    a folder or one of ``inputs``; ``None`` and ``-`` (standard output) pass."""
    if output is None or str(output) == STANDARD_OUTPUT:
        return
    try:
        refuse_special(Path(output))
    except NotAFileError as error:
        hint = "; -o - writes to standard output" if "device" in str(error.strerror) else ""
        raise MotionFileError(output, 0, 0, f"{error.strerror}{hint}") from None
    for given in inputs:
        if given is not None and same_file(output, given):
            raise MotionFileError(output, 0, 0, "is an input of this command; write to another name",
                                  expected="an output that is not the file being read")
