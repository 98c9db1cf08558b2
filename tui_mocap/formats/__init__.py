"""Motion file formats: pick a reader or writer by file extension.

Only files that hold motion are read here. 2D labels that become motion through the
reconstruction are opened by :mod:`tui_mocap.motion_files`, which sits above both."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import MotionFileError, UnsupportedFormatError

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
}
WRITERS: dict[str, Writer] = {
    ".bvh": _on_first_call("bvh", "write_bvh"),
    ".asf": _on_first_call("asf", "write_asf"),
    ".amc": _on_first_call("amc", "write_amc"),
    ".glb": _on_first_call("gltf", "write_gltf"),
    ".gltf": _on_first_call("gltf", "write_gltf"),
}
# Readers that take a separate skeleton file (``load(path, skeleton=...)``).
TAKES_SKELETON = {".amc"}


def load(path: str | Path, readers: dict[str, Reader] | None = None, takes_skeleton: set[str] | None = None,
         **options: object) -> Motion:
    """Read any supported motion file (``readers`` and ``takes_skeleton`` widen the choice)."""
    readers = READERS if readers is None else readers
    takes_skeleton = TAKES_SKELETON if takes_skeleton is None else takes_skeleton
    path = Path(path)
    if path.is_dir():
        raise UnsupportedFormatError(path, 0, 0, "is a folder, not a motion file")
    reader = readers.get(path.suffix.lower())
    if reader is None:
        known = ", ".join(sorted(readers))
        raise UnsupportedFormatError(path, 0, 0, f"unknown motion file type {path.suffix or '(none)'!r}", expected=known)
    if not path.exists():  # missing, or a symbolic link to nothing or to itself: stat says which
        from ..bounded_input import regular_file_problem

        raise UnsupportedFormatError(path, 0, 0, regular_file_problem(path) or "no such file")
    if options.get("skeleton") is not None and path.suffix.lower() not in takes_skeleton:
        raise UnsupportedFormatError(path, 0, 0, f"a separate skeleton file applies only to {', '.join(sorted(takes_skeleton))} files",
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
    problem = unwritable(motion)
    if problem is not None:
        raise MotionFileError(path, 0, 0, f"cannot write {path.suffix.lower()}: {problem}")
    writer(motion, path, **options)


def unwritable(motion: Motion) -> str | None:
    """Why ``motion`` would make a file our own readers refuse (``inf``, ``Frame Time: inf``, a value
    beyond their bound), or None."""
    import numpy as np

    from .text import FRAME_TIME_RANGE, MAX_ABS_VALUE, is_frame_time

    if not is_frame_time(motion.frame_time):
        return f"the frame time {motion.frame_time:g} s is outside {FRAME_TIME_RANGE}"
    bad = ~(np.abs(motion.values) <= MAX_ABS_VALUE)  # NaN fails the comparison too
    if bad.any():
        frame, column = np.argwhere(bad)[0]
        return f"frame {frame + 1}, channel {column + 1} is {motion.values[frame, column]:g} (readers take finite values up to ±{MAX_ABS_VALUE:g})"
    offsets = [joint.offset for joint in motion.skeleton.joints] + [site.offset for site in motion.skeleton.end_sites]
    if offsets and not (np.abs(offsets) <= MAX_ABS_VALUE).all():
        return f"an OFFSET is not a finite number up to ±{MAX_ABS_VALUE:g}"
    return None
