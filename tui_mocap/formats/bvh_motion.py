"""The MOTION block of a BVH file, read a block of lines at a time into one preallocated array.

The frames are never held as a whole text next to all their numbers: each block of about
:data:`BLOCK_BYTES` is counted (tokens per line, vectorised) and converted by numpy into its
rows of the result, so the peak is the result plus a few blocks, whatever the file's size.
Problems are remembered in the order they are found and reported by priority, as one pass
over the whole text would: too few frames first, then a row of the wrong width, then a value
that is not a number, each located at its line and column.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import BvhError
from .text import describe_bad_number, floats_or_none, is_number, tokens_with_columns

# Small next to any real take, large enough that numpy's per-call cost vanishes.
BLOCK_BYTES = 1 << 18

# A block of whole lines: the bytes numpy reads, and the text they came from when there is one
# (so that an error quotes the characters the user wrote; None means decode the bytes).
Block = tuple[bytes, "str | None"]
MakeError = Callable[..., BvhError]


def text_blocks(text: str, start: int, size: int | None = None) -> Iterator[Block]:
    """``text[start:]`` as blocks of whole lines; Latin-1 with replacement keeps one byte per character.

    >>> [block for block, _ in text_blocks("1 2\\n3 4\\n5 6", 0, size=5)]
    [b'1 2\\n', b'3 4\\n', b'5 6']
    """
    size = size or BLOCK_BYTES
    while start < len(text):
        stop = _block_end(text, start, size)
        piece = text[start:stop]
        yield piece.encode("latin-1", "replace"), piece
        start = stop


def _block_end(text: str, start: int, size: int) -> int:
    if start + size >= len(text):
        return len(text)
    newline = text.rfind("\n", start, start + size)
    if newline < 0:  # a line longer than a block: take the whole line
        newline = text.find("\n", start + size)
        return len(text) if newline < 0 else newline + 1
    return newline + 1


def byte_blocks(first: bytes, read: Callable[[int], bytes], size: int | None = None) -> Iterator[Block]:
    """``first`` and then whatever ``read(size)`` gives, as blocks of whole lines.

    >>> parts = iter([b" 4\\n5 ", b"6\\n", b""])
    >>> [block for block, _ in byte_blocks(b"1 2\\n3", lambda size: next(parts), size=2)]
    [b'1 2\\n', b'3 4\\n', b'5 6\\n']
    """
    size = size or BLOCK_BYTES
    carry = first
    while True:
        more = read(size)
        if not more:
            if carry:
                yield carry, None
            return
        newline = more.rfind(b"\n")
        if newline < 0:
            carry += more
            continue
        # Cut ``first`` too, so that one huge first piece never becomes one huge block.
        data = carry + more[:newline + 1]
        carry = more[newline + 1:]
        begin = 0
        while len(data) - begin > 2 * size:
            cut = data.rfind(b"\n", begin, begin + size) + 1 or data.find(b"\n", begin + size) + 1
            yield data[begin:cut], None
            begin = cut
        yield data[begin:], None


def row_token_counts(block: bytes) -> np.ndarray:
    """Whitespace-separated tokens on each line of ``block`` (one count per line), vectorised.

    >>> row_token_counts(b"1 2 3\\n\\n  4\\t5\\r\\n6").tolist()
    [3, 0, 2, 1]
    """
    data = np.frombuffer(block, dtype=np.uint8)
    blank = data <= 32  # space, tab, CR, LF and other controls all separate numbers
    if blank.size == 0:
        return np.zeros(1, np.int64)
    token_starts = np.flatnonzero(np.concatenate([[not blank[0]], blank[:-1] > blank[1:]]))
    # Tokens before each newline, differenced: per-line counts from one lookup per line.
    before = np.searchsorted(token_starts, np.flatnonzero(data == 10))
    return np.diff(np.concatenate([[0], before, [token_starts.size]]))


def floats_of(block: bytes, count: int) -> np.ndarray | None:
    """All numbers of ``block`` in one numpy call, if there are ``count`` and all are finite and sane.

    >>> floats_of(b"1 2.5\\n-3e-015\\n", 3).tolist(), floats_of(b"1 x", 2), floats_of(b"1 nan", 2), floats_of(b"1 2x", 2)
    ([1.0, 2.5, -3e-15], None, None, None)
    """
    values = floats_or_none(block)
    return values if values is not None and values.size == count else None


def first_bad_value(line: str) -> tuple[str, int] | None:
    """The first token of ``line`` that is not a sane number, and its 1-based column.

    >>> first_bad_value("1 2 ٥ x"), first_bad_value("1 2")
    (('٥', 5), None)
    """
    return next(((token, column) for token, column in tokens_with_columns(line) if not is_number(token)), None)


@dataclass
class _Problems:
    """The first row of the wrong width and the first bad value among the declared frames."""

    wrong_width: tuple[int, int, int] | None = None  # (1-based line, row number, values on it)
    bad_value: tuple[int, str, int] | None = None  # (1-based line, token, column)


class MotionRows:
    """Fills a (frames, channels) array from blocks of lines that follow ``Frame Time:``.

    ``first_line`` is the 0-based number of the first line of the first block; ``capacity``
    bounds the rows allocated up front (a huge declared count allocates nothing it cannot fill).
    """

    def __init__(self, declared: int, channel_count: int, first_line: int, capacity: int) -> None:
        self.declared, self.channel_count = declared, channel_count
        self.values = np.empty((min(declared, max(capacity, 0)), channel_count))
        self.filled = 0  # declared frames read so far (nonblank lines, numbers or not)
        self.line = first_line
        self.problems = _Problems()
        self.extra_numeric = 0
        self.junk_line: int | None = None

    def done(self) -> bool:
        """Whether later blocks can change nothing: trailing junk was met, or the frames are all
        there and one of them is refused."""
        refused = self.problems.wrong_width is not None or self.problems.bad_value is not None
        return self.junk_line is not None or (refused and self.filled >= self.declared)

    def add(self, block: Block) -> None:
        counts = row_token_counts(block[0])
        nonblank = np.flatnonzero(counts)
        wanted = min(self.declared - self.filled, nonblank.size)
        if wanted:
            self._add_frames(block, counts, nonblank[:wanted], whole_block=wanted == nonblank.size)
        if nonblank.size > wanted:
            self._add_extra(block, counts, nonblank[wanted:])
        self.line += counts.size - 1

    def _add_frames(self, block: Block, counts: np.ndarray, rows: np.ndarray, whole_block: bool) -> None:
        first_row = self.filled
        self.filled += rows.size
        if self.problems.wrong_width is None:
            wrong = np.flatnonzero(counts[rows] != self.channel_count)
            if wrong.size:
                row = int(wrong[0])
                self.problems.wrong_width = (self.line + int(rows[row]) + 1, first_row + row + 1, int(counts[rows[row]]))
        if self.problems.wrong_width is not None or self.problems.bad_value is not None:
            return  # the file is refused: count the rest, convert nothing
        # The wanted rows are the block's first nonblank lines; numpy is given exactly those lines
        # (a count= would stop it inside a last token such as '0.5"junk' and take it as 0.5).
        data = block[0] if whole_block else _lines_between(block[0], 0, int(rows[-1]))
        values = floats_of(data, rows.size * self.channel_count)
        if values is None:
            self._find_bad_value(block, rows)
            return
        if self.filled > self.values.shape[0]:  # the file held more than its size said
            grown = np.empty((min(self.declared, 2 * self.filled), self.channel_count))
            grown[:first_row] = self.values[:first_row]
            self.values = grown
        self.values[first_row:self.filled] = values.reshape(rows.size, self.channel_count)

    def _find_bad_value(self, block: Block, rows: np.ndarray) -> None:
        lines = _split_lines(block)
        for row in rows.tolist():
            found = first_bad_value(lines[row])
            if found is not None:
                self.problems.bad_value = (self.line + row + 1, *found)
                return
        self.problems.bad_value = (self.line + int(rows[0]) + 1, "", 1)

    def _add_extra(self, block: Block, counts: np.ndarray, rows: np.ndarray) -> None:
        if self.junk_line is not None:
            return
        right_width = counts[rows] == self.channel_count
        clean = int(rows.size if right_width.all() else np.argmin(right_width))
        if clean and floats_of(_lines_between(block[0], int(rows[0]), int(rows[clean - 1])), clean * self.channel_count) is not None:
            self.extra_numeric += clean
            if clean == rows.size:
                return
            rows = rows[clean:]
        lines = _split_lines(block)
        for row in rows.tolist():
            if counts[row] == self.channel_count and first_bad_value(lines[row]) is None:
                self.extra_numeric += 1
            else:
                self.junk_line = self.line + row + 1
                return

    def result(self, make_error: MakeError, frames_at: tuple[int, int]) -> tuple[np.ndarray, list[str]]:
        """The values and the warnings about lines after them; ``make_error`` builds a located error."""
        declared, width = self.declared, self.channel_count
        if self.filled < declared:
            raise make_error(*frames_at, f"'Frames: {declared}' declared but only {self.filled} frames found",
                             found=f"{self.filled} frames", expected=f"{declared} frames")
        if self.problems.wrong_width is not None:
            line, row, found = self.problems.wrong_width
            raise make_error(line, 1, f"motion row {row} has {found} values but the hierarchy has {width} channels",
                             found=f"{found} values", expected=f"{width} values")
        if self.problems.bad_value is not None:
            line, token, column = self.problems.bad_value
            if not token:
                raise make_error(line, 1, "the motion data could not be read", expected="numbers")
            raise make_error(line, column, f"{describe_bad_number(token)} in the motion data", found=token, expected="a finite number")
        warnings = []
        if self.extra_numeric:
            warnings.append(f"{self.extra_numeric} data line(s) after the {declared} declared frames were ignored (Frames: says {declared})")
        if self.junk_line is not None:
            warnings.append(f"line {self.junk_line}: trailing lines after the motion data were ignored")
        values = self.values if self.values.shape[0] == declared else self.values[:declared].copy()
        return values, warnings


def _split_lines(block: Block) -> list[str]:
    """The block's lines as the user wrote them (bytes read from a file: UTF-8, else Latin-1)."""
    data, text = block
    if text is not None:
        return text.split("\n")
    return [_decoded(line) for line in data.split(b"\n")]


def _decoded(line: bytes) -> str:
    try:
        return line.decode("utf-8")
    except UnicodeDecodeError:
        return line.decode("latin-1")


def _lines_between(data: bytes, first: int, last: int) -> bytes:
    """Lines ``first`` to ``last`` (0-based, inclusive) of ``data``.

    >>> _lines_between(b"a\\nb\\nc\\nd", 1, 2), _lines_between(b"a\\nb", 0, 1)
    (b'b\\nc\\n', b'a\\nb')
    """
    newlines = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == 10)
    start = int(newlines[first - 1]) + 1 if first > 0 else 0
    stop = int(newlines[last]) + 1 if last < newlines.size else len(data)
    return data[start:stop]


def read_motion_rows(blocks: Iterator[Block], declared: int, channel_count: int, first_line: int, capacity: int,
                     make_error: MakeError, frames_at: tuple[int, int]) -> tuple[np.ndarray, list[str]]:
    """The declared frames of ``blocks`` as a (declared, channel_count) array, and warnings about the rest.

    ``frames_at`` is the line and column of the ``Frames:`` value, where a shortfall is reported.
    """
    rows = MotionRows(declared, channel_count, first_line, capacity)
    for block in blocks:
        rows.add(block)
        if rows.done():
            break
    return rows.result(make_error, frames_at)
