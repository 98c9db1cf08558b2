"""How a project's mark-up becomes 3D: the ``"reconstruction"`` block of ``project.json``.

Every field has a default, so a project that never set one reads the same as one that
set it to the default. ``side_on_frame`` is a 0-based *source* frame index, like every
frame reference in the project document.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from .. import jsonpath as J

CAMERAS = ("orthographic", "pinhole")
DEPTH_MODES = ("auto", "kept")
# What the reconstruction's own settings (tui_mocap.reconstruction.settings) carry beside a
# mark-up's scale, side-on frame and smoothing.
CAMERA_KEYS = ("camera", "fov_degrees", "elevation_degrees", "depth", "refine")
MAX_SMOOTHING = 1000


@dataclass(frozen=True)
class ReconstructionSettings:
    """The reconstruction's settings of a project.

    >>> ReconstructionSettings.from_dict({"smoothing": 3}).smoothing
    3
    >>> ReconstructionSettings().to_dict()["camera"]
    'orthographic'
    """

    scale: float | None = None  # image pixels per length unit; None: estimated from the mark-up
    side_on_frame: int | None = None  # source frame where the subject is seen side-on (bones at full length)
    smoothing: int = 0  # frames of temporal smoothing of the 2D points (0: none)
    camera: str = "orthographic"  # "orthographic" or "pinhole"
    fov_degrees: float | None = None  # horizontal field of view of a pinhole camera
    elevation_degrees: float | None = None  # camera above (+) or below (-) the subject; None: estimate
    stabilize: bool | None = None  # take the camera's own motion out; None: decide from the footage
    depth: str = "auto"  # "auto": depth signs solved over the clip; "kept": the user's signs carried forward
    refine: bool = True  # whole-clip least squares after the signs (always with a pinhole camera)
    # rectangles (x, y, width, height) in source pixels kept out of the background when following the camera
    stabilize_exclude: tuple[tuple[float, float, float, float], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["stabilize_exclude"] = [list(rectangle) for rectangle in self.stabilize_exclude]
        return data

    @classmethod
    def from_dict(cls, data: Any, path: list[J.Segment] | None = None,
                  source_frame_count: int | None = None) -> ReconstructionSettings:
        """Read the block; unknown keys are refused (a typo would silently be ignored)."""
        path = path if path is not None else ["reconstruction"]
        if data is None:
            return cls()
        data = J.obj(data, path)
        unknown = sorted(set(data) - set(cls.__dataclass_fields__))
        if unknown:
            raise J.Invalid(path + [unknown[0]], f"unknown setting {unknown[0]!r}; expected one of "
                            + ", ".join(cls.__dataclass_fields__))
        last = source_frame_count - 1 if source_frame_count else None
        settings = cls(
            scale=J.number(data.get("scale"), path + ["scale"], 0.0, optional=True, above=True),
            side_on_frame=J.whole(data.get("side_on_frame"), path + ["side_on_frame"], 0, last, optional=True),
            smoothing=J.whole(data.get("smoothing", 0), path + ["smoothing"], 0, MAX_SMOOTHING),
            camera=J.choice(data.get("camera", "orthographic"), path + ["camera"], CAMERAS),
            fov_degrees=J.number(data.get("fov_degrees"), path + ["fov_degrees"], 0.0, 179.0, optional=True, above=True),
            elevation_degrees=J.number(data.get("elevation_degrees"), path + ["elevation_degrees"], -90.0, 90.0, optional=True),
            stabilize=None if data.get("stabilize") is None else J.boolean(data["stabilize"], path + ["stabilize"]),
            depth=J.choice(data.get("depth", "auto"), path + ["depth"], DEPTH_MODES),
            refine=J.boolean(data.get("refine", True), path + ["refine"]),
            stabilize_exclude=_rectangles(data.get("stabilize_exclude", []), path + ["stabilize_exclude"]),
        )
        if settings.camera == "pinhole" and settings.fov_degrees is None:
            raise J.Invalid(path + ["fov_degrees"], 'a "pinhole" camera needs fov_degrees (horizontal, in degrees)')
        return settings

    def with_changes(self, **changes: Any) -> ReconstructionSettings:
        return replace(self, **changes)


def _rectangles(data: Any, path: list[J.Segment]) -> tuple[tuple[float, float, float, float], ...]:
    """``[[x, y, width, height], ...]`` in source pixels, width and height positive.

    >>> _rectangles([[0, 0, 10, 5]], ["r"])
    ((0.0, 0.0, 10.0, 5.0),)
    """
    rectangles = []
    for number, entry in enumerate(J.array(data, path)):
        where = path + [number]
        values = J.array(entry, where)
        if len(values) != 4:
            raise J.Invalid(where, f"expected [x, y, width, height], found {len(values)} numbers")
        x, y = (J.number(v, where + [i]) for i, v in enumerate(values[:2]))
        width, height = (J.number(v, where + [i + 2], 0.0, above=True) for i, v in enumerate(values[2:]))
        rectangles.append((x, y, width, height))
    return tuple(rectangles)
