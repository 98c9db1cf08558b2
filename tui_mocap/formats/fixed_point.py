"""Rows of numbers as fixed-point text, built by numpy four bytes of text at a time.

``format_rows(values, p)`` gives exactly what ``" ".join("%.{p}f" % v for v in row)`` gives
for each row of ``np.round(values, p) + 0.0`` (what the BVH writer has always written),
at several times the speed of Python's ``%``: a value is scaled to the integer ``k`` of
its digits, and the digits of ``k`` are laid out in a byte matrix.

Why the digits of ``k`` are Python's digits: ``np.round(v, p)`` is ``r = k / 10**p`` with
``k = rint(v * 10**p)``, one correctly rounded division. For ``|k| < 2**50``, ``r`` lies
within ``2**-53 * |k| / 10**p < 0.125 * 10**-p`` of ``k / 10**p``, so correctly rounded
``%.pf`` (which Python's is) can only print ``k``'s digits. Rows holding a value outside
that range (non-finite, large, or with many decimals) are formatted by Python.
"""

from __future__ import annotations

import numpy as np

_EXACT_LIMIT = float(2**50)
_DIGIT, _MINUS, _POINT, _SPACE, _NEWLINE = 48, 45, 46, 32, 10


def round_like_writer(values: np.ndarray, precision: int) -> np.ndarray:
    """``values`` rounded to ``precision`` decimals, with ``-0`` turned into ``0``."""
    return np.round(np.asarray(values, dtype=np.float64), precision) + 0.0


def format_rows(values: np.ndarray, precision: int) -> str:
    """Each row of ``values`` as space-separated ``%.{precision}f`` numbers, one line per row.

    Every line ends with ``\\n``; a table with no rows gives ``""``.

    >>> format_rows(np.array([[1.25, -0.0004, 10.0], [-3.5, 2e-7, 123456.789]]), 3)
    '1.250 0.000 10.000\\n-3.500 0.000 123456.789\\n'
    >>> format_rows(np.array([[0.5, 1.5, -2.5]]), 0)
    '0 2 -2\\n'
    """
    return format_rows_ascii(values, precision).decode("latin-1")


def format_rows_ascii(values: np.ndarray, precision: int) -> bytes:
    """:func:`format_rows` as ASCII bytes, ready to write."""
    values = np.asarray(values, dtype=np.float64)
    frames, columns = values.shape
    if frames == 0:
        return b""
    if columns == 0:
        return b"\n" * frames
    # A block's temporaries stay in the cache; the whole table's would not.
    step = max(1, BLOCK_VALUES // columns)
    return b"".join(_format_block(values[start:start + step], precision) for start in range(0, frames, step))


BLOCK_VALUES = 1 << 13


def _format_block(values: np.ndarray, precision: int) -> bytes:
    # What np.round(values, precision) computes, kept as the integer it divides by 10**p.
    scale = float(10**precision)
    with np.errstate(invalid="ignore", over="ignore"):
        scaled = np.rint(values.ravel() * scale)
        magnitude = np.abs(scaled)
        if magnitude.max() < _EXACT_LIMIT:  # False for inf and nan too
            return _digit_matrix(scaled, magnitude, precision, values.shape[1])
        exact = magnitude < _EXACT_LIMIT
    rounded = round_like_writer(values, precision)
    exact_rows = exact.reshape(values.shape).all(axis=1)
    row_format = " ".join([f"%.{precision}f"] * values.shape[1])
    pieces: list[bytes] = []
    for row, row_is_exact in zip(rounded, exact_rows.tolist()):  # rare: only blocks holding an inexact value
        if row_is_exact:
            scaled = np.rint(row * scale)
            pieces.append(_digit_matrix(scaled, np.abs(scaled), precision, row.size))
        else:
            pieces.append((row_format % tuple(row.tolist()) + "\n").encode("latin-1"))
    return b"".join(pieces)


def _digit_lookups() -> tuple[np.ndarray, np.ndarray]:
    """Little-endian quads, the pieces of a number's whole part: ``full[i]`` is ``i`` as 4 digits
    (``0042``); ``lead[sign, i]`` is ``i`` without leading zeros, right-aligned after zero bytes,
    with a ``-`` before it when ``sign`` and it fits (``\\0\\0-7``)."""
    value = np.arange(10_000)
    digit_bytes = np.stack([_DIGIT + (value // 10**place) % 10 for place in (3, 2, 1, 0)], axis=1).astype(np.uint8)
    full = digit_bytes.view("<u4").ravel().copy()
    length = 1 + (value >= 10) + (value >= 100) + (value >= 1000)
    lead = np.zeros((2, value.size, 4), dtype=np.uint8)
    for position in range(4):
        shown = position >= 4 - length
        lead[:, :, position] = np.where(shown, digit_bytes[:, position], 0)
    short = length < 4
    lead[1, short, 3 - length[short]] = _MINUS
    return full, lead.view("<u4")[..., 0].copy()


_LOOKUPS: tuple[np.ndarray, np.ndarray] | None = None
_SIGN_QUAD = _MINUS << 24  # "\0\0\0-"


def _digit_matrix(scaled: np.ndarray, magnitude: np.ndarray, precision: int, columns: int) -> bytes:
    """The text of whole numbers ``scaled`` (digits of values times ``10**precision``; ``magnitude``
    holds their absolute values).

    Each value gets a row of a byte matrix of 4-byte quads: its sign and whole digits
    right-aligned, then point, decimals and separator, so that every quad is one table
    lookup and one numpy write. The zero bytes left of short numbers and after the
    separator are squeezed out at the end.
    """
    global _LOOKUPS
    if _LOOKUPS is None:
        _LOOKUPS = _digit_lookups()
    full, lead = _LOOKUPS
    lead = lead.ravel()
    negative = scaled < 0
    lead_row = negative * np.uint32(10_000)
    unit = 10**precision
    whole_float = np.floor(magnitude / unit)
    largest = int(whole_float.max())
    quads = (len(str(largest)) + 1 + 3) // 4  # digits and sign
    tail = _tail_quads(precision)
    count = scaled.size
    matrix = np.empty((count, 4 * (quads + len(tail))), dtype=np.uint8)
    as_quads = matrix.view(np.uint32)
    whole_type = _narrowest(largest)
    whole = whole_float.astype(whole_type)
    for index in range(quads):  # quad ``index`` counted from the units digit leftwards
        low = 10 ** (4 * index)
        above_low = whole // whole_type(low) if index else whole
        # numpy's integer % is slow: x - (x // n) * n, and nothing at all where x < n is known
        chunk = above_low if index + 1 == quads and largest < low * 10_000 else above_low - (above_low // whole_type(10_000)) * whole_type(10_000)
        text = lead[lead_row + chunk]
        if index:
            above = whole >= low
            text = np.where(whole >= low * 10_000, full[chunk], np.where(above, text, 0))
            text = np.where(~above & negative & (whole >= low // 10), _SIGN_QUAD, text)
        if index + 1 < quads:  # a number with more digits: this quad is full, its sign is further left
            text = np.where(whole >= low * 10_000, full[chunk], text)
        as_quads[:, quads - 1 - index] = text
    end_of_row = _ends_of_rows(count, columns)
    fraction = (magnitude - whole_float * unit).astype(_narrowest(unit))  # exact: all below 2**50
    digits_left = precision
    for slot, (digits, with_separator, table) in enumerate(tail, start=quads):
        if not digits:  # the separator alone
            as_quads[:, slot] = table[end_of_row]
            continue
        digits_left -= digits
        if digits_left:  # left to right, so each group is below 10**digits without a %
            below = fraction.dtype.type(10**digits_left)
            group = fraction // below
            fraction = fraction - group * below
        else:
            group = fraction
        as_quads[:, slot] = table[group * fraction.dtype.type(2) + end_of_row] if with_separator else table[group]
    return _squeeze(matrix)


_TAILS: dict[int, list[tuple[int, bool, np.ndarray]]] = {}


def _tail_quads(precision: int) -> list[tuple[int, bool, np.ndarray]]:
    """The 4-byte pieces of ``.DDDD...D`` and the separator after a number's whole part.

    Each piece: how many decimals it holds, whether it ends in the separator, and its table
    (indexed by those decimals' value, times 2 plus 1 at the end of a row if it holds the
    separator). Zero bytes pad the last piece.
    """
    if precision not in _TAILS:
        text_slots = ["."] * (precision > 0) + ["d"] * precision + ["s"]
        pieces = []
        for start in range(0, len(text_slots), 4):
            slots = text_slots[start:start + 4]
            digits = slots.count("d")
            with_separator = "s" in slots
            value = np.arange(10**digits)
            quad = np.zeros((value.size, 4), dtype=np.uint8)
            digit_place = digits
            for position, slot in enumerate(slots):
                if slot == ".":
                    quad[:, position] = _POINT
                elif slot == "d":
                    digit_place -= 1
                    quad[:, position] = _DIGIT + (value // 10**digit_place) % 10
            table = quad.view("<u4").ravel()
            if with_separator:
                sep_position = slots.index("s")
                both = np.repeat(quad, 2, axis=0)
                both[0::2, sep_position] = _SPACE
                both[1::2, sep_position] = _NEWLINE
                table = both.view("<u4").ravel()
            pieces.append((digits, with_separator, table.copy()))
        _TAILS[precision] = pieces
    return _TAILS[precision]


_ENDS_OF_ROWS: dict[tuple[int, int], np.ndarray] = {}


def _ends_of_rows(count: int, columns: int) -> np.ndarray:
    """1 for the last value of each row of ``count`` values in rows of ``columns``, else 0 (kept for the next block)."""
    key = (count, columns)
    if key not in _ENDS_OF_ROWS:
        if len(_ENDS_OF_ROWS) > 8:
            _ENDS_OF_ROWS.clear()
        ends = np.zeros(count, dtype=np.uint32)
        ends.reshape(-1, columns)[:, -1] = 1
        _ENDS_OF_ROWS[key] = ends
    return _ENDS_OF_ROWS[key]


def _squeeze(matrix: np.ndarray) -> bytes:
    flat = matrix.ravel()
    return flat[flat != 0].tobytes()


def _narrowest(largest: int) -> type:
    return np.uint32 if largest < 2**32 else np.uint64
