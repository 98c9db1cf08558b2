"""DeepLabCut's CSV layout for 2D labels: read (analysis and hand-label files) and write.

Three header rows (``scorer``, ``bodyparts``, ``coords``), then one row per frame. Analysis
files have one index column and ``x, y, likelihood`` per body part; hand-label files
(``CollectedData_*.csv``) have ``x, y`` only and one or three index columns (the image
path, whole or split into folder, video and file name). Empty cells mean absent.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LabelsFileError

DEFAULT_LIKELIHOOD_THRESHOLD = 0.9
HEADER_ROWS = ("scorer", "bodyparts", "coords")


@dataclass
class Labels:
    bodyparts: list[str]
    points: np.ndarray  # (frames, bodyparts, 2), NaN where absent (or below the threshold)
    likelihood: np.ndarray | None  # (frames, bodyparts) as written, None for hand-label files
    index: list[str]  # each frame's index cell(s), joined with "/"
    scorer: str
    frame_lines: list[int] = field(default_factory=list)  # the file line of each frame
    bodyparts_line: int = 2


def cell_starts(line: str) -> list[int]:
    """1-based column where each CSV cell of ``line`` starts (quotes respected).

    >>> cell_starts('a,"b,c",d')
    [1, 3, 9]
    """
    starts = [1]
    quoted = False
    for position, char in enumerate(line):
        if char == '"':
            quoted = not quoted
        elif char == "," and not quoted:
            starts.append(position + 2)
    return starts


def _cells(line: str) -> list[str]:
    return next(csv.reader([line])) if line else []


def parse_dlc_csv(text: str, path: str | Path = "<labels>",
                  likelihood_threshold: float = DEFAULT_LIKELIHOOD_THRESHOLD) -> Labels:
    """Parse DeepLabCut CSV text; points under ``likelihood_threshold`` count as absent.

    >>> labels = parse_dlc_csv("scorer,me,me\\nbodyparts,nose,nose\\ncoords,x,y\\nimg0.png,1.5,2\\nimg1.png,,\\n")
    >>> labels.bodyparts, labels.points[:, 0].tolist()
    (['nose'], [[1.5, 2.0], [nan, nan]])
    """
    lines = text.lstrip("\ufeff").splitlines()

    def fail(line: int, column: int, message: str, found: str | None = None) -> LabelsFileError:
        return LabelsFileError(path, line, column, message, found=found)

    rows: list[list[str]] = []
    for number, name in enumerate(HEADER_ROWS):
        cells = _cells(lines[number]) if number < len(lines) else []
        if not cells or cells[0].strip().lower() != name:
            if number == 1 and cells and cells[0].strip().lower() == "individuals":
                raise fail(2, 1, "multi-animal files (an 'individuals' row) are not supported; export one animal")
            raise fail(number + 1, 1, f"expected the header row {name!r} (DeepLabCut's layout: scorer, bodyparts, coords)",
                       found=cells[0] if cells else "end of file" if number >= len(lines) else "")
        rows.append(cells)
    scorer_row, bodypart_row, coord_row = rows
    coords = [c.strip().lower() for c in coord_row]
    first = next((i for i, c in enumerate(coords) if c in ("x", "y", "likelihood")), None)
    if first is None:
        raise fail(3, 1, "the coords row names no x, y or likelihood column")
    index_columns = first
    starts = cell_starts(lines[2])
    bodyparts: list[str] = []
    columns: dict[str, dict[str, int]] = {}
    for column in range(first, len(coords)):
        part = bodypart_row[column].strip() if column < len(bodypart_row) else ""
        coord = coords[column]
        if coord not in ("x", "y", "likelihood"):
            raise fail(3, starts[column], "expected x, y or likelihood", found=coord_row[column])
        if not part:
            raise fail(2, cell_starts(lines[1])[min(column, len(bodypart_row) - 1)] if column < len(bodypart_row) else 1,
                       f"no body part named above column {column + 1}")
        if part not in columns:
            bodyparts.append(part)
            columns[part] = {}
        if coord in columns[part]:
            raise fail(3, starts[column], f"body part {part!r} has two {coord} columns")
        columns[part][coord] = column
    for part in bodyparts:
        if "x" not in columns[part] or "y" not in columns[part]:
            raise fail(3, 1, f"body part {part!r} needs both an x and a y column")
    with_likelihood = any("likelihood" in columns[p] for p in bodyparts)
    if with_likelihood and not all("likelihood" in columns[p] for p in bodyparts):
        raise fail(3, 1, "either every body part has a likelihood column or none does")

    x_cols = [columns[p]["x"] for p in bodyparts]
    y_cols = [columns[p]["y"] for p in bodyparts]
    l_cols = [columns[p]["likelihood"] for p in bodyparts] if with_likelihood else []
    needed = max(x_cols + y_cols + l_cols) + 1
    data_lines = [n for n in range(3, len(lines)) if lines[n].strip()]
    values = np.full((len(data_lines), needed), np.nan)
    index: list[str] = []
    for row, number in enumerate(data_lines):
        cells = _cells(lines[number])
        if len(cells) > needed and any(c.strip() for c in cells[needed:]):
            raise fail(number + 1, cell_starts(lines[number])[needed], f"expected {needed} cells, found {len(cells)}")
        index.append("/".join(c.strip() for c in cells[:index_columns] if c.strip()))
        for column in range(index_columns, min(len(cells), needed)):
            cell = cells[column].strip()
            if not cell:
                continue
            try:
                value = float(cell)
            except ValueError:
                raise fail(number + 1, cell_starts(lines[number])[column], f"expected a number ({bodypart_row[column]} {coord_row[column]})",
                           found=cell) from None
            if not np.isfinite(value):
                raise fail(number + 1, cell_starts(lines[number])[column], "expected a finite number", found=cell)
            values[row, column] = value
    points = np.stack([values[:, x_cols], values[:, y_cols]], axis=-1)
    likelihood = values[:, l_cols] if with_likelihood else None
    if likelihood is not None:
        points[~(likelihood >= likelihood_threshold)] = np.nan
    points[~np.isfinite(points).all(axis=-1)] = np.nan
    scorer = scorer_row[first].strip() if first < len(scorer_row) else ""
    return Labels(bodyparts, points, likelihood, index, scorer, [n + 1 for n in data_lines], 2)


_FRAME_NUMBER = re.compile(r"([0-9]+)(?:\.[A-Za-z0-9]+)?$")


def frame_number(index: str) -> int | None:
    """The video frame a row's index names: a number, or a file name ending in one
    (``img0123.png``, DeepLabCut's extracted frames); None if it names none.

    >>> frame_number("17"), frame_number("labeled-data/m4s1/img0123.png"), frame_number("frame_a.png"), frame_number("٣")
    (17, 123, None, None)
    """
    last = index.replace("\\", "/").rsplit("/", 1)[-1].strip()
    match = _FRAME_NUMBER.search(last)
    return int(match.group(1)) if match else None


def row_frame_numbers(labels: Labels, path: str | Path = "<labels>") -> np.ndarray:
    """Each row's video frame (0-based) from its index, in increasing order, or an error
    naming the row's line."""
    numbers = []
    for row, index in enumerate(labels.index):
        line = labels.frame_lines[row] if row < len(labels.frame_lines) else 0
        number = frame_number(index)
        if number is None:
            raise LabelsFileError(path, line, 1, "the row's index names no video frame (expected its frame number, "
                                  "or an image name ending in it such as img0123.png)", found=index)
        if numbers and number <= numbers[-1]:
            raise LabelsFileError(path, line, 1, f"rows must be in increasing frame order: frame {number} "
                                  f"follows frame {numbers[-1]}", found=index)
        numbers.append(number)
    return np.array(numbers, np.int64)


def read_dlc_csv(path: str | Path, likelihood_threshold: float = DEFAULT_LIKELIHOOD_THRESHOLD) -> Labels:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise LabelsFileError(path, 0, 0, f"not UTF-8 text ({error.reason})") from None
    return parse_dlc_csv(text, path, likelihood_threshold)


def format_dlc_csv(bodyparts: list[str], points: np.ndarray, likelihood: np.ndarray, index: list[str],
                   scorer: str = "tui-mocap") -> str:
    """DeepLabCut CSV text: ``x, y, likelihood`` per body part; empty cells where a point is
    absent (NaN).

    >>> print(format_dlc_csv(["nose"], np.array([[[1.5, 2.0]], [[np.nan, np.nan]]]), np.ones((2, 1)), ["0", "1"]), end="")
    scorer,tui-mocap,tui-mocap,tui-mocap
    bodyparts,nose,nose,nose
    coords,x,y,likelihood
    0,1.5,2,1
    1,,,
    """
    rows = [
        ["scorer"] + [scorer] * (3 * len(bodyparts)),
        ["bodyparts"] + [p for p in bodyparts for _ in range(3)],
        ["coords"] + ["x", "y", "likelihood"] * len(bodyparts),
    ]
    present = np.isfinite(points).all(axis=-1)
    for f, name in enumerate(index):
        row = [name]
        for j in range(len(bodyparts)):
            if present[f, j]:
                row += [_number(points[f, j, 0]), _number(points[f, j, 1]), _number(likelihood[f, j])]
            else:
                row += ["", "", ""]
        rows.append(row)
    lines = []
    for row in rows:
        buffer = _Line()
        csv.writer(buffer, lineterminator="\n").writerow(row)
        lines.append(buffer.text)
    return "".join(lines)


class _Line:
    def __init__(self) -> None:
        self.text = ""

    def write(self, text: str) -> None:
        self.text += text


def _number(value: float) -> str:
    text = f"{float(value):.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text
