"""The user's stabilisation settings: whether the hand-held camera's own motion is taken
out before reconstruction, and which parts of the picture are kept out of the background.

Stored with the project beside the reconstruction settings (``"stabilize"`` and
``"stabilize_exclude"`` of project.json's ``"reconstruction"`` block).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

Rectangle = tuple[float, float, float, float]  # x, y, width, height in source pixels


class StabilizeSettingsError(ValueError):
    """A stabilisation setting that cannot be used; ``name`` is the setting, ``index`` the
    rectangle (None for the on/off setting)."""

    def __init__(self, name: str, message: str, index: int | None = None) -> None:
        super().__init__(f"{name}{'' if index is None else f'[{index}]'}: {message}")
        self.name, self.message, self.index = name, message, index


@dataclass(frozen=True)
class StabilizeSettings:
    """``stabilize``: True (on: refuse a BVH when the background cannot be followed), False
    (off: the points as filmed) or None (automatic: on for a video whose background can be
    followed). ``exclude``: rectangles kept out of the background.

    >>> StabilizeSettings(None, ((0, 0, 10, 5),)).exclude
    ((0.0, 0.0, 10.0, 5.0),)
    >>> StabilizeSettings(exclude=((0, 0, -1, 5),))
    Traceback (most recent call last):
    ...
    tui_mocap.stabilize.settings.StabilizeSettingsError: stabilize_exclude[0]: expected [x, y, width, height] with width and height above 0, got [0, 0, -1, 5]
    """

    stabilize: bool | None = None
    exclude: tuple[Rectangle, ...] = ()

    def __post_init__(self) -> None:
        if self.stabilize is not None and not isinstance(self.stabilize, bool):
            raise StabilizeSettingsError("stabilize", f"expected true, false or null (automatic), got {self.stabilize!r}")
        object.__setattr__(self, "exclude", tuple(_rectangle(entry, number) for number, entry in enumerate(self.exclude)))

    @property
    def setting_name(self) -> str:
        """The setting in a word.

        >>> StabilizeSettings(True).setting_name
        'on'
        """
        return {None: "automatic", True: "on", False: "off"}[self.stabilize]

    def cycled(self) -> StabilizeSettings:
        """Automatic, on, off, in turn.

        >>> StabilizeSettings().cycled().cycled().stabilize
        False
        """
        return StabilizeSettings({None: True, True: False, False: None}[self.stabilize], self.exclude)


def _rectangle(entry: Any, number: int) -> Rectangle:
    values = list(entry) if isinstance(entry, (list, tuple)) else None
    if (values is None or len(values) != 4
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values)
            or not (values[2] > 0 and values[3] > 0)):
        raise StabilizeSettingsError("stabilize_exclude", "expected [x, y, width, height] with width and height above 0, "
                                     f"got {list(entry) if isinstance(entry, (list, tuple)) else entry!r}", number)
    x, y, width, height = (float(v) for v in values)
    return x, y, width, height
