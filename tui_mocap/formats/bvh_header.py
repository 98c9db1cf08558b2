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

import numpy as np

from ..skeleton import CHANNEL_NAMES, EndSite, Joint, Skeleton
from .text import is_number, whole_number

_CHANNELS = frozenset(CHANNEL_NAMES)
_BRACES = frozenset("{}")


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
        if any(brace in part for part in parts[1:] for brace in _BRACES) or (len(parts[0]) > 1 and _BRACES & set(parts[0])):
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
