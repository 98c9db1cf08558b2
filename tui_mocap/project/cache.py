"""Data derived from a project's frames (the camera-motion estimate, ...), kept in
``cache/NAME.npz`` with the frames' signature: when frames are grabbed or removed the
signature changes and the cached data reads as absent, to be computed again."""

from __future__ import annotations

import io
import zipfile

import numpy as np

from ..atomic import atomic_write_bytes
from .model import Project

SIGNATURE_KEY = "__frames_signature__"


def write_cached(project: Project, name: str, arrays: dict[str, np.ndarray]) -> None:
    """Store arrays as ``cache/NAME.npz`` for the project's current frames."""
    if SIGNATURE_KEY in arrays:
        raise ValueError(f"{SIGNATURE_KEY} is reserved")
    buffer = io.BytesIO()
    np.savez(buffer, **{SIGNATURE_KEY: np.array(project.frames_signature())}, **arrays)
    atomic_write_bytes(project.cache_folder / f"{name}.npz", buffer.getvalue())


def read_cached(project: Project, name: str) -> dict[str, np.ndarray] | None:
    """The arrays stored for the current frames, or None (never stored, stale or unreadable)."""
    try:
        with np.load(project.cache_folder / f"{name}.npz", allow_pickle=False) as archive:
            if str(archive[SIGNATURE_KEY]) != project.frames_signature():
                return None
            return {key: archive[key] for key in archive.files if key != SIGNATURE_KEY}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
