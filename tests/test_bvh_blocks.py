"""The BVH reader goes through the MOTION block a block of lines at a time: the same values,
warnings and located errors as one pass over the whole text, in far less memory."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from tui_mocap import BvhError
from tui_mocap.formats import bvh_motion
from tui_mocap.formats.bvh import format_bvh, parse_bvh, read_bvh
from tui_mocap.motion import Motion
from tui_mocap.skeleton import EndSite, Joint, Skeleton


def chain_motion(frames: int, joints: int = 5, seed: int = 0) -> Motion:
    rotations = ("Zrotation", "Xrotation", "Yrotation")
    skeleton = Skeleton(
        [Joint("root", -1, np.zeros(3), ("Xposition", "Yposition", "Zposition", *rotations))]
        + [Joint(f"bone{n}", n - 1, np.array([0.0, 1.0, 0.0]), rotations) for n in range(1, joints)],
        [EndSite(joints - 1, np.array([0.0, 1.0, 0.0]))],
    )
    values = np.random.default_rng(seed).uniform(-90, 90, (frames, skeleton.channel_count)).round(4)
    return Motion(skeleton, values, 1 / 30)


@pytest.fixture
def small_blocks(monkeypatch):
    """Blocks of ~200 bytes, so that a few hundred frames span many of them."""
    monkeypatch.setattr(bvh_motion, "BLOCK_BYTES", 200)


def motion_lines(text: str) -> tuple[list[str], int]:
    """The file's lines and the 0-based index of the first frame line."""
    lines = text.split("\n")
    return lines, next(n for n, line in enumerate(lines) if line.startswith("Frame Time")) + 1


def test_many_blocks_give_the_values_of_one(small_blocks, tmp_path):
    motion = chain_motion(300)
    text = format_bvh(motion).replace("\n", "\r\n")  # CRLF: a CR ends every value
    path = tmp_path / "chain.bvh"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    for read in (read_bvh(path), parse_bvh(text)):
        np.testing.assert_array_equal(read.values, motion.values)
        assert read.skeleton.names == motion.skeleton.names and read.warnings == []


def test_an_error_in_a_late_block_is_located_in_the_file_and_the_text(small_blocks, tmp_path):
    lines, first = motion_lines(format_bvh(chain_motion(300)))
    row = 250
    values = lines[first + row].split(" ")
    values[3] = "1.5x"
    lines[first + row] = " ".join(values)
    text = "\n".join(lines)
    path = tmp_path / "bad.bvh"
    path.write_text(text)
    column = len(" ".join(values[:3])) + 2
    for reading in (lambda: read_bvh(path), lambda: parse_bvh(text, path)):
        with pytest.raises(BvhError) as caught:
            reading()
        assert (caught.value.line, caught.value.column) == (first + row + 1, column)
        assert caught.value.found == "1.5x"


def test_junk_glued_to_the_last_value_of_a_block_is_refused(small_blocks):
    """numpy stops at the count it is given: '0.5"junk' must not be read as 0.5."""
    lines, first = motion_lines(format_bvh(chain_motion(40)))
    for row in range(40):  # wherever the blocks end, one of these rows is the last of its block
        broken = list(lines)
        broken[first + row] += '"7'
        with pytest.raises(BvhError) as caught:
            parse_bvh("\n".join(broken))
        assert caught.value.line == first + row + 1 and "malformed" in caught.value.message


def test_a_row_of_the_wrong_width_outranks_an_earlier_bad_value(small_blocks):
    lines, first = motion_lines(format_bvh(chain_motion(300)))
    lines[first + 20] = " ".join(["nan"] + lines[first + 20].split(" ")[1:])  # same width, one value refused
    lines[first + 260] += " 1"  # one value too many
    with pytest.raises(BvhError) as caught:
        parse_bvh("\n".join(lines))
    assert caught.value.line == first + 261 and "motion row 261 has 19 values but the hierarchy has 18" in caught.value.message


def test_too_few_frames_outranks_every_other_problem(small_blocks):
    lines, first = motion_lines(format_bvh(chain_motion(300)))
    lines[first + 5] += " 1"
    text = "\n".join(lines).replace("Frames: 300", "Frames: 400")
    with pytest.raises(BvhError) as caught:
        parse_bvh(text)
    assert "'Frames: 400' declared but only 300 frames found" in caught.value.message


def test_extra_and_trailing_lines_are_counted_across_blocks(small_blocks):
    text = format_bvh(chain_motion(300)).replace("Frames: 300", "Frames: 200") + "written by some exporter\n"
    motion = parse_bvh(text)
    assert motion.frame_count == 200
    assert motion.warnings[0].startswith("100 data line(s) after the 200 declared frames")
    assert motion.warnings[1].endswith("trailing lines after the motion data were ignored")


def test_reading_a_file_peaks_below_twice_its_size(tmp_path):
    """The figure bench/bench_parse_memory.py reports: values plus a few blocks, not text plus tokens."""
    path = tmp_path / "long.bvh"
    path.write_text(format_bvh(chain_motion(20_000, joints=22), precision=4))
    read_bvh(path)  # imports, before tracing
    tracemalloc.start()
    motion = read_bvh(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert motion.frame_count == 20_000
    assert peak <= 2 * path.stat().st_size, f"peak {peak / path.stat().st_size:.2f}x the file"


def skeleton_tuple(skeleton: Skeleton) -> tuple:
    return ([(j.name, j.parent, j.offset.tolist(), j.channels) for j in skeleton.joints],
            [(e.parent, e.offset.tolist()) for e in skeleton.end_sites])


def test_the_line_reader_of_plain_hierarchies_agrees_with_the_token_reader():
    """Whatever the fast reader accepts, the token reader reads to the same skeleton, without a
    warning; mutated files (the fuzzer's mutations) are mostly refused by both or left to the latter."""
    import random

    from fuzzing import corpus_seeds, generated_seeds, mutate

    from tui_mocap.formats.bvh import _MOTION, _Lines, hierarchy_from_tokens
    from tui_mocap.formats.bvh_header import plain_hierarchy

    seeds = [seed for seed in generated_seeds() + corpus_seeds(60_000) if seed.name.endswith(".bvh")]
    accepted = 0
    for seed in seeds:
        for case in range(60):
            data = seed.data if case == 0 else mutate(seed.data, random.Random(f"header:{seed.name}:{case}"))[0]
            text = data.decode("latin-1")
            motion = _MOTION.search(text)
            head = text if motion is None else text[:motion.start()]
            src = _Lines("x.bvh", text, head)
            plain = plain_hierarchy(src.lines)
            if plain is None:
                continue
            accepted += 1
            warnings: list[str] = []
            assert skeleton_tuple(hierarchy_from_tokens(src, len(src.lines), warnings)) == skeleton_tuple(plain), (seed.name, case)
            assert warnings == []
    assert accepted >= len(seeds)  # every unmutated seed at least


@pytest.mark.parametrize("text", [
    "HIERARCHY\nROOT a\n{\n}\nMOTION\nFrames: 1\n",
    "JOINT motion_1\n\t\t motion \r\nx",
    "MOTIONS\nmotion x\n",
    "a\nMOTıON\nmotion\n",  # Unicode case folding: the regex's own answer
    "motion" * 10_000 + "\n  MoTiOn\t\n",
    "no keyword at all",
    "",
])
def test_the_literal_search_for_motion_finds_the_line_the_regex_finds(text):
    from tui_mocap.formats.bvh import _MOTION, _MOTION_LINE
    from tui_mocap.formats.bvh_header import first_keyword_line

    def span(match):
        return None if match is None else match.span()

    assert span(first_keyword_line(_MOTION, text, "motion")) == span(_MOTION.search(text))
    data = text.encode("utf-8")
    assert span(first_keyword_line(_MOTION_LINE, data, b"motion")) == span(_MOTION_LINE.search(data))


def test_the_literal_search_agrees_with_the_regex_on_mutated_files():
    import random

    from fuzzing import corpus_seeds, generated_seeds, mutate

    from tui_mocap.formats.bvh import _MOTION, _MOTION_LINE
    from tui_mocap.formats.bvh_header import first_keyword_line

    seeds = [seed for seed in generated_seeds() + corpus_seeds(60_000) if seed.name.endswith(".bvh")]
    found = 0
    for seed in seeds:
        for case in range(40):
            data = seed.data if case == 0 else mutate(seed.data, random.Random(f"motion line:{seed.name}:{case}"))[0]
            fast, slow = first_keyword_line(_MOTION_LINE, data, b"motion"), _MOTION_LINE.search(data)
            assert (fast and fast.span()) == (slow and slow.span()), (seed.name, case)
            text = data.decode("latin-1")
            fast_text, slow_text = first_keyword_line(_MOTION, text, "motion"), _MOTION.search(text)
            assert (fast_text and fast_text.span()) == (slow_text and slow_text.span()), (seed.name, case)
            found += slow is not None
    assert found >= len(seeds)


def test_tokens_per_line_match_a_line_by_line_count_on_random_blocks():
    """Every byte up to space separates tokens; a block may end with or without a newline."""
    import random
    import re

    pieces = [b" ", b"\t", b"\n", b"\r", b"\x00", b"\x7f", b"\xff", b"1", b"-2.5e3", b"x", b"\n\n", b"  "]
    rng = random.Random(20)
    for _ in range(3000):
        block = b"".join(rng.choice(pieces) for _ in range(rng.randrange(0, 40)))
        expected = [len(re.findall(rb"[^\x00-\x20]+", line)) for line in block.split(b"\n")]
        assert bvh_motion.row_token_counts(block).tolist() == expected, block
