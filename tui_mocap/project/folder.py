"""Every path a project names stays inside its folder, and every file it reads is one that
cannot block: checked whole when the project is loaded, before any of it is used.

A project someone sends you must not make the tool read, move or write files outside its
folder: a link (``cache`` -> ``/home/you``, ``markup.npz`` -> ``/etc/passwd``) that leads out
of it, or a fifo or device where a file or folder of the project stands, is refused with
the path at fault.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable
from pathlib import Path

from ..bounded_input import special_file_kind


def outside_problem(folder: Path, path: Path) -> str | None:
    """Why ``path`` (inside ``folder`` by name) is not inside it on disk, or None.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as root:
    ...     project = Path(root, "p.mocap"); project.mkdir(); (project / "cache").symlink_to(root)
    ...     outside_problem(project, project / "cache" / "x.npz").startswith("leads out of the project folder")
    True
    """
    try:
        real = path.resolve()
        home = folder.resolve()
    except (OSError, RuntimeError) as error:  # a loop of links
        return f"cannot be followed ({error})"
    if real == home or home in real.parents:
        return None
    return f"leads out of the project folder (to {real}); a project reads and writes only inside its folder"


def kind_problem(path: Path, want_folder: bool) -> str | None:
    """Why an existing ``path`` is not the kind of entry the project keeps there (a regular
    file, or a folder), or None; ``stat`` only, so a fifo is seen without being opened."""
    try:
        status = os.stat(path)
    except FileNotFoundError:
        return None  # missing is for the reader of that file to judge
    except OSError as error:
        return f"cannot be read ({error.strerror or error})"
    if want_folder:
        return None if stat.S_ISDIR(status.st_mode) else "is not a folder"
    kind = special_file_kind(status.st_mode)
    return None if kind is None else f"is {kind}, not a file of the project: only regular files are read"


def folder_problems(folder: Path, files: Iterable[str], folders: Iterable[str]) -> tuple[Path, str] | None:
    """The first entry of the project, by its name relative to ``folder``, that leads out of
    the folder or is not the kind of entry it should be: ``(path, why)``; None when all are fine.
    Folders come first; a file in a folder found inside and no link is checked with one
    ``lstat`` (a thousand frames cost a millisecond or two)."""
    inside: set[str] = {""}  # folders (relative names) found inside and no link
    for name in folders:
        path = folder / name
        problem = outside_problem(folder, path) or (kind_problem(path, True) if os.path.lexists(path) else None)
        if problem is not None:
            return path, problem
        if not os.path.islink(path):
            inside.add(name)
    root = os.fspath(folder)
    for name in files:
        if name.rpartition("/")[0] in inside:
            try:
                mode = os.lstat(os.path.join(root, name)).st_mode
            except FileNotFoundError:
                continue  # missing is for the reader of that file to judge
            except OSError as error:
                return folder / name, f"cannot be read ({error.strerror or error})"
            if not stat.S_ISLNK(mode):
                kind = special_file_kind(mode)
                if kind is not None:
                    return folder / name, f"is {kind}, not a file of the project: only regular files are read"
                continue
        problem = outside_problem(folder, folder / name) or kind_problem(folder / name, False)
        if problem is not None:
            return folder / name, problem
    return None


def linked_problem(folder: Path, names: Iterable[str]) -> tuple[Path, str] | None:
    """The first of ``names`` (files the tool rewrites: the document, the mark-up, the
    history, the lock) that is a symbolic link, with why; None when none is. Even a link to
    another file of the folder is refused: writing the lock or the history through it would
    overwrite the file it points to (the user's points).

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as root:
    ...     project = Path(root); (project / "markup.npz").touch(); (project / "history.npz").symlink_to("markup.npz")
    ...     linked_problem(project, ["markup.npz", "history.npz"])[1]
    'is a link (to markup.npz): the tool rewrites this file, so it must be a file of its own'
    """
    for name in names:
        path = folder / name
        if os.path.islink(path):
            return path, f"is a link (to {os.readlink(path)}): the tool rewrites this file, so it must be a file of its own"
    return None
