"""Run ``tui-mocap`` under a pseudo-terminal of a chosen size and record what it writes.

Used by bench_player.py: everything measured here is what a real terminal (or SSH)
would receive, with no hooks inside the app.
"""

from __future__ import annotations

import fcntl
import os
import pty
import re
import select
import struct
import sys
import termios
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BRAILLE_UTF8 = re.compile(rb"\xe2[\xa0-\xa3][\x80-\xbf]")
FRAME_COUNTER = re.compile(rb"Frame (\d+)/(\d+)")


@dataclass
class Recording:
    started: float  # monotonic time just before the process was started
    chunks: list[tuple[float, bytes]] = field(default_factory=list)
    cpu_at_stop: float | None = None  # CPU seconds (all threads) the app had used when stop_when appeared

    def first(self, pattern: re.Pattern[bytes]) -> float | None:
        """Seconds from process start until ``pattern`` first appeared in the output."""
        seen = b""
        for moment, chunk in self.chunks:
            seen = seen[-8:] + chunk
            if pattern.search(seen):
                return moment - self.started
        return None

    def between(self, start: float, stop: float) -> bytes:
        return b"".join(c for t, c in self.chunks if start <= t - self.started < stop)


def record(arguments: list[str], seconds: float, size: tuple[int, int] = (120, 40), keys: list[tuple[float, bytes]] = (),
           environment: dict[str, str] | None = None, stop_when: re.Pattern[bytes] | None = None) -> Recording:
    """Start ``python -m tui_mocap ARGUMENTS`` in a pty, send ``keys`` at their times, read for ``seconds``
    (or until ``stop_when`` appears)."""
    columns, rows = size
    env = {**os.environ, "TERM": "xterm-256color", "COLORTERM": "truecolor", **(environment or {})}
    started = time.monotonic()
    pid, fd = pty.fork()
    if pid == 0:
        os.chdir(REPO)
        os.execvpe(sys.executable, [sys.executable, "-m", "tui_mocap", *arguments], env)
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, columns, 0, 0))
    recording = Recording(started)
    pending = sorted(keys)
    try:
        while (now := time.monotonic()) - started < seconds:
            while pending and now - started >= pending[0][0]:
                os.write(fd, pending.pop(0)[1])
            ready, _, _ = select.select([fd], [], [], 0.01)
            if ready:
                try:
                    chunk = os.read(fd, 65536)
                except OSError:
                    break
                if not chunk:
                    break
                recording.chunks.append((time.monotonic(), chunk))
                _answer_queries(fd, chunk)
                if stop_when is not None and stop_when.search(chunk):
                    recording.cpu_at_stop = cpu_seconds(pid)
                    break
    finally:
        try:
            os.write(fd, b"\x11")  # ctrl+q
            time.sleep(0.3)
            os.kill(pid, 9)
        except OSError:
            pass
        os.waitpid(pid, 0)
        os.close(fd)
    return recording


def cpu_seconds(pid: int) -> float | None:
    """User plus system CPU time of a running process, from /proc (Linux), in seconds."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _answer_queries(fd: int, chunk: bytes) -> None:
    """Textual asks the terminal about itself at start-up; a silent terminal only delays it."""
    if b"\x1b[c" in chunk:
        os.write(fd, b"\x1b[?62;22c")


def frames_shown(data: bytes) -> list[int]:
    """Every ``Frame N/M`` counter written, in order."""
    return [int(m.group(1)) for m in FRAME_COUNTER.finditer(data)]


def read_like_a_terminal(master: int, process) -> list[tuple[float, int]]:
    """Read everything the app writes to the pty ``master`` until it ends, as a terminal
    would (device-attribute queries answered, so Textual does not wait for them); returns
    ``(monotonic time, bytes)`` per read."""
    chunks: list[tuple[float, int]] = []
    while True:
        ready, _, _ = select.select([master], [], [], 0.05)
        if ready:
            try:
                data = os.read(master, 1 << 16)
            except OSError:
                break
            if not data:
                break
            chunks.append((time.monotonic(), len(data)))
            if b"\x1b[c" in data or b"\x1b[>c" in data:
                os.write(master, b"\x1b[?62;22c")
        elif process.poll() is not None:
            break
    return chunks
