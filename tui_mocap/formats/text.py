"""Number and line handling shared by the line-oriented motion formats."""

from __future__ import annotations

import math
import re
import warnings as python_warnings
from pathlib import Path

import numpy as np

from ..errors import MotionFileError

FINITE_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def is_number(text: str) -> bool:
    """Whether ``text`` is a finite decimal number as motion files write them.

    >>> is_number("3.64024e-015"), is_number("-.5"), is_number("nan"), is_number("1,5"), is_number("1e999")
    (True, True, False, False, False)
    """
    return FINITE_NUMBER.fullmatch(text) is not None and math.isfinite(float(text))


def describe_bad_number(text: str) -> str:
    """Why ``text`` is not accepted as a number.

    >>> describe_bad_number("inf"), describe_bad_number("1e999"), describe_bad_number("1.2.3")
    ('a non-finite value', 'a non-finite value', 'a malformed number')
    """
    overflows = FINITE_NUMBER.fullmatch(text) is not None
    return "a non-finite value" if overflows or text.lower().lstrip("+-") in ("nan", "inf", "infinity") else "a malformed number"


def read_text(path: Path, error: type[MotionFileError] = MotionFileError, what: str = "file") -> str:
    """The file's text with LF line ends (UTF-8, else Latin-1); ``error`` says why it could not be read."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(path, 0, 0, f"cannot read {what}: {exc.strerror or exc}") from None
    return normalise_newlines(decode(without_crlf(raw)))


def without_crlf(raw: bytes) -> bytes:
    r"""``raw`` with each CR LF made LF, by numpy: str.replace takes 15 ms on a 2 MB CRLF take.

    >>> without_crlf(b"a\r\nb\rc\r\n")
    b'a\nb\rc\n'
    """
    if b"\r\n" not in raw:
        return raw
    data = np.frombuffer(raw, dtype=np.uint8)
    keep = np.ones(data.size, dtype=bool)
    keep[:-1] = (data[:-1] != 13) | (data[1:] != 10)
    return data[keep].tobytes()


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


def floats_or_none(block: str) -> np.ndarray | None:
    r"""All whitespace-separated numbers of ``block`` in one numpy call; None if any is not a number.

    >>> floats_or_none("1 2.5\n-3e-015").tolist()
    [1.0, 2.5, -3e-15]
    >>> floats_or_none("1 x 2") is None
    True
    """
    with python_warnings.catch_warnings():
        python_warnings.simplefilter("error")
        try:
            values = np.fromstring(block, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    if not np.isfinite(values).all():
        return None
    return values


def tokens_with_columns(line: str) -> list[tuple[str, int]]:
    """Whitespace-separated tokens of a line and their 1-based columns.

    >>> tokens_with_columns("  root 1 2")
    [('root', 3), ('1', 8), ('2', 10)]
    """
    return [(match.group(), match.start() + 1) for match in re.finditer(r"\S+", line)]
