"""Atomic writes: a temporary file beside the target, then a rename.

A crash mid-write never leaves a half-written file, and readers never see one.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path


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


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a synced temporary file and a rename."""
    import tempfile  # a few milliseconds: paid by commands that write, not by every import

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        replace_with_usual_mode(temp, path)
    except BaseException:
        if os.path.exists(temp):
            os.unlink(temp)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Write UTF-8 text with ``\\n`` line ends atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))
