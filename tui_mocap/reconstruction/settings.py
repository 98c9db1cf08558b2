"""The user's reconstruction settings, as stored with a project and given on the command line.

One small dataclass with ``to_dict``/``from_dict`` so whichever document holds it (today
the mark-up's ``"reconstruction"`` block) only needs one adapter.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .camera_model import ORTHOGRAPHIC, PINHOLE, CameraModel, CameraModelError

__all__ = ["ORTHOGRAPHIC", "PINHOLE", "ReconstructionSettings", "SettingsError", "markup_settings", "store_markup_settings"]


class SettingsError(ValueError):
    """A setting with a value no reconstruction can use; the message names the setting."""


@dataclass(frozen=True)
class ReconstructionSettings:
    scale: float | None = None  # pixels per unit of relative length; None: found by the fit
    side_on_frame: int | None = None  # from 0
    smoothing: int = 0
    camera: str = ORTHOGRAPHIC
    fov_degrees: float | None = None  # horizontal; pinhole only
    elevation_degrees: float | None = None  # None: estimated from the clip
    depth: str = "auto"  # "auto": signs solved over the clip; "kept": the user's signs carried forward
    # Whole-clip least squares after the signs (always with a pinhole camera): it fits the
    # scale, so perfect points are not clamped, and the signs are solved once more on its
    # bones. Measured (bench/bench_depth.py, ten captures, 1 px, orthographic, no user
    # input): from 15 degrees above 2.3 -> 2.0 degrees median, wrong signs 13% -> 4%;
    # level 2.1 -> 2.0. On by default; off with --no-refine.
    refine: bool = True

    def __post_init__(self) -> None:
        problem = settings_problem(self)
        if problem:
            raise SettingsError(problem)

    def to_dict(self) -> dict:
        return {"scale": self.scale, "side_on_frame": self.side_on_frame, "smoothing": self.smoothing,
                "camera": self.camera, "fov_degrees": self.fov_degrees, "elevation_degrees": self.elevation_degrees,
                "depth": self.depth, "refine": self.refine}

    @classmethod
    def from_dict(cls, data: dict) -> "ReconstructionSettings":
        """Settings from a stored block; keys it does not have take their defaults.

        >>> ReconstructionSettings.from_dict({"smoothing": 3, "fov_degrees": 60}).camera
        'pinhole'
        >>> ReconstructionSettings.from_dict({"fov_degrees": 200})
        Traceback (most recent call last):
        ...
        tui_mocap.reconstruction.settings.SettingsError: fov_degrees: field of view must be between 0 and 180 degrees, got 200.0
        """
        if not isinstance(data, dict):
            raise SettingsError("reconstruction settings must be an object")
        unknown = sorted(set(data) - set(cls().to_dict()))
        if unknown:
            raise SettingsError(f"unknown reconstruction setting {unknown[0]!r}")
        fov = _number(data, "fov_degrees")
        camera = data.get("camera") or (PINHOLE if fov is not None else ORTHOGRAPHIC)
        side = data.get("side_on_frame")
        if side is not None and (isinstance(side, bool) or not isinstance(side, int)):
            raise SettingsError(f"side_on_frame: expected a frame number, got {side!r}")
        smoothing = data.get("smoothing", 0) or 0
        if isinstance(smoothing, bool) or not isinstance(smoothing, int):
            raise SettingsError(f"smoothing: expected a whole number of frames, got {smoothing!r}")
        refine = data.get("refine", True)
        if not isinstance(refine, bool):
            raise SettingsError(f"refine: expected true or false, got {refine!r}")
        return cls(_number(data, "scale"), side, smoothing, camera, fov, _number(data, "elevation_degrees"),
                   data.get("depth", "auto"), refine)

    def with_overrides(self, **changes) -> "ReconstructionSettings":
        """These settings with every change that is not None applied (a command line over a project).

        >>> ReconstructionSettings(smoothing=3).with_overrides(smoothing=None, fov_degrees=50.0).to_dict()["camera"]
        'pinhole'
        """
        given = {k: v for k, v in changes.items() if v is not None}
        if given.get("fov_degrees") is not None and "camera" not in given:
            given["camera"] = PINHOLE
        return replace(self, **given)

    def camera_model(self, image_size: tuple[int, int] | None) -> CameraModel:
        if self.camera == PINHOLE:
            if image_size is None:
                raise SettingsError("a pinhole camera (field of view) needs the image size")
            return CameraModel.pinhole(self.fov_degrees, image_size)
        return CameraModel(image_size=image_size)


def _number(data: dict, key: str) -> float | None:
    value = data.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SettingsError(f"{key}: expected a number, got {value!r}")
    return float(value)


def settings_problem(settings: ReconstructionSettings) -> str | None:
    """What is wrong with ``settings``, or None."""
    if settings.scale is not None and not settings.scale > 0:
        return f"scale: must be positive, got {settings.scale:g}"
    if settings.side_on_frame is not None and settings.side_on_frame < 0:
        return f"side_on_frame: frames count from 0, got {settings.side_on_frame}"
    if settings.smoothing < 0:
        return f"smoothing: must be 0 or more frames, got {settings.smoothing}"
    if settings.depth not in ("auto", "kept"):
        return f"depth: must be auto or kept, got {settings.depth!r}"
    if settings.elevation_degrees is not None and not -90 < settings.elevation_degrees < 90:
        return f"elevation_degrees: must be between -90 and 90, got {settings.elevation_degrees:g}"
    if settings.camera not in (ORTHOGRAPHIC, PINHOLE):
        return f"camera: must be {ORTHOGRAPHIC} or {PINHOLE}, got {settings.camera!r}"
    if settings.camera == PINHOLE:
        try:
            CameraModel(PINHOLE, settings.fov_degrees, (1, 1))
        except CameraModelError as error:
            return f"fov_degrees: {error}"
    return None


# The one place that knows where today's project keeps the settings: the mark-up's
# "reconstruction" block (scale, side-on frame and smoothing as Markup fields, the rest
# kept beside them).

def markup_settings(markup) -> ReconstructionSettings:
    """The settings stored with a mark-up (:class:`~tui_mocap.annotation.markup.Markup`)."""
    return ReconstructionSettings.from_dict({**markup.reconstruction_extra, "scale": markup.scale,
                                             "side_on_frame": markup.side_on_frame, "smoothing": markup.smoothing})


def store_markup_settings(markup, settings: ReconstructionSettings) -> None:
    """Put ``settings`` into the mark-up, to be saved with the project."""
    data = settings.to_dict()
    markup.scale, markup.side_on_frame, markup.smoothing = data.pop("scale"), data.pop("side_on_frame"), data.pop("smoothing")
    markup.reconstruction_extra = data
