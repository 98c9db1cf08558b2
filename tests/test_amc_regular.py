"""The one-pass AMC parser takes only what the line parser would read the same way."""

from __future__ import annotations

import numpy as np
import pytest

from tui_mocap.errors import AmcError
from tui_mocap.formats.amc import _parse_regular_body, parse_amc
from tui_mocap.formats.asf import parse_asf

ASF = """:version 1.10
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name spine
    direction 0 1 0
    length 2
    axis 0 0 30 XYZ
    dof rx rz
  end
  begin
    id 2
    name hand
    direction 1 0 0
    length 1
    axis 0 0 0 XYZ
  end
:hierarchy
  begin
    root spine
    spine hand
  end
"""

BODY = "1\nroot 1 2 3 4 5 6\nspine 7 8\nhand\n2\nroot 6 5 4 3 2 1\nspine -1 -2.5e-3\nhand\n"


def test_regular_body_is_read_in_one_pass_like_the_line_parser() -> None:
    skeleton = parse_asf(ASF)
    regular = _parse_regular_body(BODY, skeleton)
    assert regular is not None  # a bone without dofs may be listed, as CMU files do
    assert regular.frame_numbers.tolist() == [1, 2]
    assert regular.bones["spine"].tolist() == [[7.0, 8.0], [-1.0, -2.5e-3]]
    commented = parse_amc(":DEGREES\n" + BODY.replace("hand\n2", "hand # a comment\n2"), skeleton)  # the line parser
    assert np.array_equal(commented.root, regular.root) and np.array_equal(commented.bones["spine"], regular.bones["spine"])


def test_crlf_reads_as_lf() -> None:
    skeleton = parse_asf(ASF)
    lf, crlf = parse_amc(BODY, skeleton), parse_amc(BODY.replace("\n", "\r\n"), skeleton)
    assert np.array_equal(lf.root, crlf.root) and np.array_equal(lf.bones["spine"], crlf.bones["spine"])


@pytest.mark.parametrize("body", [
    BODY.replace("\n2\n", "\n2.0\n"),  # a frame number must be a whole number
    BODY.replace("spine 7 8", "spine 7"),  # too few values on a line ...
    BODY.replace("spine 7 8\nhand", "spine 7 8\nhand 9"),  # ... or too many
    BODY.replace("spine -1", "spinal -1"),  # a bone name that only starts like one
])
def test_irregular_bodies_go_to_the_line_parser(body: str) -> None:
    skeleton = parse_asf(ASF)
    assert _parse_regular_body(body, skeleton) is None
    with pytest.raises(AmcError):
        parse_amc(body, skeleton)
