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


def read_holder(folder: Path) -> LockHolder | None:
    """Who holds the project, or None when nobody does (or the lock is stale)."""
    try:
        data = json.loads((Path(folder) / LOCK_FILE).read_text(encoding="utf-8"))
        holder = LockHolder(int(data["pid"]), str(data["host"]), str(data["command"]), str(data["since"]))
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        return None  # unreadable: a crash while writing it
    if holder.host == socket.gethostname() and holder.pid != os.getpid() and not _pid_alive(holder.pid):
        return None
    return holder


class ProjectLock:
    """Held while a session may write the project; :meth:`release` (or exiting the
    ``with`` block) gives it back. Taking a lock this process holds already is allowed."""

    def __init__(self, folder: str | Path, command: str | None = None) -> None:
        self.folder = Path(folder)
        self.command = command or " ".join(["tui-mocap", *sys.argv[1:]])
        self.held = False

    def acquire(self) -> ProjectLock:
        holder = read_holder(self.folder)
        if holder is not None and holder.pid != os.getpid():
            raise ProjectLockedError(
                self.folder / LOCK_FILE, 0, 0,
                f"the project is in use by {holder.describe()}; close it there, or open this one read-only "
                "(--read-only); if that process is gone from another machine, delete this file")
        mine = _this_process(self.command)
        atomic_write_text(self.folder / LOCK_FILE, json.dumps(mine.__dict__) + "\n")
        again = read_holder(self.folder)  # two takers at once: the last rename wins, the other learns it
        if again is not None and again.pid != os.getpid():
            raise ProjectLockedError(self.folder / LOCK_FILE, 0, 0, f"the project is in use by {again.describe()}")
        self.held = True
        return self

    def release(self) -> None:
        if not self.held:
            return
        self.held = False
        try:
            data = json.loads((self.folder / LOCK_FILE).read_text(encoding="utf-8"))
            if int(data.get("pid", -1)) == os.getpid() and data.get("host") == socket.gethostname():
                os.unlink(self.folder / LOCK_FILE)
        except (OSError, ValueError, TypeError, AttributeError):
            pass

    def __enter__(self) -> ProjectLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
