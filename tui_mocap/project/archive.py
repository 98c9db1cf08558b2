"""The project's numpy archives (``markup.npz``, ``history.npz``, ``cache/*.npz``) read as
input that may be hostile: a regular file opened without blocking (a fifo never stalls
a command), and every array's ``.npy`` header read and checked before a byte of the array
is allocated. An array must hold exactly the bytes its header claims, so no header can
ask for more memory than the file holds; the caller checks the shape against what the
project allows (its frames and joints) before reading the array itself.
"""

from __future__ import annotations

import os
import stat
import struct
import zipfile
from dataclasses import dataclass
from math import prod
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..bounded_input import human_size, special_file_kind

NPY_MAGIC = b"\x93NUMPY"
ZIP_MAGIC = b"PK"


class ArchiveProblem(Exception):
    """What is wrong with an archive: ``where`` is ``$`` (the whole file) or ``$.NAME`` (an array)."""

    def __init__(self, where: str, message: str) -> None:
        super().__init__(f"{where}: {message}")
        self.where = where
        self.message = message


@dataclass(frozen=True)
class ArrayHeader:
    """What a member's ``.npy`` header claims, checked against the bytes the member holds."""

    shape: tuple[int, ...]
    dtype: np.dtype

    def describe(self) -> str:
        """The claim as a message shows it.

        >>> ArrayHeader((12, 29, 2), np.dtype("<f8")).describe()
        'float64 shaped (12, 29, 2)'
        """
        return f"{self.dtype} shaped {self.shape}"


def open_regular(path: Path, what: str) -> BinaryIO:
    """``path`` opened for reading if it is a regular file; never blocks (``O_NONBLOCK``:
    a fifo put there between the check and the open cannot stall us either)."""
    try:
        status = os.stat(path)
    except FileNotFoundError:
        raise ArchiveProblem("$", f"no such file (the project's {what})") from None
    except OSError as error:
        raise ArchiveProblem("$", f"cannot read {what}: {error.strerror or error}") from None
    kind = special_file_kind(status.st_mode)
    if kind is not None:
        raise ArchiveProblem("$", f"is {kind}, not a {what}: only regular files are read")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        descriptor = os.open(path, flags)
    except OSError as error:
        raise ArchiveProblem("$", f"cannot read {what}: {error.strerror or error}") from None
    stream = os.fdopen(descriptor, "rb")
    if not stat.S_ISREG(os.fstat(descriptor).st_mode):  # swapped for another kind of file since the check
        stream.close()
        raise ArchiveProblem("$", f"is not a regular file, not a {what}: only regular files are read")
    return stream


def _parse_header(member: BinaryIO, size: int) -> tuple[ArrayHeader, int]:
    """The header of a ``.npy`` member and the offset of its data; refuses object arrays
    and claims that do not match the member's size."""
    try:
        version = np.lib.format.read_magic(member)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(member)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(member)
        else:
            raise ValueError(f".npy format version {version[0]}.{version[1]}, not 1.0 or 2.0")
    except (ValueError, EOFError, OSError, SyntaxError, TypeError) as error:
        raise ValueError(f"not a numpy array ({str(error)[:120]})") from None
    if dtype.hasobject:
        raise ValueError("holds Python objects (pickled data is never read)")
    header = ArrayHeader(tuple(int(n) for n in shape), dtype)
    offset = member.tell()
    claimed = prod(header.shape) * dtype.itemsize  # Python integers: no overflow on any claim
    if offset + claimed != size:
        raise ValueError(f"its header claims {header.describe()} ({human_size(claimed)}) but it holds "
                         f"{human_size(max(size - offset, 0))}")
    return header, offset


class SafeArchive:
    """A numpy archive whose arrays are read one by one, each header checked first::

        with SafeArchive(path, "a mark-up") as archive:
            header = archive.header("points")   # shape and dtype, nothing allocated
            points = archive.array("points")    # only once the shape was found fitting
    """

    def __init__(self, path: Path, what: str) -> None:
        self.path = Path(path)
        self.what = what
        self._stream = open_regular(self.path, what)
        try:
            start = self._stream.read(len(NPY_MAGIC))
            self._stream.seek(0)
            if start == NPY_MAGIC:
                raise ArchiveProblem("$", f"a single numpy array (.npy), not a {what} (a .npz archive of arrays)")
            if not start.startswith(ZIP_MAGIC):
                raise ArchiveProblem("$", f"not a {what}: not a numpy archive (.npz)")
            self._zip = zipfile.ZipFile(self._stream)
            self._members = {info.filename.removesuffix(".npy"): info for info in self._zip.infolist()
                             if info.filename.endswith(".npy")}
        except ArchiveProblem:
            self._stream.close()
            raise
        except (zipfile.BadZipFile, OSError, ValueError, EOFError, NotImplementedError, struct.error, OverflowError) as error:
            self._stream.close()
            raise ArchiveProblem("$", f"not a readable {what} ({str(error)[:160]})") from None
        self._headers: dict[str, tuple[ArrayHeader, int]] = {}

    def __enter__(self) -> SafeArchive:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._zip.close()
        self._stream.close()

    @property
    def names(self) -> list[str]:
        return list(self._members)

    def __contains__(self, name: str) -> bool:
        return name in self._members

    def header(self, name: str) -> ArrayHeader:
        """The checked header of array ``name`` (``ArchiveProblem`` at ``$.NAME`` when it is
        missing, malformed, pickled or claims more bytes than it holds)."""
        if name not in self._headers:
            info = self._members.get(name)
            if info is None:
                raise ArchiveProblem(f"$.{name}", "missing")
            try:
                with self._zip.open(info) as member:
                    self._headers[name] = _parse_header(member, info.file_size)
            except ValueError as error:  # what the header claims (zipfile's own errors are not ValueErrors)
                raise ArchiveProblem(f"$.{name}", str(error)[:300]) from None
            except (OSError, EOFError, zipfile.BadZipFile, NotImplementedError, RuntimeError, struct.error) as error:
                raise ArchiveProblem(f"$.{name}", f"cannot be read ({str(error)[:200]})") from None
        return self._headers[name][0]

    def array(self, name: str, max_bytes: int | None = None) -> np.ndarray:
        """Array ``name``; its header is checked first (and its size against ``max_bytes``)."""
        header = self.header(name)
        size = prod(header.shape) * header.dtype.itemsize
        if max_bytes is not None and size > max_bytes:
            raise ArchiveProblem(f"$.{name}", f"{header.describe()} is {human_size(size)}, over the "
                                 f"{human_size(max_bytes)} this file may hold")
        try:
            with self._zip.open(self._members[name]) as member:
                return np.lib.format.read_array(member, allow_pickle=False)
        except (ValueError, OSError, EOFError, zipfile.BadZipFile, NotImplementedError, RuntimeError, struct.error) as error:
            raise ArchiveProblem(f"$.{name}", f"cannot be read ({str(error)[:200]})") from None

    def scalar_text(self, name: str, max_chars: int) -> str:
        """A text array of shape () (a JSON document, a name), at most ``max_chars`` long."""
        header = self.header(name)
        if header.shape != () or header.dtype.kind != "U":
            raise ArchiveProblem(f"$.{name}", f"expected text, found {header.describe()}")
        if header.dtype.itemsize // 4 > max_chars:
            raise ArchiveProblem(f"$.{name}", f"text of {header.dtype.itemsize // 4} characters, over the {max_chars} read")
        return str(self.array(name))

    def scalar_whole(self, name: str) -> int:
        """A whole number of shape ()."""
        header = self.header(name)
        if header.shape != () or header.dtype.kind not in "iu":
            raise ArchiveProblem(f"$.{name}", f"expected a whole number, found {header.describe()}")
        return int(self.array(name))
