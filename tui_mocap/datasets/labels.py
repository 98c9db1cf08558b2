"""Folders of 2D labels in a dataset run: which ``.csv`` files found in a folder are
DeepLabCut labels, and which skeleton each one is reconstructed with.

A ``.csv`` found by walking a folder is a labels file when its first cell is DeepLabCut's
``scorer`` header; any other CSV (a table of notes, a spreadsheet export) is left out like
any file that is not motion. A file named on the command line is always read. Without
``--skeleton``, each labels file takes the ``skeleton.json`` in its own folder, so one run
can cover several animals, one folder each.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import MotionFileError

LABELS_EXTENSION = ".csv"
FOLDER_SKELETON = "skeleton.json"  # beside a folder's labels files, used when --skeleton is not given
_SNIFF_BYTES = 4096


def opens_as_dlc(head: bytes) -> bool:
    """Whether a file's first bytes are DeepLabCut's header: a first cell ``scorer`` (a
    byte-order mark and quotes, as spreadsheets write them, allowed).

    >>> opens_as_dlc(b"scorer,dlc,dlc,dlc\\nbodyparts,nose"), opens_as_dlc(b'\\xef\\xbb\\xbf"scorer","dlc"\\r\\n')
    (True, True)
    >>> opens_as_dlc(b"subject,weight\\nrex,31\\n"), opens_as_dlc(b"")
    (False, False)
    """
    first = head.removeprefix(b"\xef\xbb\xbf").split(b"\n", 1)[0].split(b",", 1)[0]
    return first.strip().strip(b'"').strip().lower() == b"scorer"


def is_dlc_labels(path: Path) -> bool:
    """Whether ``path`` opens with DeepLabCut's header (:func:`opens_as_dlc`); a file that
    cannot be read is not taken for labels here (named directly, its reader says why)."""
    try:
        with open(path, "rb") as file:
            return opens_as_dlc(file.read(_SNIFF_BYTES))
    except OSError:
        return False


def keeps_found_file(path: Path) -> bool:
    """Whether a file found in a folder belongs to a run that converts motion files and
    labels: every motion file, and a ``.csv`` only when it is DeepLabCut labels. A ``.csv``
    that is not a regular file (a fifo would block the sniffing, a loop of links has no
    contents) is kept, so that the run records why it cannot be read."""
    if path.suffix.lower() != LABELS_EXTENSION:
        return True
    try:
        regular = stat.S_ISREG(os.stat(path).st_mode)
    except OSError:
        return True
    return not regular or is_dlc_labels(path)


def labels_skeleton(source: Path, given: str | None) -> str:
    """The skeleton a labels file is reconstructed with: ``--skeleton`` when given, else the
    ``skeleton.json`` beside it. Raises :class:`MotionFileError` (naming the file) when
    there is neither.

    >>> labels_skeleton(Path("dogs/rex.csv"), "dog.json")
    'dog.json'
    """
    if given:
        return given
    beside = source.parent / FOLDER_SKELETON
    if beside.is_file():
        return str(beside)
    raise MotionFileError(source, 0, 0, f"2D labels need a skeleton: give --skeleton SKELETON.json, or put a "
                                        f"{FOLDER_SKELETON} in {source.parent}")


def job_skeleton(source: Path, given: str | None, takes_skeleton: frozenset[str] | set[str]) -> str | None:
    """``--skeleton`` as one file of a dataset run uses it: labels take theirs
    (:func:`labels_skeleton`), a file whose reader takes a skeleton (an ``.amc``) the given
    one, and any other file none.

    >>> job_skeleton(Path("walk.bvh"), "s.asf", {".amc"}), job_skeleton(Path("01.amc"), "s.asf", {".amc"})
    (None, 's.asf')
    """
    suffix = source.suffix.lower()
    if suffix == LABELS_EXTENSION:
        return labels_skeleton(source, given)
    return given if suffix in takes_skeleton else None
