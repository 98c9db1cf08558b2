"""Which files a dataset run reads, and where each one's output goes.

Folders are walked recursively and keep files by extension; a file named directly is
always kept (its reader says what is wrong with it). An .asf found in a folder that an .amc
of the same run reads is part of that take, not a file of its own.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import MotionFileError

Accept = Callable[[Path], bool]  # whether a file found in a folder is one the run reads (e.g. labels, not any .csv)


@dataclass(frozen=True)
class FileTask:
    """One file of a run: read ``source`` (and, for convert, write ``target``).

    ``relative`` is its path below the PATH it was found under (its name, when the file
    itself was named), which is the layout kept under an output folder. ``problem`` is an
    error known before reading (an empty folder, two inputs with one output): the run reports
    it and runs no job.
    """

    source: Path
    relative: Path
    target: Path | None = None
    problem: str | None = None
    named: bool = True  # named on the command line, not found by walking a folder


def _is_hidden(name: str) -> bool:
    return name.startswith(".")


def resolved(path: str | Path) -> Path:
    """``path`` with its symbolic links followed as far as they go: a loop (``a -> b -> a``)
    gives a path rather than the RuntimeError of ``Path.resolve``, and its reader then says
    what is wrong with the file.

    >>> resolved("/") == Path("/")
    True
    """
    return Path(os.path.realpath(path))


def _walk(folder: Path, extensions: frozenset[str], skip: set[Path], accept: Accept | None = None) -> list[Path]:
    """Files under ``folder`` with one of ``extensions`` (and that ``accept`` keeps), in
    sorted order; hidden entries and the folders in ``skip`` (an output folder inside the
    input) are left out, and symbolic links to folders are not followed (no loops)."""
    found: list[Path] = []
    for top, folders, files in os.walk(folder, onerror=None):
        here = Path(top)
        folders[:] = sorted(d for d in folders if not _is_hidden(d) and resolved(here / d) not in skip)
        found += [here / f for f in sorted(files) if not _is_hidden(f) and Path(f).suffix.lower() in extensions]
    return found if accept is None else [path for path in found if accept(path)]


def _special_file(path: Path) -> str | None:
    """Why a file found in a folder cannot be read (a fifo would block its reader), or None."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return "is a symbolic link to nothing"
    except OSError as error:
        if error.errno == errno.ELOOP:
            return "is a loop of symbolic links, not read"
        return f"cannot be examined: {error.strerror or error}"
    return None if stat.S_ISREG(mode) else "is not a regular file (a fifo, device or socket), not read"


def _found(path: Path, folder: Path) -> FileTask:
    return FileTask(path, path.relative_to(folder), problem=_special_file(path), named=False)


def _no_files(folder: Path, extensions: frozenset[str]) -> FileTask:
    listed = ", ".join(sorted(extensions))
    return FileTask(folder, Path("."), problem=f"is a folder with no motion files in it (looked for {listed})")


def _companion_skeletons(tasks: Sequence[FileTask], skeleton: Path | None) -> set[Path]:
    """The .asf files that the run's .amc files read (as :func:`find_skeleton` picks them)."""
    takes = [task for task in tasks if task.problem is None and task.source.suffix.lower() == ".amc"]
    if not takes:
        return set()  # and the AMC reader stays unloaded, as for any BVH command
    from ..formats.amc import find_skeleton

    used: set[Path] = set()
    for task in takes:
        try:
            used.add(resolved(find_skeleton(task.source, skeleton)))
        except (MotionFileError, OSError):
            pass  # the take's own job reports it
    return used


def find_motion_files(paths: Sequence[str | Path], extensions: Iterable[str], skeleton: str | Path | None = None,
                      skip: Iterable[str | Path] = (), accept: Accept | None = None) -> list[FileTask]:
    """The files a run over ``paths`` reads, in the order given (each folder sorted);
    ``accept`` looks at each file found in a folder (a file named is always read).

    A file found twice is read once; a folder with none of ``extensions`` becomes a task with
    a problem, so it is reported like a bad file.
    """
    wanted = frozenset(e.lower() for e in extensions)
    skipped = {resolved(s) for s in skip}
    tasks: list[FileTask] = []
    for given in map(Path, paths):
        if given.is_dir():
            found = _walk(given, wanted, skipped, accept)
            tasks += [_found(f, given) for f in found] or [_no_files(given, wanted)]
        else:
            tasks.append(FileTask(given, Path(given.name)))
    seen: set[Path] = set()
    unique: list[tuple[FileTask, Path]] = []  # each with its resolved path, resolved once
    for task in tasks:
        key = resolved(task.source)
        if task.problem is None and key in seen:
            continue
        seen.add(key)
        unique.append((task, key))
    companions = _companion_skeletons([t for t, _ in unique], Path(skeleton) if skeleton is not None else None)
    return [t for t, key in unique if t.named or t.problem is not None or key not in companions]


def plan_outputs(tasks: Sequence[FileTask], out_dir: Path, suffix: str) -> list[FileTask]:
    """Give each task its target under ``out_dir`` (its relative path, with ``suffix``).

    Two inputs with one target, or a target that is its own input, become problems of the
    tasks concerned rather than a file silently written twice or read while replaced.

    >>> a = FileTask(Path("x/walk.bvh"), Path("walk.bvh"))
    >>> b = FileTask(Path("y/walk.htr"), Path("walk.htr"))
    >>> [t.problem for t in plan_outputs([a, b], Path("out"), ".bvh")]
    ['out/walk.bvh is also the output of y/walk.htr', 'out/walk.bvh is also the output of x/walk.bvh']
    """
    planned = [t if t.problem else replace(t, target=out_dir / t.relative.with_suffix(suffix)) for t in tasks]
    by_target: dict[Path, list[int]] = {}
    for index, task in enumerate(planned):
        if task.target is not None:
            by_target.setdefault(task.target, []).append(index)
    result = list(planned)
    for target, indices in by_target.items():
        for index in indices:
            task = planned[index]
            others = [str(planned[i].source) for i in indices if i != index]
            if others:
                result[index] = replace(task, problem=f"{target} is also the output of {', '.join(others)}")
            elif task.source.exists() and target.exists() and os.path.samefile(task.source, target):
                result[index] = replace(task, problem=f"would be replaced by its own output {target}")
    return result
