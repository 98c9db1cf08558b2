"""The BVH hierarchy as exporters write it, read a line at a time without token objects.

Nearly every file puts one statement on a line (``ROOT name``, ``{``, ``OFFSET x y z``,
``CHANNELS n ...``, ``End Site``, ``}``). :func:`plain_hierarchy` reads exactly that shape and
gives up (None) at the first line of any other: the token-by-token reader in :mod:`.bvh`
then reads the file as before, with every warning and located error. What this one accepts,
that one reads to the same skeleton (tests/test_bvh_blocks.py checks it on mutated files),
and it costs a few string splits a line instead of a Python object per token, which keeps
a 2000-joint header close to the cost of its numbers.
"""

from __future__ import annotations

import re
from typing import AnyStr

import numpy as np

from ..skeleton import CHANNEL_NAMES, EndSite, Joint, Skeleton
from .text import is_number, whole_number

_CHANNELS = frozenset(CHANNEL_NAMES)


def first_keyword_line(pattern: re.Pattern[AnyStr], data: AnyStr, keyword: AnyStr) -> re.Match[AnyStr] | None:
    """``pattern.search(data)`` for a ``pattern`` that matches a whole line holding ``keyword``
    (lower case) in any case, found by a literal search of the lower-cased text.

    The regex alone tries its leading ``[ \\t]*`` at every line start, which is 10 ms for the
    deeply indented header of a 2000-joint chain; the literal search is 0.6 ms. Each line is
    tried at most once, so a line full of the keyword stays linear. Text that is not ASCII goes
    to the regex itself, whose case folding is Unicode's (``'MOTıON'`` matches, and
    ``str.lower`` changes the length of ``'İ'``).

    >>> line = re.compile(r"^[ \\t]*MOTION[ \\t\\r]*$", re.MULTILINE | re.IGNORECASE)
    >>> [first_keyword_line(line, text, "motion") for text in ("JOINT motion\\n Motion \\nx", "MOTIONS\\n", "a\\nMOTıON")]
    [<re.Match object; span=(13, 21), match=' Motion '>, None, <re.Match object; span=(2, 8), match='MOTıON'>]
    """
    if isinstance(data, str) and not data.isascii():
        return pattern.search(data)
    lowered = data.lower()
    newline: AnyStr = b"\n" if isinstance(data, bytes) else "\n"  # type: ignore[assignment]
    at = lowered.find(keyword)
    while at >= 0:
        found = pattern.match(data, lowered.rfind(newline, 0, at) + 1)
        if found is not None:
            return found
        line_end = lowered.find(newline, at)
        at = -1 if line_end < 0 else lowered.find(keyword, line_end + 1)
    return None


def _only_a_leading_brace(line: str, parts: list[str]) -> bool:
    """Whether the one brace of ``line`` is its whole first word (``}``, or a stray ``{``).

    >>> _only_a_leading_brace(" }", ["}"]), _only_a_leading_brace("} }", ["}", "}"]), _only_a_leading_brace("{x", ["{x"])
    (True, False, False)
    """
    return parts[0] in ("{", "}") and line.count("{") + line.count("}") == 1


def plain_hierarchy(lines: list[str]) -> Skeleton | None:
    """The skeleton of the hierarchy ``lines`` (everything before MOTION), or None unless every
    line is one plain statement and the whole is well formed without a warning.

    >>> text = "HIERARCHY\\nROOT Hips\\n{\\n OFFSET 0 1 0\\n CHANNELS 3 Zrotation Xrotation Yrotation\\n End Site\\n {\\n  OFFSET 0 2 0\\n }\\n}"
    >>> skeleton = plain_hierarchy(text.split("\\n"))
    >>> skeleton.names, skeleton.joints[0].channels, skeleton.end_sites[0].offset.tolist()
    (['Hips'], ('Zrotation', 'Xrotation', 'Yrotation'), [0.0, 2.0, 0.0])
    >>> plain_hierarchy(["HIERARCHY", "ROOT Hips {"]) is None  # a brace on the header's line: the full reader
    True
    """
    joints: list[Joint] = []
    end_sites: list[EndSite] = []
    stack: list[tuple[bool, int]] = []  # (an End Site, its index) per open brace
    pending: tuple[bool, int] | None = None  # a header waiting for its "{"
    started = False
    for line in lines:
        parts = line.split()
        if not parts:
            continue
        word = parts[0].upper()
        if not started:
            if word != "HIERARCHY" or len(parts) != 1:
                return None
            started = True
            continue
        if pending is not None:
            if parts != ["{"]:
                return None
            stack.append(pending)
            pending = None
            continue
        if ("{" in line or "}" in line) and not _only_a_leading_brace(line, parts):
            return None
        if word in ("ROOT", "JOINT"):
            inside = bool(stack)
            if len(parts) < 2 or inside != (word == "JOINT") or (inside and stack[-1][0]):
                return None  # no name, a root written JOINT (a warning), or a joint in an End Site
            joints.append(Joint(" ".join(parts[1:]), stack[-1][1] if inside else -1, np.zeros(3), ()))
            pending = (False, len(joints) - 1)
        elif word == "END":
            if len(parts) != 2 or parts[1].lower() != "site" or not stack or stack[-1][0]:
                return None
            end_sites.append(EndSite(stack[-1][1], np.zeros(3)))
            pending = (True, len(end_sites) - 1)
        elif word == "}":
            if len(parts) != 1 or not stack:
                return None
            stack.pop()
        elif word == "OFFSET":
            if len(parts) != 4 or not stack or not all(is_number(value) for value in parts[1:]):
                return None
            offset = np.array([float(value) for value in parts[1:]])
            is_end, index = stack[-1]
            if is_end:
                end_sites[index].offset = offset
            else:
                joints[index].offset = offset
        elif word == "CHANNELS":
            count = whole_number(parts[1]) if len(parts) > 1 else None
            channels = tuple(parts[2:])
            if (count is None or count != len(channels) or not stack or stack[-1][0] or not _CHANNELS.issuperset(channels)
                    or len(set(channels)) != count):
                return None
            joints[stack[-1][1]].channels = channels
        else:
            return None
    if not started or pending is not None or stack or not joints:
        return None
    return Skeleton(joints=joints, end_sites=end_sites)
