"""Motion file formats: pick a reader or writer by file extension."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import UnsupportedFormatError

if TYPE_CHECKING:
    from ..motion import Motion

Reader = Callable[..., "Motion"]
Writer = Callable[..., None]


def _on_first_call(module: str, function: str) -> Callable[..., Any]:
    """``module.function``, imported when first called: a BVH command never loads the
    readers of other formats (the DeepLabCut one brings in the whole annotation package)."""

    def call(*args: Any, **kwargs: Any) -> Any:
        return getattr(importlib.import_module(f"{__name__}.{module}"), function)(*args, **kwargs)

    call.__name__ = call.__qualname__ = function
    call.__doc__ = f"{__name__}.{module}.{function}, imported on first call."
    return call


READERS: dict[str, Reader] = {
    ".bvh": _on_first_call("bvh", "read_bvh"),
    ".asf": _on_first_call("asf", "read_asf"),
    ".amc": _on_first_call("amc", "read_amc"),
    ".bva": _on_first_call("bva", "read_bva"),
    ".ask": _on_first_call("ask", "read_ask"),
    ".htr": _on_first_call("htr", "read_htr"),
    ".csv": _on_first_call("dlc_motion", "read_dlc_motion"),
}
WRITERS: dict[str, Writer] = {
    ".bvh": _on_first_call("bvh", "write_bvh"),
    ".asf": _on_first_call("asf", "write_asf"),
    ".amc": _on_first_call("amc", "write_amc"),
}
# Readers that take a separate skeleton file (``load(path, skeleton=...)``).
TAKES_SKELETON = {".amc", ".csv"}


# Readers that cannot open a file without being told its skeleton (an .amc finds its .asf).
NEEDS_SKELETON = {".csv"}


def motion_extensions(standalone: bool = False) -> list[str]:
    """Extensions of every file the readers open; ``standalone``: only those that open
    with no other file named, as a file picker can offer them."""
    return sorted(e for e in READERS if not (standalone and e in NEEDS_SKELETON))


def load(path: str | Path, **options: object) -> Motion:
    """Read any supported motion file."""
    path = Path(path)
    if path.is_dir():
        raise UnsupportedFormatError(path, 0, 0, "is a folder, not a motion file")
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        known = ", ".join(motion_extensions())
        raise UnsupportedFormatError(path, 0, 0, f"unknown motion file type {path.suffix or '(none)'!r}", expected=known)
    if not path.exists():
        raise UnsupportedFormatError(path, 0, 0, "no such file")
    if options.get("skeleton") is not None and path.suffix.lower() not in TAKES_SKELETON:
        raise UnsupportedFormatError(path, 0, 0, f"a separate skeleton file applies only to {', '.join(sorted(TAKES_SKELETON))} files",
                                     found=str(options["skeleton"]), expected="no --skeleton")
    options = {key: value for key, value in options.items() if value is not None}
    return reader(path, **options)


def save(motion: Motion, path: str | Path, **options: object) -> None:
    """Write ``motion`` in the format named by ``path``'s extension."""
    path = Path(path)
    if path.is_dir():
        raise UnsupportedFormatError(path, 0, 0, "is a folder, not a file to write")
    writer = WRITERS.get(path.suffix.lower())
    if writer is None:
        raise UnsupportedFormatError(path, 0, 0, f"cannot write {path.suffix or '(none)'!r} files", expected=", ".join(sorted(WRITERS)))
    writer(motion, path, **options)
