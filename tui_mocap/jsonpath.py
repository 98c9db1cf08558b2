"""Checking a parsed JSON document field by field, with errors that name the JSON path
(``$.markup.frames[3].points``) and, when the text is at hand, its line and column.

The checks are small functions that return the value when it has the expected type and
raise :class:`Invalid` otherwise; the loader turns that into a located project error.
"""

from __future__ import annotations

import json
import math
import re
from json.decoder import scanstring
from typing import Any

Segment = str | int
_SPACE = re.compile(r"[ \t\n\r]*")


class Invalid(Exception):
    """A value at ``path`` (a list of keys and indices) is not what the format says."""

    def __init__(self, path: list[Segment], message: str) -> None:
        super().__init__(message)
        self.path = list(path)
        self.message = message

    @property
    def where(self) -> str:
        return path_text(self.path)


def path_text(path: list[Segment]) -> str:
    """The JSONPath spelling of a list of keys and indices.

    >>> path_text(["markup", "frames", 3, "points"])
    '$.markup.frames[3].points'
    """
    return "$" + "".join(f"[{s}]" if isinstance(s, int) else f".{s}" for s in path)


def shown(value: Any) -> str:
    """A short JSON spelling of a value for an error message.

    >>> shown("48"), shown([1, 2, 3] * 20)[-3:]
    ('"48"', '...')
    """
    try:
        text = json.dumps(value, ensure_ascii=False)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true/false"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    return "an object"


def fail(path: list[Segment], expected: str, value: Any) -> Invalid:
    found = shown(value) if value is None or isinstance(value, bool) else f"{_kind(value)} {shown(value)}"
    return Invalid(path, f"expected {expected}, found {found}")


def obj(value: Any, path: list[Segment]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise fail(path, "an object", value)
    return value


def array(value: Any, path: list[Segment]) -> list[Any]:
    if not isinstance(value, list):
        raise fail(path, "a list", value)
    return value


def text(value: Any, path: list[Segment], optional: bool = False) -> str | None:
    if value is None and optional:
        return None
    if not isinstance(value, str):
        raise fail(path, "a string" + (" or null" if optional else ""), value)
    return value


def boolean(value: Any, path: list[Segment]) -> bool:
    if not isinstance(value, bool):
        raise fail(path, "true or false", value)
    return value


def whole(value: Any, path: list[Segment], low: int | None = None, high: int | None = None,
          optional: bool = False) -> int | None:
    """A whole number in ``low..high`` (inclusive); ``null`` too when optional.

    >>> whole(3, ["x"], 0, 5)
    3
    >>> try:
    ...     whole("3", ["marks", "in"], 0)
    ... except Invalid as error:
    ...     print(error.where, error.message)
    $.marks.in expected a whole number, found a string "3"
    """
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        raise fail(path, "a whole number" + (" or null" if optional else ""), value)
    if (low is not None and value < low) or (high is not None and value > high):
        bounds = f"from {low} to {high}" if high is not None else f"at least {low}"
        raise Invalid(path, f"expected a whole number {bounds}, found {value}")
    return value


def number(value: Any, path: list[Segment], low: float | None = None, high: float | None = None,
           optional: bool = False, above: bool = False) -> float | None:
    """A finite number, ``>= low`` (``> low`` when ``above``) and ``<= high``."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise fail(path, "a number" + (" or null" if optional else ""), value)
    if low is not None and (value <= low if above else value < low):
        raise Invalid(path, f"expected a number {'above' if above else 'at least'} {low:g}, found {shown(value)}")
    if high is not None and value > high:
        raise Invalid(path, f"expected a number at most {high:g}, found {shown(value)}")
    return float(value)


def choice(value: Any, path: list[Segment], choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise fail(path, " or ".join(json.dumps(c) for c in choices), value)
    return value


def locate(source: str, path: list[Segment]) -> tuple[int, int]:
    """(line, column) of the value at ``path`` in JSON text, both from 1; as far as the path
    can be followed (a missing key points at its object).

    >>> locate('{"a": [1,\\n  {"b": 2}]}', ["a", 1, "b"])
    (2, 9)
    """
    decoder = json.JSONDecoder()
    position = _SPACE.match(source, 0).end()
    try:
        for segment in path:
            start = position
            if isinstance(segment, str) and source.startswith("{", position):
                position = _SPACE.match(source, position + 1).end()
                while not source.startswith("}", position):
                    key, position = scanstring(source, position + 1)
                    position = _SPACE.match(source, position).end() + 1  # the colon
                    position = _SPACE.match(source, position).end()
                    if key == segment:
                        break
                    position = _SPACE.match(source, decoder.raw_decode(source, position)[1]).end()
                    position = _SPACE.match(source, position + 1 if source.startswith(",", position) else position).end()
                else:
                    position = start
                    break
            elif isinstance(segment, int) and source.startswith("[", position):
                position = _SPACE.match(source, position + 1).end()
                for _ in range(segment):
                    if source.startswith("]", position):
                        break
                    position = _SPACE.match(source, decoder.raw_decode(source, position)[1]).end()
                    position = _SPACE.match(source, position + 1 if source.startswith(",", position) else position).end()
                if source.startswith("]", position):
                    position = start
                    break
            else:
                break
    except (ValueError, IndexError):
        position = 0
    line = source.count("\n", 0, position) + 1
    return line, position - (source.rfind("\n", 0, position) + 1) + 1
