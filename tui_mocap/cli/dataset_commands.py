"""``validate``, and the runs over many files that ``validate`` and ``convert`` of folders
share: the core finds the files and runs them; this prints each file's line (or JSON
record) in input order and the summary table."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

from ..datasets import FileTask, find_motion_files
from ..datasets.records import record_line, summary_table
from ..datasets.runner import RunnerUnavailable, default_jobs, in_task_order, run_tasks, workers_label
from ..errors import MotionFileError
from ..motion import Motion
from ..motion_files import load_checked, motion_extensions
from ..progress import ProgressBar
from .motion_commands import load_options
from .output import EXIT_INVALID, EXIT_OK, UsageError


def validate_file(args: argparse.Namespace, path: str) -> Motion:
    """What validate checks of one file; its warnings (the reader's, and for BVH what common
    importers fail on) make the file's ``warning`` status."""
    return load_checked(path, **load_options(path, args))


def validate_job(args: argparse.Namespace, task: FileTask) -> Motion:
    try:
        return validate_file(args, str(task.source))
    except UsageError as error:  # an option that does not fit this one file is this file's error
        raise MotionFileError(task.source, 0, 0, str(error)) from None


def cmd_validate(args: argparse.Namespace) -> int:
    tasks = find_motion_files(args.files, motion_extensions(standalone=True), args.skeleton)
    dataset = len(tasks) > 1 or any(Path(p).is_dir() for p in args.files)
    return run_files(args, tasks, partial(validate_job, args), dataset)


def run_files(args: argparse.Namespace, tasks: list[FileTask], job: Callable[[FileTask], Motion], dataset: bool) -> int:
    """Run ``job`` on every task; print each file's line (or ``--json`` record) in input order
    on standard output, a progress bar and the summary table on standard error."""
    jobs = args.jobs or default_jobs()
    bar = ProgressBar() if dataset and len(tasks) > 1 and sys.stderr.isatty() else None
    shares_terminal = bar is not None and sys.stdout.isatty()

    def finished(done: int) -> None:
        if bar is not None:
            bar(done, len(tasks), "files")

    records = []
    start = time.perf_counter()
    try:
        for record in in_task_order(run_tasks(tasks, job, jobs, args.scheduler), finished):
            if shares_terminal:
                bar.clear()
            print(json.dumps(record.as_json(), ensure_ascii=False) if args.json else record_line(record), flush=True)
            records.append(record)
    except RunnerUnavailable as error:
        raise UsageError(str(error)) from None
    finally:
        if bar is not None:
            bar.finish()
    if dataset:
        print(summary_table(records, time.perf_counter() - start, workers_label(jobs, len(tasks), args.scheduler)),
              file=sys.stderr)
    return EXIT_INVALID if any(r.failed for r in records) else EXIT_OK
