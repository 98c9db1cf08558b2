"""The bandwidth setting of the picture budget: ``--bandwidth RATE`` on the commands that
show video, the ``TUI_MOCAP_BANDWIDTH`` environment variable, and the default for a
terminal's size. The standard library only: the command line imports it before anything.
"""

from __future__ import annotations

import argparse
import os
import re

KIB = 1024
DEFAULT_RATE = 250 * KIB  # bytes/s of pictures at REFERENCE_CELLS
REFERENCE_CELLS = 120 * 40
ENVIRONMENT_VARIABLE = "TUI_MOCAP_BANDWIDTH"

_RATE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*([kKmM]?)(?:i?B)?(?:/s)?\s*$")


def parse_bandwidth(text: str) -> int:
    """Bytes per second of a setting like ``250k``, ``1.5M`` or ``80000`` (k = 1024 bytes);
    ``0`` or ``off`` turns the budget off (returns 0). Raises ValueError saying what was
    expected.

    >>> parse_bandwidth("250k"), parse_bandwidth("1M"), parse_bandwidth("off")
    (256000, 1048576, 0)
    """
    if text.strip().lower() in ("off", "none", "0"):
        return 0
    match = _RATE.match(text)
    if not match:
        raise ValueError(f"bandwidth {text!r}: expected bytes per second such as 250k, 1.5M or 80000, or off")
    value = float(match.group(1)) * {"": 1, "k": 1024, "m": 1024 * 1024}[match.group(2).lower()]
    if value < 8 * 1024:
        raise ValueError(f"bandwidth {text!r}: at least 8k is needed to show a picture at all")
    return int(value)


def default_rate(cols: int, rows: int) -> int:
    """The default budget for a terminal of ``cols`` x ``rows``: 250 KiB/s at 120x40,
    proportionally less for a smaller one (a larger one gets no more: the link does not
    grow with the window).

    >>> default_rate(120, 40) // KIB, default_rate(80, 24) // KIB, default_rate(200, 60) // KIB
    (250, 100, 250)
    """
    return int(DEFAULT_RATE * min(1.0, cols * rows / REFERENCE_CELLS))


def configured_rate(setting: str | None, cols: int, rows: int) -> int:
    """Bytes/s from a ``--bandwidth`` setting, else the environment variable, else the
    default for the terminal; 0 means no budget. Raises ValueError for a bad setting.

    >>> configured_rate("100k", 80, 24), configured_rate("off", 80, 24)
    (102400, 0)
    """
    text = setting if setting is not None else os.environ.get(ENVIRONMENT_VARIABLE)
    if text is None or not text.strip():
        return default_rate(cols, rows)
    return parse_bandwidth(text)


class _BandwidthSetting(argparse.Action):
    """``--bandwidth RATE``: checked as it is parsed, then handed to the screens through
    the environment variable (which the option overrides)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, value: object,
                 option_string: str | None = None) -> None:
        try:
            parse_bandwidth(str(value))
        except ValueError as error:
            parser.error(str(error))
        os.environ[ENVIRONMENT_VARIABLE] = str(value)
        setattr(namespace, self.dest, value)


def add_bandwidth_option(parser: argparse.ArgumentParser) -> None:
    """The ``--bandwidth`` option of the commands that show video pictures.

    >>> parser = argparse.ArgumentParser()
    >>> add_bandwidth_option(parser)
    >>> parser.parse_args(["--bandwidth", "120k"]).bandwidth, os.environ.pop(ENVIRONMENT_VARIABLE)
    ('120k', '120k')
    """
    parser.add_argument("--bandwidth", metavar="RATE", action=_BandwidthSetting,
                        help=f"at most RATE bytes/s of pictures while playing, e.g. 250k or 1.5M; off: no limit "
                             f"(default: ${ENVIRONMENT_VARIABLE}, else 250k at 120x40, less in a smaller terminal)")


def describe_rate(rate: float) -> str:
    """A rate in the words of the header.

    >>> describe_rate(256000), describe_rate(1.5 * 1024 * 1024)
    ('250 KiB/s', '1.5 MiB/s')
    """
    return f"{rate / KIB / KIB:.2g} MiB/s" if rate >= KIB * KIB else f"{rate / KIB:.0f} KiB/s"
