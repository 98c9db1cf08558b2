"""Autosave off the UI thread: edits hand a snapshot to a writer thread, which writes it
once the edits pause (or at the latest a moment after the first unsaved one).

The snapshot is taken on the caller's thread (copies of the arrays, a dict for the JSON),
so the writer never reads data the caller is changing. Later snapshots replace earlier
unsaved ones part by part: only the latest state of each file is written.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

QUIET_SECONDS = 0.25  # write once edits pause this long ...
LONGEST_SECONDS = 0.75  # ... or this long after the first unsaved edit, whichever comes first


@dataclass
class Snapshot:
    """What to write; a part left None is unchanged since the last write."""

    document: dict[str, Any] | None = None  # project.json
    markup: Any | None = None  # (StoredMarkup copy, revision) for markup.npz
    history: Any | None = None  # encoded undo history for history.npz
    extras: dict[str, Any] = field(default_factory=dict)

    def updated_by(self, newer: Snapshot) -> Snapshot:
        return Snapshot(newer.document if newer.document is not None else self.document,
                        newer.markup if newer.markup is not None else self.markup,
                        newer.history if newer.history is not None else self.history,
                        {**self.extras, **newer.extras})

    @property
    def empty(self) -> bool:
        return self.document is None and self.markup is None and self.history is None and not self.extras


class BackgroundWriter:
    """A daemon thread calling ``write(snapshot)``; errors are kept for :meth:`problem`
    and the snapshot is tried again with the next one."""

    def __init__(self, write: Callable[[Snapshot], None], quiet: float = QUIET_SECONDS,
                 longest: float = LONGEST_SECONDS, on_written: Callable[[], None] | None = None) -> None:
        self._write = write
        self._quiet, self._longest = quiet, longest
        self._on_written = on_written
        self._pending: Snapshot | None = None
        self._first = self._last = 0.0
        self._writing = False
        self._closed = False
        self._error: OSError | None = None
        self._condition = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="project-writer", daemon=True)
        self._thread.start()

    def submit(self, snapshot: Snapshot) -> None:
        now = time.monotonic()
        with self._condition:
            if self._pending is None:
                self._pending, self._first = snapshot, now
            else:
                self._pending = self._pending.updated_by(snapshot)
            self._last = now
            self._condition.notify_all()

    def _due(self) -> float:
        """Seconds until the pending snapshot should be written (<= 0: now)."""
        now = time.monotonic()
        if self._closed:
            return 0.0
        return min(self._last + self._quiet, self._first + self._longest) - now

    def _run(self) -> None:
        while True:
            with self._condition:
                while self._pending is None and not self._closed:
                    self._condition.wait()
                if self._pending is None and self._closed:
                    return
                wait = self._due()
                if wait > 0:
                    self._condition.wait(wait)
                    continue
                snapshot, self._pending = self._pending, None
                self._writing = True
            try:
                self._write(snapshot)
                error = None
            except OSError as problem:
                error = problem
            with self._condition:
                self._writing = False
                self._error = error
                if error is not None:  # keep it, newer parts first, and retry after a pause
                    self._pending = snapshot if self._pending is None else snapshot.updated_by(self._pending)
                    self._first = self._last = time.monotonic() + 1.0
                self._condition.notify_all()
            if error is None and self._on_written is not None:
                self._on_written()
            if error is not None and self._closed:
                return

    def problem(self) -> OSError | None:
        """The error of the last write, if it failed (None once a write succeeds)."""
        with self._condition:
            return self._error

    def flush(self, timeout: float = 30.0) -> None:
        """Write what is pending now and wait for it; raises the write's OSError."""
        deadline = time.monotonic() + timeout
        with self._condition:
            if self._pending is not None:
                self._first = self._last = -1e9  # due at once
                self._condition.notify_all()
            while (self._pending is not None or self._writing) and self._error is None:
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self._condition.wait(left)
            if self._error is not None:
                raise self._error

    def close(self, timeout: float = 30.0) -> None:
        """Flush and stop the thread."""
        try:
            self.flush(timeout)
        finally:
            with self._condition:
                self._closed = True
                self._condition.notify_all()
            self._thread.join(timeout)
