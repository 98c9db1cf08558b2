"""Whole datasets at once: find the motion files under folders, run one job per file in a
serial loop, a process pool or a Dask cluster, and report one plain record per file.

A bad file never stops a run: its record says ``error`` with the located message.
"""

from __future__ import annotations

from .discovery import FileTask, find_motion_files, plan_outputs
from .records import FileRecord, record_line, summary_table
from .runner import default_jobs, run_tasks

__all__ = [
    "FileRecord", "FileTask", "default_jobs", "find_motion_files", "plan_outputs", "record_line",
    "run_tasks", "summary_table",
]
