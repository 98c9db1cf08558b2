"""Data derived from a project's frames (the camera-motion estimate, ...), kept in
``cache/NAME.npz`` with the frames' signature: when frames are grabbed or removed the
signature changes and the cached data reads as absent, to be computed again.

The cache is read as hostile input like the rest of the folder (a fifo, a link out of the
project or a header claiming terabytes reads as absent) and is only ever written inside the
project: a ``cache`` that leads out of it is refused."""

from __future__ import annotations

import io

import numpy as np

from ..atomic import atomic_write_bytes
from .archive import ArchiveProblem, SafeArchive
from .folder import outside_problem
from .model import Project

SIGNATURE_KEY = "__frames_signature__"
MAX_CACHED_BYTES = 1 << 30  # one derived array; camera motion is 6 numbers a frame


def write_cached(project: Project, name: str, arrays: dict[str, np.ndarray]) -> None:
    """Store arrays as ``cache/NAME.npz`` for the project's current frames."""
    if SIGNATURE_KEY in arrays:
        raise ValueError(f"{SIGNATURE_KEY} is reserved")
    target = project.cache_folder / f"{name}.npz"
    if outside_problem(project.folder, target) is not None:
        return  # derived data: not kept rather than written out of the folder (the loader refuses such a cache)
    buffer = io.BytesIO()
    np.savez(buffer, **{SIGNATURE_KEY: np.array(project.frames_signature())}, **arrays)
    atomic_write_bytes(target, buffer.getvalue())


def read_cached(project: Project, name: str) -> dict[str, np.ndarray] | None:
    """The arrays stored for the current frames, or None (never stored, stale, unreadable,
    or not inside the project)."""
    path = project.cache_folder / f"{name}.npz"
    if outside_problem(project.folder, path) is not None:
        return None
    try:
        with SafeArchive(path, "cache file") as archive:
            if archive.scalar_text(SIGNATURE_KEY, 64) != project.frames_signature():
                return None
            return {key: archive.array(key, MAX_CACHED_BYTES) for key in archive.names if key != SIGNATURE_KEY}
    except (ArchiveProblem, OSError):
        return None
