"""Atomic writes: a temporary file beside the target, then a rename.

A crash mid-write never leaves a half-written file, and readers never see one.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .bounded_input import special_file_kind


def _umask() -> int:
    try:  # Linux says it without changing it (os.umask would, for every thread)
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def replace_with_usual_mode(temp: str | Path, path: Path) -> None:
    """Rename ``temp`` to ``path`` with the mode a plain ``open(path, "w")`` would give.

    ``tempfile.mkstemp`` makes files only their owner may read (0600); a file written
    over keeps its mode, a new one gets 0666 less the umask.
    """
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        mode = 0o666 & ~_umask()
    os.chmod(temp, mode)
    os.replace(temp, path)


class NotAFileError(OSError):
    """The target exists and is not a regular file (a device, a fifo, a folder): a rename
    would replace it, e.g. ``/dev/null`` for root, so nothing is written."""


def refuse_special(path: Path) -> None:
    """Raise :class:`NotAFileError` if ``path`` exists and is not a regular file."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return
    kind = special_file_kind(mode, short=True)
    if kind is not None:
        raise NotAFileError(errno.EEXIST, f"is {kind}, not a file to write" if kind.startswith("a ") else f"is {kind}", str(path))


def _staged(path: Path, data: bytes) -> str:
    """A synced temporary file beside ``path`` holding ``data``."""
    import tempfile  # a few milliseconds: paid by commands that write, not by every import

    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
    except BaseException:
        os.unlink(temp)
        raise
    return temp


_NOTHING_BEFORE = ""


def _keep_old(path: Path) -> str | None:
    """A hard link to the file about to be replaced, so a failed pair can put it back;
    ``_NOTHING_BEFORE`` if there is none, None if it cannot be kept."""
    if not os.path.exists(path):
        return _NOTHING_BEFORE
    backup = f"{path.parent}/.{path.name}.{os.getpid()}.old"
    try:
        if os.path.lexists(backup):
            os.unlink(backup)
        os.link(path, backup)
    except OSError:  # no hard links here: the pair is still staged first, just not undone
        return None
    return backup


def _not_written(error: OSError, asked: Path) -> OSError:
    """``error`` told of the file the user asked for, not of the temporary file beside it
    (``.x.bvh.XXXX.tmp``) nor of nothing at all (a full disk raises without a file name).

    >>> error = _not_written(OSError(28, "No space left on device"), Path("out/walk.bvh"))
    >>> error.filename, error.strerror, type(error).__name__
    ('out/walk.bvh', 'could not be written: No space left on device', 'OSError')
    """
    if isinstance(error, NotAFileError):
        return NotAFileError(error.errno, error.strerror, str(asked))
    reason = error.strerror or str(error)
    said = reason if reason.startswith("could not be written") else f"could not be written: {reason}"
    try:
        told = type(error)(error.errno, said)
    except TypeError:  # a subclass with a constructor of its own
        told = OSError(error.errno, said)
    told.filename = str(asked)
    return told


@contextmanager
def _told_as(asked: Path) -> Iterator[None]:
    """An ``OSError`` inside names ``asked`` (see :func:`_not_written`)."""
    try:
        yield
    except OSError as error:
        raise _not_written(error, asked) from None


def atomic_write_files(files: list[tuple[Path, bytes]]) -> None:
    """Write several files all or nothing: every temporary file is complete and synced
    before the first rename, so a full disk or a failed write replaces none of them; a
    rename that fails puts back the ones already made.

    Symbolic links are written through (the file they name is replaced, the link stays).
    An ``OSError`` names the file as given in ``files``, never a temporary one.
    """
    asked = [Path(path) for path, _ in files]
    targets = [Path(os.path.realpath(path)) for path in asked]
    for name, target in zip(asked, targets):
        with _told_as(name):
            refuse_special(target)
    staged: list[str] = []
    try:
        for name, target, (_, data) in zip(asked, targets, files):
            with _told_as(name):
                staged.append(_staged(target, data))
    except BaseException:
        for temp in staged:
            os.unlink(temp)
        raise
    done: list[tuple[Path, str | None]] = []
    try:
        for name, target, temp in zip(asked, targets, staged):
            with _told_as(name):
                backup = _keep_old(target) if len(files) > 1 else None
                replace_with_usual_mode(temp, target)
            done.append((target, backup))
    except BaseException:
        for temp in staged[len(done):]:
            if os.path.exists(temp):
                os.unlink(temp)
        for target, backup in reversed(done):
            if backup == _NOTHING_BEFORE:
                os.unlink(target)
            elif backup is not None:
                os.replace(backup, target)
        raise
    for _, backup in done:
        if backup:
            os.unlink(backup)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a synced temporary file and a rename."""
    atomic_write_files([(Path(path), data)])


def atomic_write_text(path: Path, text: str) -> None:
    """Write UTF-8 text with ``\\n`` line ends atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))
