"""Run one job per file and turn each outcome into a :class:`FileRecord`.

Three executors with one contract (yield ``(index, record)`` as files finish): a plain loop,
a local process pool, and a Dask distributed cluster for datasets that outgrow one machine.
A job is a picklable callable ``job(task) -> Motion`` that reads (and writes) one file.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from functools import partial

from ..errors import MotionFileError
from ..motion import Motion
from .discovery import FileTask
from .records import FileRecord

FileJob = Callable[[FileTask], Motion]


class RunnerUnavailable(RuntimeError):
    """The executor asked for cannot run (Dask missing, scheduler unreachable)."""


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _error_message(task: FileTask, error: BaseException) -> str:
    """What a reader or writer raises for a file it cannot handle (a :class:`MotionFileError`,
    an ``OSError``) is a message the user can act on; anything else is an internal error."""
    if isinstance(error, MotionFileError):
        return str(error)
    if isinstance(error, OSError):
        return f"{error.filename or task.source}: error: {error.strerror or error}"
    return f"{task.source}: error: internal error: {type(error).__name__}: {error}"


def run_task(job: FileJob, task: FileTask) -> FileRecord:
    """One file, never raising: documented errors become their message, anything else an
    internal error naming the file, so one bad file cannot stop a run."""
    output = str(task.target) if task.target is not None else None
    if task.problem is not None:
        return FileRecord(str(task.source), "error", f"{task.source}: error: {task.problem}", output=output)
    start = time.perf_counter()
    try:
        if task.target is not None:
            task.target.parent.mkdir(parents=True, exist_ok=True)
        motion = job(task)
    except Exception as error:  # noqa: BLE001 - reported as a record, see _error_message
        return FileRecord(str(task.source), "error", _error_message(task, error),
                          seconds=time.perf_counter() - start, output=output)
    seconds = time.perf_counter() - start
    warnings = list(motion.warnings)
    return FileRecord(str(task.source), "warning" if warnings else "ok", "; ".join(warnings),
                      motion.frame_count, len(motion.skeleton.joints), seconds, output)


def _serial(tasks: Sequence[FileTask], job: FileJob) -> Iterator[tuple[int, FileRecord]]:
    for index, task in enumerate(tasks):
        yield index, run_task(job, task)


def _largest_first(tasks: Sequence[FileTask], indices: Sequence[int]) -> list[int]:
    """Big files first, so the last file a worker picks up is a small one (a shorter tail)."""
    def size(index: int) -> int:
        try:
            return tasks[index].source.stat().st_size
        except OSError:
            return 0
    return sorted(indices, key=size, reverse=True)


def _crashed(task: FileTask) -> FileRecord:
    return FileRecord(str(task.source), "error",
                      f"{task.source}: error: the process reading it stopped (it crashed or was killed, e.g. out of memory)",
                      output=str(task.target) if task.target is not None else None)


def _clean_start():
    """Workers that do not inherit this process's threads: a fork taken while another thread
    (a background writer, a Dask client) holds a lock leaves that lock held in the child for
    ever. The fork server starts from a clean process, where the platform has one."""
    import multiprocessing

    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def _pool(tasks: Sequence[FileTask], job: FileJob, workers: int) -> Iterator[tuple[int, FileRecord]]:
    """A process pool. If a worker dies (a crash, the out-of-memory killer), the files left
    are run again with one worker, which singles out the file that kills it; then the pool
    goes back to full size."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    pending = _largest_first(tasks, range(len(tasks)))
    size = workers
    while pending:
        finished: set[int] = set()
        broken = False
        pool = ProcessPoolExecutor(max_workers=min(size, len(pending)), mp_context=_clean_start())
        try:
            futures = {pool.submit(run_task, job, tasks[i]): i for i in pending}
            for future in as_completed(futures):
                try:
                    record = future.result()
                except BrokenProcessPool:
                    broken = True
                    continue
                finished.add(futures[future])
                yield futures[future], record
        finally:  # also on ctrl-c or a reader of the records that stops early: drop what has not started
            pool.shutdown(wait=True, cancel_futures=True)
        pending = [i for i in pending if i not in finished]
        if not broken or not pending:
            return
        if size == 1:  # one worker runs files in order: the first not finished killed it
            culprit = pending.pop(0)
            yield culprit, _crashed(tasks[culprit])
            size = workers
        else:
            size = 1


def _dask(tasks: Sequence[FileTask], job: FileJob, address: str) -> Iterator[tuple[int, FileRecord]]:
    """A Dask distributed scheduler: the files must be visible to its workers at the same
    absolute paths, and tui-mocap installed where they run."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise RunnerUnavailable("--scheduler needs Dask: pip install 'tui-mocap[dask]'") from None
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError, ValueError) as error:
        raise RunnerUnavailable(f"cannot reach the Dask scheduler at {address}: {error}") from None
    absolute = [replace(t, source=t.source.absolute(), target=t.target.absolute() if t.target else None) for t in tasks]
    with client:
        order = _largest_first(tasks, range(len(tasks)))
        futures = client.map(partial(run_task, job), [absolute[i] for i in order], pure=False)
        index_of = {future.key: i for future, i in zip(futures, order)}
        for future in as_completed(futures):
            index = index_of[future.key]
            try:
                record = future.result()
            except Exception as error:  # noqa: BLE001 - a worker lost or a job that did not unpickle
                record = FileRecord(str(tasks[index].source), "error",
                                    f"{tasks[index].source}: error: the Dask worker failed: {type(error).__name__}: {error}")
            # Report the paths as the user gave them, not as the workers saw them.
            yield index, replace(record, path=str(tasks[index].source),
                                 output=str(tasks[index].target) if tasks[index].target is not None else None)


def run_tasks(tasks: Sequence[FileTask], job: FileJob, jobs: int = 1,
              scheduler: str | None = None) -> Iterator[tuple[int, FileRecord]]:
    """``(index into tasks, record)`` for every task, in the order files finish.

    ``scheduler`` (a Dask address such as ``tcp://host:8786``) runs the files on that cluster;
    otherwise ``jobs`` processes share them (1: in this process).
    """
    if scheduler:
        return _dask(tasks, job, scheduler)
    if jobs <= 1 or len(tasks) <= 1:
        return _serial(tasks, job)
    return _pool(tasks, job, jobs)


def in_task_order(results: Iterator[tuple[int, FileRecord]],
                  on_finished: Callable[[int], None] | None = None) -> Iterator[FileRecord]:
    """Records in the order of the tasks, each as soon as every earlier one is in; ``on_finished``
    hears the count of finished files as they finish (for a progress bar).

    >>> [r.path for r in in_task_order(iter([(1, FileRecord("b", "ok")), (0, FileRecord("a", "ok"))]))]
    ['a', 'b']
    """
    waiting: dict[int, FileRecord] = {}
    next_index = 0
    for done, (index, record) in enumerate(results, 1):
        if on_finished is not None:
            on_finished(done)
        waiting[index] = record
        while next_index in waiting:
            yield waiting.pop(next_index)
            next_index += 1


def workers_label(jobs: int, task_count: int, scheduler: str | None) -> str:
    """How a run was executed, for the summary line.

    >>> workers_label(2, 10, None), workers_label(4, 1, None), workers_label(2, 5, "tcp://h:8786")
    ('2 processes', '1 process', 'Dask at tcp://h:8786')
    """
    if scheduler:
        return f"Dask at {scheduler}"
    used = max(1, min(jobs, task_count))
    return "1 process" if used == 1 else f"{used} processes"
