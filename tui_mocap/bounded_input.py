"""Input that may be hostile: regular files only, a size cap, JSON with bounded nesting and numbers.

Every reader and loader opens its file through :func:`read_regular_file`, so a fifo, a
device or a folder is refused with a message instead of blocking or reading /dev/zero
until memory runs out; the file's size is checked before a byte is read.
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import MotionFileError

# Sixteen times the largest mocap file we know of (LAFAN1, 63 MB) fits with room to spare.
DEFAULT_MAX_INPUT_BYTES = 2 * 1024**3
MAX_INPUT_BYTES_VARIABLE = "TUI_MOCAP_MAX_INPUT_BYTES"
MAX_JSON_DEPTH = 64
MAX_JSON_NUMBER_DIGITS = 40
_READ_CHUNK = 1 << 20


def max_input_bytes() -> int:
    """The size cap for one input file (``TUI_MOCAP_MAX_INPUT_BYTES`` overrides the default)."""
    text = os.environ.get(MAX_INPUT_BYTES_VARIABLE, "")
    return int(text) if re.fullmatch(r"[0-9]{1,18}", text) else DEFAULT_MAX_INPUT_BYTES


def human_size(size: int) -> str:
    """``size`` bytes for a message.

    >>> human_size(2 * 1024**3), human_size(3_500_000), human_size(12)
    ('2 GiB', '3.3 MiB', '12 bytes')
    """
    for unit, scale in (("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if size >= scale:
            return f"{size / scale:.1f}".removesuffix(".0") + f" {unit}"
    return f"{size} bytes"


# Each kind of file that is not a regular one: how a reader's message names it, and the
# shorter name a writer's refusal uses.
_SPECIAL_KINDS = (
    (stat.S_ISDIR, "a folder", "a folder"),
    (stat.S_ISFIFO, "a named pipe (fifo)", "a fifo"),
    (stat.S_ISCHR, "a character device", "a device"),
    (stat.S_ISBLK, "a block device", "a device"),
    (stat.S_ISSOCK, "a socket", "a socket"),
)


def special_file_kind(mode: int, short: bool = False) -> str | None:
    """What a non-regular file is, for a message; None for a regular file. ``short`` gives
    the plainer name used when an output is refused.

    >>> special_file_kind(stat.S_IFIFO), special_file_kind(stat.S_IFREG) is None
    ('a named pipe (fifo)', True)
    >>> special_file_kind(stat.S_IFCHR, short=True), special_file_kind(stat.S_IFIFO, short=True)
    ('a device', 'a fifo')
    """
    if stat.S_ISREG(mode):
        return None
    for is_kind, name, short_name in _SPECIAL_KINDS:
        if is_kind(mode):
            return short_name if short else name
    return "not a regular file"


def regular_file_problem(path: str | Path, what: str = "file") -> str | None:
    """Why ``path`` cannot be read as an input file (missing, special, too large), or None.

    Only ``stat`` is called: nothing here can block on a fifo or a device.
    """
    try:
        status = os.stat(path)
    except FileNotFoundError:
        return "is a symbolic link to nothing" if os.path.islink(path) else "no such file"
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "is a loop of symbolic links"
        return f"cannot read {what}: {exc.strerror or exc}"
    return _status_problem(status, what)


def _status_problem(status: os.stat_result, what: str) -> str | None:
    kind = special_file_kind(status.st_mode)
    if kind is not None:
        return f"is {kind}, not a {what}: only regular files are read"
    limit = max_input_bytes()
    if status.st_size > limit:
        return (f"is {human_size(status.st_size)}, over the {human_size(limit)} limit for an input file "
                f"(set {MAX_INPUT_BYTES_VARIABLE} to raise it)")
    return None


def read_regular_file(path: str | Path, error: type[MotionFileError] = MotionFileError, what: str = "file") -> bytes:
    """The bytes of a regular file no larger than :func:`max_input_bytes`; else ``error`` says why.

    The path is checked with ``stat`` first and the open descriptor again with ``fstat``
    (the path may be swapped in between); opening with ``O_NONBLOCK`` means even a fifo
    slipped in at that moment cannot block.
    """
    with open_regular_file(path, error, what) as read:
        first = read(read.bytes_left())
        more = read(1)
        if not more:
            return first
        # The file grew while being read (or reports no size, as /proc files do): go on in
        # chunks, never past the cap.
        parts = [first, more]
        while chunk := read(_READ_CHUNK):
            parts.append(chunk)
        return b"".join(parts)


class CappedReader:
    """``read(n)`` on an open regular file that refuses to go past :func:`max_input_bytes`;
    ``bytes_left()`` is what the file's size says remains."""

    def __init__(self, stream, size: int, path: str | Path, error: type[MotionFileError], what: str) -> None:
        self._stream, self._size, self._path, self._error, self._what = stream, size, path, error, what
        self._limit = max_input_bytes()
        self._total = 0

    def __call__(self, count: int) -> bytes:
        try:
            data = self._stream.read(count)
        except OSError as exc:
            raise self._error(self._path, 0, 0, f"cannot read {self._what}: {exc.strerror or exc}") from None
        self._total += len(data)
        if self._total > self._limit:
            raise self._error(self._path, 0, 0, f"is over the {human_size(self._limit)} limit for an input file (it held more than its size said)")
        return data

    def bytes_left(self) -> int:
        return max(self._size - self._total, 0)


@contextmanager
def open_regular_file(path: str | Path, error: type[MotionFileError] = MotionFileError, what: str = "file") -> Iterator[CappedReader]:
    """A :class:`CappedReader` of a regular file no larger than :func:`max_input_bytes`, with the
    checks of :func:`read_regular_file`: for readers that go through a file a block at a time."""
    problem = regular_file_problem(path, what)
    if problem is not None:
        raise error(path, 0, 0, problem)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        descriptor = os.open(path, flags)
    except OSError as exc:
        raise error(path, 0, 0, f"cannot read {what}: {exc.strerror or exc}") from None
    try:
        stream = os.fdopen(descriptor, "rb", closefd=True)
    except OSError as exc:
        os.close(descriptor)
        raise error(path, 0, 0, f"cannot read {what}: {exc.strerror or exc}") from None
    with stream:
        try:
            status = os.fstat(stream.fileno())
        except OSError as exc:
            raise error(path, 0, 0, f"cannot read {what}: {exc.strerror or exc}") from None
        problem = _status_problem(status, what)
        if problem is not None:
            raise error(path, 0, 0, problem)
        yield CappedReader(stream, status.st_size, path, error, what)


# ---------------------------------------------------------------- JSON

# A string as one run of plain characters between escapes (not one alternation per character:
# a 5 MB string took 3.5 s that way, 0.15 s this way); then any bracket.
_JSON_STRUCTURE = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"?|[\[\]{}]', re.DOTALL)


class JsonInputError(ValueError):
    """JSON that parses but holds what no loader accepts; ``offset`` is where, ``message`` why."""

    def __init__(self, offset: int, message: str, literal: str = "") -> None:
        super().__init__(message)
        self.offset = offset
        self.message = message
        self.literal = literal


def json_nesting_problem(text: str, max_depth: int = MAX_JSON_DEPTH) -> JsonInputError | None:
    """Where ``text`` nests deeper than ``max_depth`` (``json.loads`` would hit the recursion limit).

    >>> json_nesting_problem('[[["]]]]]"]]]', 3) is None
    True
    >>> json_nesting_problem('{"a": [[[1]]]}', 3).offset
    8
    """
    depth = 0
    for match in _JSON_STRUCTURE.finditer(text):
        token = match.group()
        if token in "[{":
            depth += 1
            if depth > max_depth:
                return JsonInputError(match.start(), f"JSON nested more than {max_depth} levels deep")
        elif token in "]}":
            depth -= 1
    return None


def _refuse_constant(text: str) -> float:
    raise JsonInputError(-1, f"{text} is not a finite number", text)


def _bounded_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_JSON_NUMBER_DIGITS:
        raise JsonInputError(-1, f"a number of {digits} digits (at most {MAX_JSON_NUMBER_DIGITS} are read)", text)
    return int(text)


def _bounded_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise JsonInputError(-1, f"the number {text[:40]} is out of range", text)
    return value


def loads_bounded_json(text: str, allow_non_finite: bool = False) -> object:
    """``json.loads`` that cannot raise RecursionError or a plain ValueError on hostile input:
    nesting, digit counts and finiteness are checked first or by the parser's hooks; every
    refusal is a :class:`json.JSONDecodeError` (malformed) or a :class:`JsonInputError`.
    ``allow_non_finite`` keeps Python's ``NaN``/``Infinity`` (our own project files may hold them).

    >>> loads_bounded_json('{"length": 1.5}')
    {'length': 1.5}
    >>> loads_bounded_json('[1, 1e999]')
    Traceback (most recent call last):
    ...
    tui_mocap.bounded_input.JsonInputError: the number 1e999 is out of range
    """
    problem = json_nesting_problem(text)
    if problem is not None:
        raise problem
    try:
        return json.loads(text, parse_constant=float if allow_non_finite else _refuse_constant, parse_int=_bounded_int,
                          parse_float=float if allow_non_finite else _bounded_float)
    except JsonInputError as error:
        # The hooks are not told where they are: the literal's first occurrence is close enough.
        error.offset = max(text.find(error.literal), 0)
        raise
    except RecursionError:
        raise JsonInputError(0, f"JSON nested more than {MAX_JSON_DEPTH} levels deep") from None
