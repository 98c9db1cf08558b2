"""``project.lock``: one running tui-mocap writes a project at a time.

The lock file says who holds the project (pid, host, command, since). A second session
is told so and may open the project read-only. A lock whose process is gone (same host,
no such pid) is stale and is taken over; so is a lock file that cannot be read (a crash
between creating and writing it).
"""

from __future__ import annotations

import json
import os
import socket
import stat
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..atomic import atomic_write_text
from .errors import ProjectLockedError

LOCK_FILE = "project.lock"


@dataclass(frozen=True)
class LockHolder:
    pid: int
    host: str
    command: str
    since: str  # UTC, ISO 8601

    def describe(self) -> str:
        """Who holds it, for the message a second session shows.

        >>> LockHolder(12, "studio", "tui-mocap markup horse.mocap", "2026-12-15T20:00:00Z").describe()
        'tui-mocap markup horse.mocap (pid 12 on studio, since 2026-12-15T20:00:00Z)'
        """
        return f"{self.command} (pid {self.pid} on {self.host}, since {self.since})"


def _this_process(command: str) -> LockHolder:
    return LockHolder(os.getpid(), socket.gethostname(), command,
                      time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    except OSError:
        return False
    return True


MAX_LOCK_BYTES = 64 * 1024  # a lock holds four short fields


class UnreadableLock(Exception):
    """``project.lock`` exists but is no lock this tool wrote (garbage, a fifo, a link)."""


def _lock_text(path: Path) -> str | None:
    """The lock file's text, None when there is none; never blocks (a fifo), never follows
    a link (out of the folder), never reads more than :data:`MAX_LOCK_BYTES`."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        descriptor = os.open(path, flags)
    except FileNotFoundError:
        return None
    except OSError as error:  # a link (ELOOP with O_NOFOLLOW), no permission
        raise UnreadableLock(str(error)) from None
    with os.fdopen(descriptor, "rb") as stream:
        if not stat.S_ISREG(os.fstat(descriptor).st_mode):
            raise UnreadableLock("not a regular file")
        raw = stream.read(MAX_LOCK_BYTES + 1)
    if len(raw) > MAX_LOCK_BYTES:
        raise UnreadableLock(f"larger than {MAX_LOCK_BYTES} bytes")
    return raw.decode("utf-8", errors="replace")


def _parse_holder(text: str) -> LockHolder:
    """The holder a lock's text names (``UnreadableLock`` when it names none).

    >>> _parse_holder('{"pid": 12, "host": "studio", "command": "tui-mocap markup", "since": "x"}').pid
    12
    """
    try:
        data = json.loads(text)
        holder = LockHolder(int(data["pid"]), str(data["host"])[:200], str(data["command"])[:400], str(data["since"])[:40])
    except (ValueError, KeyError, TypeError, RecursionError, OverflowError) as error:
        raise UnreadableLock(f"not a lock ({str(error)[:80]})") from None
    if not 0 < holder.pid < 2**31:
        raise UnreadableLock(f"not a process id: {holder.pid}")
    return holder


def lock_state(folder: Path) -> tuple[LockHolder | None, bool]:
    """(who holds the project or None, whether a lock file is there that names nobody: an
    unreadable one, or one whose process is gone)."""
    try:
        text = _lock_text(Path(folder) / LOCK_FILE)
        if text is None:
            return None, False
        holder = _parse_holder(text)
    except UnreadableLock:
        return None, True
    if holder.host == socket.gethostname() and holder.pid != os.getpid() and not _pid_alive(holder.pid):
        return None, True
    return holder, False


def read_holder(folder: Path) -> LockHolder | None:
    """Who holds the project, or None when nobody does (or the lock is stale or unreadable)."""
    return lock_state(folder)[0]


class ProjectLock:
    """Held while a session may write the project; :meth:`release` (or exiting the
    ``with`` block) gives it back. Taking a lock this process holds already is allowed."""

    def __init__(self, folder: str | Path, command: str | None = None, take_over: bool = True) -> None:
        self.folder = Path(folder)
        self.command = command or " ".join(["tui-mocap", *sys.argv[1:]])
        self.take_over = take_over  # False: a stale or unreadable lock is left as it is, and refuses
        self.held = False

    def acquire(self) -> ProjectLock:
        lock_path = self.folder / LOCK_FILE
        if os.path.islink(lock_path):  # writing the lock through it would overwrite what it points to
            raise ProjectLockedError(lock_path, None, None,  # type: ignore[arg-type]
                                     f"is a link (to {os.readlink(lock_path)}), not a lock of its own; left as it is")
        holder, stale = lock_state(self.folder)
        if stale and not self.take_over:
            raise ProjectLockedError(self.folder / LOCK_FILE, None, None,  # type: ignore[arg-type]
                                     "holds no running session's lock (unreadable, or its process is gone); left as it is")
        if holder is not None and holder.pid != os.getpid():
            raise ProjectLockedError(
                self.folder / LOCK_FILE, None, None,  # type: ignore[arg-type]
                f"the project is in use by {holder.describe()}; close it there, or open this one read-only "
                "(--read-only); if that process is gone from another machine, delete this file")
        mine = _this_process(self.command)
        atomic_write_text(self.folder / LOCK_FILE, json.dumps(mine.__dict__) + "\n")
        again = read_holder(self.folder)  # two takers at once: the last rename wins, the other learns it
        if again is not None and again.pid != os.getpid():
            raise ProjectLockedError(self.folder / LOCK_FILE, None, None, f"the project is in use by {again.describe()}")
        self.held = True
        return self

    def release(self) -> None:
        if not self.held:
            return
        self.held = False
        try:
            text = _lock_text(self.folder / LOCK_FILE)
            holder = _parse_holder(text) if text is not None else None
            if holder is not None and holder.pid == os.getpid() and holder.host == socket.gethostname():
                os.unlink(self.folder / LOCK_FILE)
        except (OSError, UnreadableLock):
            pass

    def __enter__(self) -> ProjectLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
