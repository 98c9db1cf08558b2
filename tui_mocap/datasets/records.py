"""One plain record per file of a run, the line printed for it and the closing summary."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

from ..wording import counted

STATUSES = ("ok", "warning", "error")


@dataclass(frozen=True)
class FileRecord:
    """What became of one file. Plain data: it crosses process (and machine) boundaries.

    ``message`` is empty when ``ok``, the reader's warnings joined by ``; `` for ``warning``,
    and the located error (``path:line:col: error: ...``) for ``error``.
    """

    path: str
    status: str
    message: str = ""
    frames: int | None = None
    joints: int | None = None
    seconds: float = 0.0
    output: str | None = None

    @property
    def failed(self) -> bool:
        return self.status == "error"

    def as_json(self) -> dict:
        """The ``--json`` record.

        >>> FileRecord("a.bvh", "ok", frames=3, joints=2, seconds=0.0123456789).as_json()
        {'path': 'a.bvh', 'status': 'ok', 'message': '', 'frames': 3, 'joints': 2, 'seconds': 0.012346, 'output': None}
        """
        return asdict(self) | {"seconds": round(self.seconds, 6)}


def record_line(record: FileRecord) -> str:
    """The line ``validate`` has always printed for a file (``convert`` adds ``-> OUT``).

    >>> record_line(FileRecord("a.bvh", "ok", frames=1, joints=23))
    'ok       a.bvh: 1 frame, 23 joints'
    >>> record_line(FileRecord("a.bvh", "warning", "2 lines ignored", 5, 2, output="out/a.amc"))
    'warning  a.bvh -> out/a.amc: 5 frames, 2 joints; 2 lines ignored'
    >>> record_line(FileRecord("a.bvh", "error", "a.bvh:3:1: error: expected ROOT"))
    'error    a.bvh:3:1: error: expected ROOT'
    """
    if record.failed:
        return f"error    {record.message}"
    where = f"{record.path} -> {record.output}" if record.output else record.path
    sizes = f"{counted(record.frames or 0, 'frame')}, {counted(record.joints or 0, 'joint')}"
    if record.status == "warning":
        return f"warning  {where}: {sizes}; {record.message}"
    return f"ok       {where}: {sizes}"


def summary_table(records: Sequence[FileRecord], wall_seconds: float, workers: str) -> str:
    """Files, frames and reading time per status, then the run's pace.

    >>> print(summary_table([FileRecord("a", "ok", "", 10, 2, 0.5), FileRecord("b", "error", "b: error: x", seconds=0.25)],
    ...                     0.5, "1 process"))
    status   files  frames  seconds
    ok           1      10     0.50
    warning      0       0     0.00
    error        1       0     0.25
    all          2      10     0.75
    2 files in 0.50 s (4.0 files/s, 1 process); 1 failed
    """
    rows = [("status", "files", "frames", "seconds")]
    for status in (*STATUSES, "all"):
        chosen = [r for r in records if status in ("all", r.status)]
        rows.append((status, str(len(chosen)), str(sum(r.frames or 0 for r in chosen)),
                     f"{sum(r.seconds for r in chosen):.2f}"))
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = [f"{row[0]:<{widths[0] + 2}}" + "  ".join(f"{cell:>{w}}" for cell, w in zip(row[1:], widths[1:]))
             for row in rows]
    pace = f"{len(records) / wall_seconds:.1f} files/s, " if wall_seconds > 0 else ""
    failed = sum(r.failed for r in records)
    lines.append(f"{counted(len(records), 'file')} in {wall_seconds:.2f} s ({pace}{workers})"
                 + (f"; {failed} failed" if failed else ""))
    return "\n".join(lines)
