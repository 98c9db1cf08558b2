"""Number and line handling shared by the line-oriented motion formats.

Numbers are read as ASCII only (``str.isdigit`` and regex ``\\d`` accept '²' and '٣', which
``int``/``float`` or numpy then refuse or misread), whole numbers are bounded before ``int``
sees them, and values and frame times must be finite and of a sane size, so a hostile file
is refused with a located error instead of giving ``inf`` downstream.
"""

from __future__ import annotations

import math
import re
import warnings as python_warnings
from pathlib import Path

import numpy as np

from ..bounded_input import read_regular_file
from ..errors import MotionFileError

# Written so that no digit can be matched two ways: ``\d+\.?\d*`` backtracks quadratically,
# and a token of 20,000 digits followed by junk took 25 s to refuse.
FINITE_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
# Larger magnitudes are not measurements: refused, so arithmetic on them cannot overflow to inf.
MAX_ABS_VALUE = 1e12
# Counts and frame numbers: far above any real file, exact in float64 and int64 (2**64 is not).
MAX_WHOLE_NUMBER = 10**15
_WHOLE_NUMBER = re.compile(r"[0-9]+", re.ASCII)
# Longest line a token-per-value reader splits (an HTR row holds 8 numbers, an ASF hierarchy line
# a bone's children): a longer one is refused before it becomes millions of tokens.
MAX_LINE_CHARS = 1 << 20
# Formats whose every line is a name and a few values (HTR and AMC rows): 64 KiB is far beyond any.
MAX_ROW_CHARS = 1 << 16
# From a megahertz camera to one frame an hour; outside this, rates and durations are nonsense.
MIN_FRAME_TIME, MAX_FRAME_TIME = 1e-6, 3600.0
FRAME_TIME_RANGE = f"seconds from {MIN_FRAME_TIME:g} to {MAX_FRAME_TIME:g}"


def is_number(text: str) -> bool:
    """Whether ``text`` is a finite decimal number of at most :data:`MAX_ABS_VALUE`, in ASCII.

    >>> is_number("3.64024e-015"), is_number("-.5"), is_number("nan"), is_number("1,5"), is_number("1e999")
    (True, True, False, False, False)
    >>> is_number("\u0663"), is_number("1e308")
    (False, False)
    """
    return FINITE_NUMBER.fullmatch(text) is not None and abs(float(text)) <= MAX_ABS_VALUE


def describe_bad_number(text: str) -> str:
    """Why ``text`` is not accepted as a number.

    >>> describe_bad_number("inf"), describe_bad_number("1e999"), describe_bad_number("1.2.3")
    ('a non-finite value', 'a non-finite value', 'a malformed number')
    >>> describe_bad_number("-1e308")
    'a value beyond ±1e+12'
    """
    if FINITE_NUMBER.fullmatch(text) is not None:
        return "a non-finite value" if not math.isfinite(float(text)) else f"a value beyond ±{MAX_ABS_VALUE:g}"
    return "a non-finite value" if text.lower().lstrip("+-") in ("nan", "inf", "infinity") else "a malformed number"


def whole_number(text: str, maximum: int = MAX_WHOLE_NUMBER) -> int | None:
    """``text`` as a whole number written in ASCII digits, at most ``maximum``; else None.

    >>> whole_number("120"), whole_number("\u00b2"), whole_number("9" * 5000), whole_number("-1")
    (120, None, None, None)
    """
    if _WHOLE_NUMBER.fullmatch(text) is None or len(text.lstrip("0")) > len(str(maximum)):
        return None
    value = int(text)
    return value if value <= maximum else None


def whole_number_expected(maximum: int = MAX_WHOLE_NUMBER) -> str:
    """The ``expected`` text of an error about a whole number.

    >>> whole_number_expected(6)
    'a whole number 0-6 (ASCII digits)'
    """
    return f"a whole number 0-{maximum} (ASCII digits)"


def is_frame_time(seconds: float) -> bool:
    """Whether ``seconds`` is a usable time between frames.

    >>> is_frame_time(1 / 120), is_frame_time(1e-320), is_frame_time(float("inf")), is_frame_time(0.0)
    (True, False, False, False)
    """
    return MIN_FRAME_TIME <= seconds <= MAX_FRAME_TIME


def parse_frame_time(text: str) -> float | None:
    """``text`` as a frame time in seconds (see :func:`is_frame_time`), or None.

    >>> parse_frame_time(".0083333"), parse_frame_time("1e-320"), parse_frame_time("0")
    (0.0083333, None, None)
    """
    return float(text) if FINITE_NUMBER.fullmatch(text) and is_frame_time(float(text)) else None


def read_text(path: Path, error: type[MotionFileError] = MotionFileError, what: str = "file") -> str:
    """The file's text with LF line ends (UTF-8, else Latin-1); ``error`` says why it could not be read
    (missing, not a regular file, over the size cap)."""
    return normalise_newlines(decode(read_regular_file(path, error, what)))


def decode(raw: bytes) -> str:
    """UTF-8, else Latin-1 (older exporters write Latin-1 names).

    >>> decode("Bíceps".encode("utf-8")), decode("Bíceps".encode("latin-1"))
    ('Bíceps', 'Bíceps')
    """
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def normalise_newlines(text: str) -> str:
    r"""LF line ends, no byte-order mark, tabs as single spaces (so columns still count characters).

    >>> normalise_newlines("\ufeffa\r\nb\rc\td")
    'a\nb\nc d'
    """
    return text.lstrip("\ufeff").replace("\r\n", "\n").replace("\r", "\n").replace("\t", " ")


def floats_or_none(block: str | bytes) -> np.ndarray | None:
    r"""All whitespace-separated numbers of ``block`` in one numpy call; None if any is not a number.

    >>> floats_or_none("1 2.5\n-3e-015").tolist()
    [1.0, 2.5, -3e-15]
    >>> floats_or_none("1 x 2") is None, floats_or_none("1 1e308") is None
    (True, True)
    """
    with python_warnings.catch_warnings():
        python_warnings.simplefilter("error")
        try:
            values = np.fromstring(block, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    # The extremes are NaN if any value is, and NaN fails the comparisons: one check refuses
    # non-finite and absurd values alike, without a temporary array of magnitudes.
    if not (-MAX_ABS_VALUE <= values.min(initial=0.0) and values.max(initial=0.0) <= MAX_ABS_VALUE):
        return None
    return values


def tokens_with_columns(line: str) -> list[tuple[str, int]]:
    """Whitespace-separated tokens of a line and their 1-based columns.

    >>> tokens_with_columns("  root 1 2")
    [('root', 3), ('1', 8), ('2', 10)]
    """
    # str.split and a search from the last token's end: twice as fast as a regex scan, and a
    # many-bone ASF is tens of thousands of lines.
    tokens, at, find = [], 0, line.find
    for token in line.split():
        at = find(token, at)
        tokens.append((token, at + 1))
        at += len(token)
    return tokens


def overlong_line_message(length: int, limit: int = MAX_LINE_CHARS) -> str:
    """What a line too long to split into tokens is told.

    >>> overlong_line_message(8 << 20, 1 << 20)
    'a line of 8,388,608 characters, longer than any this format has (at most 1,048,576)'
    """
    return f"a line of {length:,} characters, longer than any this format has (at most {limit:,})"


def end_of_lines(lines: list[str]) -> tuple[int, int]:
    """Line and column of the last non-blank character of ``lines`` ((1, 1) if there is none):
    where a file cut short is told what was expected next.

    >>> end_of_lines(["ROOT a", "{", "  OFFSET 0 0 0  ", ""])
    (3, 14)
    """
    for number in range(len(lines) - 1, -1, -1):
        kept = lines[number].rstrip()
        if kept:
            return number + 1, len(kept)
    return 1, 1

