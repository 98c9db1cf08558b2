"""Every file the product opens as motion: the formats' own files, and 2D labels (a
DeepLabCut CSV) that become motion through the reconstruction with a skeleton.

The formats never reach up into the reconstruction; this module sits above both.
"""

from __future__ import annotations

from pathlib import Path

from .formats import READERS as FORMAT_READERS
from .formats import TAKES_SKELETON as FORMAT_TAKES_SKELETON
from .formats import WRITERS, Reader, save
from .formats import load as load_format
from .motion import Motion


def _read_labels(path: Path, **options: object) -> Motion:
    # Imported on use: the reconstruction is the heaviest part of the core.
    from .reconstruction.from_labels import read_dlc_motion

    return read_dlc_motion(path, **options)  # type: ignore[arg-type]


READERS: dict[str, Reader] = {**FORMAT_READERS, ".csv": _read_labels}
# Readers that take a separate skeleton file (``load(path, skeleton=...)``).
TAKES_SKELETON = FORMAT_TAKES_SKELETON | {".csv"}
# Readers that cannot open a file without being told its skeleton (an .amc finds its .asf).
NEEDS_SKELETON = {".csv"}


def motion_extensions(standalone: bool = False) -> list[str]:
    """Extensions of every file the readers open; ``standalone``: only those that open
    with no other file named, as a file picker can offer them.

    >>> ".csv" in motion_extensions(), ".csv" in motion_extensions(standalone=True)
    (True, False)
    """
    return sorted(e for e in READERS if not (standalone and e in NEEDS_SKELETON))


def load(path: str | Path, **options: object) -> Motion:
    """Read any supported motion file, labels with ``skeleton=`` included."""
    return load_format(path, READERS, TAKES_SKELETON, **options)


def load_checked(path: str | Path, **options: object) -> Motion:
    """A motion file read as ``validate`` checks it: its warnings are the reader's and, for
    BVH, what common importers fail on or read differently."""
    motion = load(path, **options)
    if motion.format == "bvh":
        from .formats.portable import portability_warnings  # numpy-heavy checks only BVH files need

        motion.warnings.extend(portability_warnings(motion))
    return motion


__all__ = ["NEEDS_SKELETON", "READERS", "TAKES_SKELETON", "WRITERS", "load", "load_checked", "motion_extensions", "save"]
