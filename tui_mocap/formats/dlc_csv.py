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

from ..bounded_input import read_regular_file
from ..errors import LabelsFileError
from .text import MAX_LINE_CHARS, describe_bad_number, is_number, overlong_line_message

DEFAULT_LIKELIHOOD_THRESHOLD = 0.9
_TABLE_SLACK = 1_000_000  # cells allowed beyond the file's length (rows may stop after the last label)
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


def cell_column(line: str, index: int) -> int:
    """1-based column of cell ``index`` of ``line``; the last cell's when quotes make the count differ
    from the csv module's (a stray quote inside a cell).

    >>> cell_column('a,"b,c",d', 2), cell_column('a,b"c,d', 3)
    (9, 3)
    """
    starts = cell_starts(line)
    return starts[min(index, len(starts) - 1)]


def _cells(line: str, path: str | Path = "<labels>", number: int = 0) -> list[str]:
    """The cells of one CSV line; a cell over the csv module's field limit is a located error."""
    if not line:
        return []
    if len(line) > MAX_LINE_CHARS:  # before splitting: an 8 MiB row would be millions of cells
        raise LabelsFileError(path, number, MAX_LINE_CHARS + 1, overlong_line_message(len(line)),
                              expected=f"a line of at most {MAX_LINE_CHARS:,} characters")
    try:
        return next(csv.reader([line]))
    except csv.Error as error:
        starts = cell_starts(line)
        lengths = [b - a for a, b in zip(starts, starts[1:] + [len(line) + 2])]
        widest = max(range(len(starts)), key=lengths.__getitem__)
        limit = f"; at most {csv.field_size_limit() // 1024} KiB a cell" if "field limit" in str(error) else ""
        raise LabelsFileError(path, number, starts[widest], f"unreadable CSV cell ({error}{limit})",
                              found=line[starts[widest] - 1:starts[widest] + 39]) from None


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
        cells = _cells(lines[number], path, number + 1) if number < len(lines) else []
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
    bodyparts: list[str] = []
    columns: dict[str, dict[str, int]] = {}
    for column in range(first, len(coords)):
        part = bodypart_row[column].strip() if column < len(bodypart_row) else ""
        coord = coords[column]
        if coord not in ("x", "y", "likelihood"):
            raise fail(3, cell_column(lines[2], column), "expected x, y or likelihood", found=coord_row[column])
        if not part:
            raise fail(2, cell_column(lines[1], column) if column < len(bodypart_row) else 1,
                       f"no body part named above column {column + 1}")
        if part not in columns:
            bodyparts.append(part)
            columns[part] = {}
        if coord in columns[part]:
            raise fail(3, cell_column(lines[2], column), f"body part {part!r} has two {coord} columns")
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
    # Complete rows hold a comma per column, so a real file never needs a table much larger
    # than itself; short rows under a huge header would make one of many gigabytes.
    if len(data_lines) * (needed - 1) > len(text) + _TABLE_SLACK:
        raise fail(3, 1, f"the header names {needed} columns but the {len(data_lines)} rows are far shorter",
                   found=f"{len(text)} characters")
    values = np.full((len(data_lines), needed), np.nan)
    index: list[str] = []
    for row, number in enumerate(data_lines):
        cells = _cells(lines[number], path, number + 1)
        if len(cells) > needed and any(c.strip() for c in cells[needed:]):
            raise fail(number + 1, cell_column(lines[number], needed), f"expected {needed} cells, found {len(cells)}")
        index.append("/".join(c.strip() for c in cells[:index_columns] if c.strip()))
        for column in range(index_columns, min(len(cells), needed)):
            cell = cells[column].strip()
            if not cell:
                continue
            # ASCII numbers of a sane size only: float() takes '\u0663' and '1_0', and a 1e308
            # coordinate would send the reconstruction's SVD into overflow.
            if not is_number(cell):
                problem = describe_bad_number(cell)
                what = f"expected a number ({bodypart_row[column]} {coord_row[column]})" if problem == "a malformed number" else \
                    f"{problem}, expected a finite number ({bodypart_row[column]} {coord_row[column]})"
                raise fail(number + 1, cell_column(lines[number], column), what, found=cell)
            values[row, column] = float(cell)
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
        text = read_regular_file(path, LabelsFileError, "labels file").decode("utf-8")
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
