"""The user's reconstruction settings: one table of names, kinds, ranges and messages.

Every surface that takes a setting checks it here: the project's ``"reconstruction"``
block (through its codec, :mod:`tui_mocap.project.settings`), the command line's
``convert`` options and the mark-up's settings dialog (``R``). A value is accepted or
refused alike everywhere, with the same message.

``side_on_frame`` is a 0-based *source* frame, like every frame reference of a project;
:func:`side_on_row` maps it to a row of the points in the one place that needs it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from .camera_model import ORTHOGRAPHIC, PINHOLE, CameraModel

__all__ = ["CAMERAS", "DEPTH_MODES", "MAX_SCALE", "MAX_SMOOTHING", "ORTHOGRAPHIC", "PINHOLE", "SETTINGS",
           "ReconstructionSettings", "Setting", "SettingsError", "check_setting", "settings_from_text", "side_on_row"]

CAMERAS = (ORTHOGRAPHIC, PINHOLE)
DEPTH_MODES = ("auto", "kept")
MAX_SMOOTHING = 1001  # frames: odd, so a centred window has a middle frame
MAX_SCALE = 1e12  # pixels per length unit: the largest number a motion file is written with


class SettingsError(ValueError):
    """A setting no reconstruction can use; ``name`` is the setting, the message says what
    is allowed."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.name = name
        self.message = message


@dataclass(frozen=True)
class Setting:
    """One row of the table: what a setting holds and which values it allows."""

    name: str
    kind: str  # "number", "whole", "choice" or "flag"
    allowed: str  # the values allowed, as a message says them
    optional: bool = False  # None (null, an empty field) is allowed: found by the reconstruction
    low: float | None = None
    high: float | None = None
    low_open: bool = False  # the range excludes ``low``
    high_open: bool = False  # ... and ``high``
    choices: tuple[str, ...] = ()
    odd: bool = False  # a window of frames: 0, or odd

    def check(self, value: Any) -> Any:
        """``value`` as the setting holds it (a whole number of a number setting becomes
        a float), or :class:`SettingsError` naming the setting and what is allowed.

        >>> SETTINGS_BY_NAME["smoothing"].check(5)
        5
        >>> SETTINGS_BY_NAME["smoothing"].check(4)
        Traceback (most recent call last):
        ...
        tui_mocap.reconstruction.settings.SettingsError: smoothing: expected 0 (off) or an odd number of frames from 1 to 1001, got 4
        """
        if value is None:
            if self.optional:
                return None
            raise self.refuse(value)
        if self.kind == "flag":
            if not isinstance(value, bool):
                raise self.refuse(value)
            return value
        if self.kind == "choice":
            if value not in self.choices:
                raise self.refuse(value)
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.refuse(value)
        if self.kind == "whole" and not isinstance(value, int):
            raise self.refuse(value)
        if value != value or value in (float("inf"), float("-inf")):
            raise self.refuse(value)
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            raise self.refuse(value)
        if self.high is not None and (value >= self.high if self.high_open else value > self.high):
            raise self.refuse(value)
        if self.kind == "whole":
            value = int(value)
            if self.odd and value != 0 and value % 2 == 0:
                raise self.refuse(value)
            return value
        return float(value)

    def refuse(self, value: Any) -> SettingsError:
        shown = "nothing" if value is None else repr(value) if isinstance(value, str) else f"{value!r}".lower() \
            if isinstance(value, bool) else f"{value:g}" if isinstance(value, float) else str(value)
        return SettingsError(self.name, f"expected {self.allowed}, got {shown}")


SETTINGS: tuple[Setting, ...] = (
    Setting("scale", "number", f"a number of pixels per length unit above 0 and at most {MAX_SCALE:g} "
            "(empty: fitted)", optional=True, low=0.0, high=MAX_SCALE, low_open=True),
    Setting("side_on_frame", "whole", "a source frame number from 0 (empty: none)", optional=True, low=0),
    Setting("smoothing", "whole", f"0 (off) or an odd number of frames from 1 to {MAX_SMOOTHING}",
            low=0, high=MAX_SMOOTHING, odd=True),
    Setting("camera", "choice", " or ".join(CAMERAS), choices=CAMERAS),
    Setting("fov_degrees", "number", "a field of view in degrees above 0 and below 180 (empty: orthographic)",
            optional=True, low=0.0, high=180.0, low_open=True, high_open=True),
    Setting("elevation_degrees", "number", "an angle in degrees above -90 and below 90 (empty: estimated)",
            optional=True, low=-90.0, high=90.0, low_open=True, high_open=True),
    Setting("depth", "choice", " or ".join(DEPTH_MODES), choices=DEPTH_MODES),
    Setting("refine", "flag", "true or false"),
)
SETTINGS_BY_NAME = {setting.name: setting for setting in SETTINGS}


def check_setting(name: str, value: Any) -> Any:
    """``value`` checked against the table row of ``name``.

    >>> check_setting("fov_degrees", 60)
    60.0
    """
    return SETTINGS_BY_NAME[name].check(value)


@dataclass(frozen=True)
class ReconstructionSettings:
    """What the user set for turning 2D marks into 3D; every field is checked against the
    table on construction, so an instance is always usable.

    >>> ReconstructionSettings(smoothing=3).camera
    'orthographic'
    >>> ReconstructionSettings(camera="pinhole")
    Traceback (most recent call last):
    ...
    tui_mocap.reconstruction.settings.SettingsError: fov_degrees: a pinhole camera needs its horizontal field of view
    """

    scale: float | None = None  # pixels per unit of relative length; None: found by the fit
    side_on_frame: int | None = None  # a source frame where the subject is seen side-on (bones at full length)
    smoothing: int = 0  # centred moving average over this many frames of the 2D points (0: off)
    camera: str = ORTHOGRAPHIC
    fov_degrees: float | None = None  # horizontal; pinhole only
    elevation_degrees: float | None = None  # camera above (+) or below (-) the subject; None: estimated from the clip
    depth: str = "auto"  # "auto": signs solved over the clip; "kept": the user's signs carried forward
    # Whole-clip least squares after the signs (always with a pinhole camera): it fits the
    # scale, so perfect points are not clamped, and the signs are solved once more on its
    # bones. Measured (bench/bench_depth.py, ten captures, 1 px, orthographic, no user
    # input): from 15 degrees above 2.3 -> 2.0 degrees median, wrong signs 13% -> 4%;
    # level 2.1 -> 2.0. On by default; off with --no-refine.
    refine: bool = True

    def __post_init__(self) -> None:
        for setting in SETTINGS:
            object.__setattr__(self, setting.name, setting.check(getattr(self, setting.name)))
        if self.camera == PINHOLE and self.fov_degrees is None:
            raise SettingsError("fov_degrees", "a pinhole camera needs its horizontal field of view")

    def to_dict(self) -> dict[str, Any]:
        return {setting.name: getattr(self, setting.name) for setting in SETTINGS}

    @classmethod
    def from_dict(cls, data: Any) -> ReconstructionSettings:
        """Settings from a stored block; keys it does not have take their defaults, keys it
        does not know are refused (a typo would silently be ignored).

        >>> ReconstructionSettings.from_dict({"smoothing": 3, "fov_degrees": 60, "camera": "pinhole"}).fov_degrees
        60.0
        >>> ReconstructionSettings.from_dict({"fov_degrees": 200, "camera": "pinhole"})
        Traceback (most recent call last):
        ...
        tui_mocap.reconstruction.settings.SettingsError: fov_degrees: expected a field of view in degrees above 0 and below 180 (empty: orthographic), got 200
        """
        if not isinstance(data, dict):
            raise SettingsError("reconstruction", "expected an object of settings")
        unknown = sorted(set(data) - set(SETTINGS_BY_NAME))
        if unknown:
            raise SettingsError(unknown[0], "unknown setting; expected one of " + ", ".join(SETTINGS_BY_NAME))
        for name, value in data.items():
            check_setting(name, value)  # each one's own message before any combination is judged
        return cls(**data)

    def with_overrides(self, **changes: Any) -> ReconstructionSettings:
        """These settings with every change that is not None applied (a command line over a
        project); a field of view makes the camera a pinhole.

        >>> ReconstructionSettings(smoothing=3).with_overrides(smoothing=None, fov_degrees=50.0).camera
        'pinhole'
        """
        given = {name: value for name, value in changes.items() if value is not None}
        for name, value in given.items():
            check_setting(name, value)
        if "fov_degrees" in given and "camera" not in given:
            given["camera"] = PINHOLE
        return replace(self, **given)

    def camera_model(self, image_size: tuple[int, int] | None) -> CameraModel:
        if self.camera == PINHOLE:
            if image_size is None:
                raise SettingsError("fov_degrees", "a pinhole camera (field of view) needs the image size")
            return CameraModel.pinhole(self.fov_degrees, image_size)
        return CameraModel(image_size=image_size)


def side_on_row(side_on_frame: int | None, frame_indices: list[int] | None) -> int | None:
    """The row of the points that holds source frame ``side_on_frame`` (rows are the source
    frames ``frame_indices``; None: row n is frame n). A frame that is not among them is a
    :class:`SettingsError`.

    >>> side_on_row(58, [10, 34, 58]), side_on_row(2, None), side_on_row(None, [1])
    (2, 2, None)
    """
    if side_on_frame is None or frame_indices is None:
        return side_on_frame
    try:
        return frame_indices.index(side_on_frame)
    except ValueError:
        raise SettingsError("side_on_frame", f"source frame {side_on_frame} is not one of the grabbed frames "
                            f"({_frames_text(frame_indices)})") from None


def _frames_text(indices: list[int]) -> str:
    """The first few frames and the last.

    >>> _frames_text([1, 2, 3, 4, 5, 6, 7])
    '1, 2, 3, 4, 5, 6 ... 7'
    """
    shown = ", ".join(str(i) for i in indices[:6])
    return shown + (f" ... {indices[-1]}" if len(indices) > 6 else "")


def settings_from_text(base: ReconstructionSettings, texts: dict[str, str]) -> ReconstructionSettings:
    """``base`` with the settings typed into a form (``name: text``; an empty field is None,
    "found by the reconstruction"); a field of view makes the camera a pinhole, an empty
    one orthographic. Errors name the setting and what is allowed.

    >>> settings_from_text(ReconstructionSettings(), {"smoothing": "3", "fov_degrees": "55"}).to_dict()["camera"]
    'pinhole'
    >>> settings_from_text(ReconstructionSettings(), {"smoothing": "three"})
    Traceback (most recent call last):
    ...
    tui_mocap.reconstruction.settings.SettingsError: smoothing: expected 0 (off) or an odd number of frames from 1 to 1001, got 'three'
    """
    values: dict[str, Any] = {}
    for name, text in texts.items():
        setting = SETTINGS_BY_NAME[name]
        text = text.strip()
        if not text:
            values[name] = None if setting.optional else 0 if setting.kind == "whole" else None
            continue
        try:
            values[name] = int(text) if setting.kind == "whole" else float(text)
        except ValueError:
            raise setting.refuse(text) from None
    if "fov_degrees" in texts:
        values["camera"] = ORTHOGRAPHIC if values["fov_degrees"] is None else PINHOLE
    for name, value in values.items():
        check_setting(name, value)
    return replace(base, **values)


assert [f.name for f in fields(ReconstructionSettings)] == [s.name for s in SETTINGS], "the table and the class differ"
