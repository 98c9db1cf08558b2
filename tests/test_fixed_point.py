"""The vectorised number formatter writes byte for byte what Python's ``%`` wrote before it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.conftest import corpus_files
from tui_mocap.formats import load
from tui_mocap.formats.bvh import format_bvh
from tui_mocap.formats.fixed_point import format_rows

PRECISIONS = range(18)  # what `convert --precision` accepts


def percent_rows(values: np.ndarray, precision: int) -> str:
    """The BVH writer's frame rows as they were written before the vectorised formatter."""
    rounded = np.round(values, precision) + 0.0  # +0.0 turns -0 into 0
    row_format = " ".join([f"%.{precision}f"] * values.shape[1])
    return "".join(row_format % tuple(row) + "\n" for row in rounded.tolist()) if values.shape[1] else "\n" * values.shape[0]


def awkward_values(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    typical = rng.normal(0, 90, (40, 6))
    magnitudes = rng.normal(0, 1, (40, 6)) * 10.0 ** rng.integers(-25, 25, (40, 6))
    ties = (rng.integers(-10**7, 10**7, (40, 6)) + 0.5) / 10.0 ** rng.integers(0, 9, (40, 6))
    special = np.array([
        [0.0, -0.0, -1e-30, 1e-30, 5e-324, -5e-324],
        [0.5, 1.5, 2.5, -0.5, -2.5, 0.125],
        [2.0**50, -(2.0**50), 2.0**53 + 2, 1e15 + 0.5, -1e16, 123456789.123456789],
        [1e300, -1e308, 1.7976931348623157e308, 9.999999999999999, -9.9999995, 0.0000005],
        [np.inf, -np.inf, np.nan, 1.0, -1.0, 10.0],
    ])
    single = rng.uniform(-1, 1, (40, 6)).astype(np.float32).astype(np.float64)
    return np.concatenate([typical, magnitudes, ties, special, single])


@pytest.mark.parametrize("precision", PRECISIONS)
def test_awkward_values_at_every_precision(precision: int) -> None:
    values = awkward_values(precision)
    with np.errstate(over="ignore", invalid="ignore"):
        expected = percent_rows(values, precision)
        got = format_rows(values, precision)
    assert got == expected


def test_rows_of_one_value_and_empty_tables() -> None:
    assert format_rows(np.array([[-0.0]]), 3) == "0.000\n"
    assert format_rows(np.zeros((0, 4)), 6) == ""
    assert format_rows(np.zeros((3, 0)), 6) == "\n\n\n"
    assert format_rows(np.array([[-12345.5], [0.25]]), 0) == percent_rows(np.array([[-12345.5], [0.25]]), 0)


def test_long_tables_cross_block_boundaries_with_an_inexact_row_inside() -> None:
    values = np.random.default_rng(7).normal(0, 500, (5000, 7))
    values[2345, 3] = 1e200  # formatted by Python, its neighbours by numpy
    values[4999, 0] = np.nan
    with np.errstate(over="ignore", invalid="ignore"):
        assert format_rows(values, 6) == percent_rows(values, 6)


BVH_FILES = corpus_files("bvh", "*.bvh") + corpus_files("peers", "*.bvh")


@pytest.mark.skipif(not BVH_FILES, reason="../shared/corpus not found beside the repository")
@pytest.mark.parametrize("path", BVH_FILES, ids=lambda p: p.name)
def test_every_corpus_bvh_is_written_as_before(path: Path) -> None:
    motion = load(path)
    for precision in (0, 6, 17):
        text = format_bvh(motion, precision)
        head, _, rows = text.partition("\nFrame Time: ")
        frame_time_line, _, rows = rows.partition("\n")
        assert rows == percent_rows(np.asarray(motion.values).reshape(motion.frame_count, -1), precision), precision
