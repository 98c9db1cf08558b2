"""Half-block pictures within a bandwidth budget: what a picture costs the terminal, and
how to send less of it.

A terminal receives, for every run of equal cells, one colour escape sequence, a reset and
the run's characters; a row that did not change need not be sent at all. So a picture gets
cheaper by (a) repainting only the rows that changed, up to their last changed cell, (b)
coarser colours, so that neighbouring cells share one sequence and small changes (noise,
compression) no longer change a cell, and (c) holding a cell whose new colour is within a
tolerance of the one shown. :func:`reduce_picture` does all three on the packed keys of
:mod:`.halfblock`; :class:`~.budget.PictureBudget` decides how far to go and when a frame
may be sent at all.

Plain numpy, no terminal: the painter turns keys into text.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_BITS = 5
_CHANNEL = (1 << _BITS) - 1
# Bit offsets of the six 5-bit channels of a key: top r, g, b then bottom r, g, b.
_SHIFTS = np.array([25, 20, 15, 10, 5, 0], np.uint32)

# Bytes a terminal receives per run of cells, as Textual writes these pictures: the colour
# sequence and the reset, ``\x1b[38;2;r;g;b;48;2;r;g;bm`` ... ``\x1b[0m`` for half blocks
# (foreground and background), ``\x1b[48;2;r;g;bm`` for a flat run of spaces. Per cell: the
# upper half block is 3 bytes of UTF-8, a space 1.
RUN_BYTES = {"truecolor": 38, "256": 24, "standard": 16}
FLAT_RUN_BYTES = {"truecolor": 22, "256": 15, "standard": 12}
HALF_BLOCK_BYTES, SPACE_BYTES = 3, 1
ROW_BYTES = 8  # the cursor move before each repainted row

# The colours a 256-colour terminal can show are (mostly) the 6x6x6 cube: finer levels
# only make neighbouring cells differ in their escape sequences, not on the screen.
CUBE_LEVELS = 6


def channels(keys: np.ndarray) -> np.ndarray:
    """The six 5-bit channels of packed keys, on a new last axis (top rgb, bottom rgb).

    >>> channels(np.array([(31 << 25) | 7], np.uint32)).tolist()
    [[31, 0, 0, 0, 0, 7]]
    """
    return ((keys[..., None] >> _SHIFTS) & _CHANNEL).astype(np.int16)


def pack_channels(values: np.ndarray) -> np.ndarray:
    """Inverse of :func:`channels`.

    >>> keys = np.array([[123456789, 5]], np.uint32)
    >>> bool((pack_channels(channels(keys)) == keys).all())
    True
    """
    return np.bitwise_or.reduce(values.astype(np.uint32) << _SHIFTS, axis=-1)


def level_table(levels: int) -> np.ndarray:
    """For each 5-bit value, the nearest of ``levels`` evenly spaced values (still 5-bit,
    so the painter's colours and its style cache stay as they are).

    >>> level_table(2).tolist() == [0] * 16 + [31] * 16
    True
    >>> level_table(32).tolist() == list(range(32))
    True
    """
    steps = np.rint(np.arange(_CHANNEL + 1) * (levels - 1) / _CHANNEL)
    return np.rint(steps * _CHANNEL / (levels - 1)).astype(np.int16)


# Ordered (Bayer) dithering thresholds over 4x4 pixels, centred on zero, in steps.
_BAYER = (np.array([[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]]) + 0.5) / 16 - 0.5


def dither_offsets(rows: int, cols: int, levels: int) -> np.ndarray:
    """Per-cell, per-channel offsets (5-bit units) that spread quantisation error over
    a 4x4 pattern of half-block pixels; top and bottom halves use alternate pattern rows.

    >>> dither_offsets(2, 3, 6).shape
    (2, 3, 6)
    """
    step = _CHANNEL / (levels - 1)
    pixel_rows = np.arange(2 * rows).reshape(rows, 2) % 4
    pattern = _BAYER[pixel_rows[..., None], (np.arange(cols) % 4)[None, None, :]]  # rows, 2, cols
    halves = np.moveaxis(pattern, 1, -1) * step  # rows, cols, 2
    return np.repeat(halves, 3, axis=-1)


@dataclass(frozen=True)
class Quality:
    """How a picture is reduced: colour levels per channel, the tolerance (5-bit units)
    under which a cell keeps what it shows (past half a level's step, so that a value
    wavering about a boundary does not flip), ordered dithering, the picture's linear scale,
    wide cells; ``cost`` is what it was seen to cost against the top of its ladder."""

    levels: int = 32
    hold: int = 0
    dither: bool = False
    scale: float = 1.0
    pairs: bool = False
    cost: float = 1.0

    def describe(self) -> str:
        """Short words for the header.

        >>> Quality(8, 2, scale=0.75).describe()
        '8 levels, 3/4 size'
        """
        words = [] if self.levels >= 32 else [f"{self.levels} levels"]
        if self.dither:
            words.append("dithered")
        if self.pairs:
            words.append("wide cells")
        if self.scale < 1:
            words.append({0.75: "3/4 size", 0.5: "1/2 size"}.get(self.scale, f"{self.scale:g} size"))
        return ", ".join(words) or "full"


def quantise(keys: np.ndarray, quality: Quality) -> np.ndarray:
    """Keys with colours reduced to ``quality.levels`` per channel (dithered or not), the
    cells paired when ``quality.pairs``.

    >>> int(quantise(np.array([(16 << 25) | 14], np.uint32), Quality(2))[0]) == (31 << 25)
    True
    """
    if quality.pairs:
        keys = pair_cells(keys)
    if quality.levels >= _CHANNEL + 1 and not quality.dither:
        return keys
    values = channels(keys)
    if quality.dither:
        offsets = dither_offsets(keys.shape[0], keys.shape[1], quality.levels) if keys.ndim == 2 else 0
        values = np.clip(np.rint(values + offsets), 0, _CHANNEL).astype(np.int16)
    return pack_channels(level_table(quality.levels)[values])


def hold_unchanged(shown: np.ndarray | None, keys: np.ndarray, reduced: np.ndarray, tolerance: int) -> np.ndarray:
    """``reduced`` (the quantised ``keys``), except that a cell whose six channels in
    ``keys`` are all within ``tolerance`` of what is ``shown`` keeps showing that: noise,
    slow drifts and values wavering about a level's boundary cost nothing.

    >>> shown = np.array([[1 << 25, 5]], np.uint32)
    >>> hold_unchanged(shown, np.array([[2 << 25, 9]], np.uint32), np.array([[0, 8]], np.uint32), 1).tolist()
    [[33554432, 8]]
    """
    if shown is None or shown.shape != keys.shape or tolerance <= 0:
        return reduced
    close = (np.abs(channels(keys) - channels(shown)) <= tolerance).all(axis=-1)
    return np.where(close, shown, reduced)


def pair_cells(keys: np.ndarray) -> np.ndarray:
    """Each two neighbouring cells of a row show their mean colours: half the horizontal
    detail, but every run is at least two cells long, so about half the escape sequences.

    >>> pair_cells(np.array([[0, 2, 31]], np.uint32)).tolist()
    [[1, 1, 31]]
    """
    cols = keys.shape[-1] - keys.shape[-1] % 2
    if cols == 0:
        return keys
    values = channels(keys[..., :cols])
    mean = (values[..., 0::2, :] + values[..., 1::2, :] + 1) // 2
    paired = keys.copy()
    paired[..., :cols] = np.repeat(pack_channels(mean), 2, axis=-1)
    return paired


def changed_ends(shown: np.ndarray | None, keys: np.ndarray) -> np.ndarray:
    """Per row, one past the last cell that differs from what is shown (0: row unchanged);
    every row in full when nothing comparable is shown.

    >>> changed_ends(np.zeros((2, 4), np.uint32), np.array([[0, 1, 0, 0], [0, 0, 0, 0]], np.uint32)).tolist()
    [2, 0]
    """
    rows, cols = keys.shape
    if shown is None or shown.shape != keys.shape:
        return np.full(rows, cols, np.int64)
    differs = shown != keys
    last = cols - np.argmax(differs[:, ::-1], axis=1)
    return np.where(differs.any(axis=1), last, 0)


def estimate_bytes(keys: np.ndarray, ends: np.ndarray, colour_system: str = "truecolor") -> int:
    """Bytes the terminal receives to repaint each row up to ``ends[row]``: a sequence per
    run of equal cells, the cells' characters, a cursor move per row.

    >>> estimate_bytes(np.zeros((1, 10), np.uint32), np.array([10]))  # one run of spaces
    40
    >>> estimate_bytes(np.zeros((3, 10), np.uint32), np.array([0, 0, 0]))
    0
    """
    if keys.size == 0:
        return 0
    cols = keys.shape[1]
    inside = np.arange(cols)[None, :] < ends[:, None]
    starts = np.ones_like(keys, dtype=bool)
    starts[:, 1:] = keys[:, 1:] != keys[:, :-1]
    flat = (keys >> 15) == (keys & 0x7FFF)
    runs, flat_runs = int((starts & inside).sum()), int((starts & inside & flat).sum())
    glyphs = int(np.where(flat, SPACE_BYTES, HALF_BLOCK_BYTES)[inside].sum())
    system = colour_system if colour_system in RUN_BYTES else "truecolor"
    sequences = (runs - flat_runs) * RUN_BYTES[system] + flat_runs * FLAT_RUN_BYTES[system]
    return sequences + glyphs + ROW_BYTES * int((ends > 0).sum())


@dataclass(frozen=True)
class ReducedPicture:
    """Keys to show, the row ends to repaint (see :func:`changed_ends`) and their cost."""

    keys: np.ndarray
    ends: np.ndarray
    bytes: int

    @property
    def unchanged(self) -> bool:
        return not self.ends.any()


def reduce_picture(shown: np.ndarray | None, keys: np.ndarray, quality: Quality, colour_system: str = "truecolor") -> ReducedPicture:
    """The picture ``keys`` as sent at ``quality`` over what is ``shown``.

    >>> flat = np.zeros((4, 6), np.uint32)
    >>> first = reduce_picture(None, flat, Quality())
    >>> first.bytes > 0, reduce_picture(first.keys, flat, Quality()).bytes
    (True, 0)
    """
    source = pair_cells(keys) if quality.pairs else keys
    reduced = hold_unchanged(shown, source, quantise(keys, quality), quality.hold)
    ends = changed_ends(shown, reduced)
    return ReducedPicture(reduced, ends, estimate_bytes(reduced, ends, colour_system))


def ladder(colour_system: str) -> tuple[Quality, ...]:
    """The steps from the full picture down, cheapest last. A 256-colour terminal starts
    at the cube's six levels (it shows no more); wide cells, then a smaller picture, come
    when colours alone no longer pay for twelve frames a second. Each step's ``cost`` is
    the mean over the two corpus videos of its bytes a frame against the top step
    (bench/bench_bandwidth.py); the budget uses it only to guess how far to step before
    it has measured the step itself.

    >>> [q.levels for q in ladder("256")]
    [6, 6, 6, 4, 4, 3]
    """
    if colour_system == "truecolor":
        return (Quality(), Quality(16, 2, cost=0.68), Quality(8, 3, cost=0.5), Quality(CUBE_LEVELS, 4, cost=0.42),
                Quality(CUBE_LEVELS, 4, pairs=True, cost=0.25), Quality(4, 6, pairs=True, cost=0.22),
                Quality(4, 6, scale=0.75, pairs=True, cost=0.13), Quality(3, 8, scale=0.5, pairs=True, cost=0.05))
    return (Quality(CUBE_LEVELS), Quality(CUBE_LEVELS, 4, cost=0.87), Quality(CUBE_LEVELS, 4, pairs=True, cost=0.55),
            Quality(4, 6, pairs=True, cost=0.5), Quality(4, 6, scale=0.75, pairs=True, cost=0.3),
            Quality(3, 8, scale=0.5, pairs=True, cost=0.12))
