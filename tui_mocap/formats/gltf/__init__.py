"""glTF 2.0 out, for game engines and the web: ``.glb`` (one binary file) or ``.gltf``
with its ``.bin`` beside it.

What is written: the skeleton as a skin (a node per joint and End Site at its OFFSET, the
inverse bind matrices of that rest pose), a mesh of octahedral bones bound to it so any
viewer shows the motion, and one animation: every joint's rotation and the translation of
every joint with position channels, a key per frame at ``frame * frame_time`` seconds.

Units and axes: glTF is in metres with Y up. Axes are kept as they are (BVH, ASF/AMC and
the reconstruction are Y up too); lengths are multiplied by the metres per unit of the
source, which no motion file states reliably: ``units`` names it (``cm``, the default, as
most BVH files are; ``m``, ``mm``, ``inch``, ``ft``) or gives the factor itself
(``0.056444`` is CMU's ASF/AMC unit, 1/0.45 inch).

Container writing needs pygltflib (``pip install 'tui-mocap[gltf]'``); the arrays are
worked out without it.
"""

from __future__ import annotations

from pathlib import Path
from urllib.parse import quote

from ...atomic import atomic_write_files
from ...errors import MotionFileError, UnsupportedFormatError
from ...motion import Motion
from ...write_targets import refuse_unsafe_output
from .animation import frame_times, tracks
from .mesh import bone_mesh
from .skin import rig

METRES_PER_UNIT = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "ft": 0.3048}
DEFAULT_UNITS = "cm"
INSTALL_HINT = "pip install 'tui-mocap[gltf]' (or pip install pygltflib)"


def metres_per_unit(units: str | float) -> float:
    """The factor from the source's length unit to glTF's metres: a unit's name or a
    positive number of metres per unit.

    >>> metres_per_unit("cm"), metres_per_unit("0.0254"), metres_per_unit(2)
    (0.01, 0.0254, 2.0)
    >>> metres_per_unit("furlong")
    Traceback (most recent call last):
    ...
    ValueError: unknown unit 'furlong': give m, cm, mm, inch, ft or metres per unit (e.g. 0.01)
    """
    if isinstance(units, str) and units.strip().lower() in METRES_PER_UNIT:
        return METRES_PER_UNIT[units.strip().lower()]
    try:
        factor = float(units)
    except ValueError:
        raise ValueError(f"unknown unit {units!r}: give {', '.join(METRES_PER_UNIT)} or metres per unit (e.g. 0.01)") from None
    if not 0 < factor < float("inf"):
        raise ValueError(f"metres per unit must be a positive number, not {units!r}")
    return factor


def buffer_path(path: Path) -> Path:
    """Where a ``.gltf`` keeps its buffer: beside it, with the same stem.

    >>> buffer_path(Path("out/walk.gltf")).as_posix()
    'out/walk.bin'
    """
    return path.with_suffix(".bin")


def write_gltf(motion: Motion, path: str | Path, units: str | float = DEFAULT_UNITS) -> None:
    """Write ``motion`` as ``path`` (``.glb``, or ``.gltf`` with its ``.bin``), lengths
    in ``units`` (see :func:`metres_per_unit`); both files of a ``.gltf`` or neither."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".glb", ".gltf"):
        raise UnsupportedFormatError(path, 0, 0, f"glTF files end in .glb or .gltf, not {suffix or '(none)'!r}")
    try:
        scale = metres_per_unit(units)
    except ValueError as error:
        raise MotionFileError(path, 0, 0, str(error), expected="--units m|cm|mm|inch|ft|METRES") from None
    if not motion.skeleton.joints:
        raise MotionFileError(path, 0, 0, "a glTF skin needs at least one joint, and this motion has none")
    try:
        import pygltflib  # noqa: F401  (an optional extra: the container is written with it)
    except ImportError:
        raise MotionFileError(path, 0, 0, f"writing glTF needs the pygltflib package: {INSTALL_HINT}") from None
    from ... import __version__
    from .container import Names, document

    name = motion.source.stem if motion.source else path.stem
    names = Names("Armature", "Bones", name or "Take")
    made = rig(motion.skeleton, scale, taken={names.armature, names.mesh})
    gltf, blob = document(made, bone_mesh(made, motion.skeleton.size() * scale), tracks(motion, scale),
                          frame_times(motion.frame_count, motion.frame_time), names,
                          f"tui-mocap {__version__}")
    if suffix == ".glb":
        gltf.set_binary_blob(blob)
        atomic_write_files([(path, b"".join(gltf.save_to_bytes()))])
        return
    binary = buffer_path(path)
    refuse_unsafe_output(binary, [motion.source])  # the buffer beside the .gltf is written too
    gltf.buffers[0].uri = quote(binary.name)  # a URI: "walk 2.bin" is "walk%202.bin"
    text = gltf.gltf_to_json(separators=(",", ":"), indent=None)
    atomic_write_files([(binary, blob), (path, text.encode("utf-8"))])


__all__ = ["DEFAULT_UNITS", "METRES_PER_UNIT", "buffer_path", "metres_per_unit", "write_gltf"]
