"""The codec of project.json's ``"reconstruction"`` block: the reconstruction settings
(:class:`~tui_mocap.reconstruction.settings.ReconstructionSettings`, whose table says
what each allows) and the stabilisation settings
(:class:`~tui_mocap.stabilize.settings.StabilizeSettings`) in one JSON object.

Every key is optional, so a project that never set one reads the same as one that set it
to the default. ``side_on_frame`` is a 0-based *source* frame index, like every frame
reference in the project document. Errors name the JSON path and what is allowed.
"""

from __future__ import annotations

from typing import Any

from .. import jsonpath as J
from ..reconstruction.settings import SETTINGS, ReconstructionSettings, SettingsError
from ..stabilize.settings import StabilizeSettings, StabilizeSettingsError

STABILIZE_KEYS = ("stabilize", "stabilize_exclude")
BLOCK_KEYS = tuple(setting.name for setting in SETTINGS) + STABILIZE_KEYS


def encode_settings(reconstruction: ReconstructionSettings, stabilization: StabilizeSettings) -> dict[str, Any]:
    """The block as JSON-ready data, in the order the documentation lists it.

    >>> list(encode_settings(ReconstructionSettings(), StabilizeSettings()))[:3]
    ['scale', 'side_on_frame', 'smoothing']
    """
    data = reconstruction.to_dict()
    data["stabilize"] = stabilization.stabilize
    data["stabilize_exclude"] = [list(rectangle) for rectangle in stabilization.exclude]
    return data


def decode_settings(data: Any, path: list[J.Segment] | None = None,
                    source_frame_count: int | None = None) -> tuple[ReconstructionSettings, StabilizeSettings]:
    """The block read back; unknown keys are refused (a typo would silently be ignored).

    >>> decode_settings({"smoothing": 3, "stabilize": False})[1].stabilize
    False
    >>> try:
    ...     decode_settings({"smoothing": 4})
    ... except J.Invalid as error:
    ...     print(error.where, error.message)
    $.reconstruction.smoothing expected 0 (off) or an odd number of frames from 1 to 1001, got 4
    """
    path = path if path is not None else ["reconstruction"]
    if data is None:
        return ReconstructionSettings(), StabilizeSettings()
    data = J.obj(data, path)
    unknown = sorted(set(data) - set(BLOCK_KEYS))
    if unknown:
        raise J.Invalid(path + [unknown[0]], f"unknown setting {unknown[0]!r}; expected one of " + ", ".join(BLOCK_KEYS))
    values = {key: value for key, value in data.items() if key not in STABILIZE_KEYS}
    try:
        reconstruction = ReconstructionSettings.from_dict(values)
    except SettingsError as error:
        raise J.Invalid(path + [error.name], error.message) from None
    side = reconstruction.side_on_frame
    if side is not None and source_frame_count and side >= source_frame_count:
        raise J.Invalid(path + ["side_on_frame"],
                        f"expected a source frame number from 0 to {source_frame_count - 1} (empty: none), got {side}")
    exclude = J.array(data.get("stabilize_exclude", []), path + ["stabilize_exclude"])
    try:
        stabilization = StabilizeSettings(data.get("stabilize"), tuple(exclude))
    except StabilizeSettingsError as error:
        where = path + [error.name] + ([] if error.index is None else [error.index])
        raise J.Invalid(where, error.message) from None
    return reconstruction, stabilization


def upgrade_saved(data: Any) -> tuple[Any, list[str]]:
    """A block as earlier versions saved it, in today's terms, and what was changed.
    Those versions took an even smoothing window ``n`` as ``n + 1`` frames (a centred
    window has a middle frame); it is read as the window it always was.

    >>> upgrade_saved({"smoothing": 4})
    ({'smoothing': 5}, ['reconstruction.smoothing 4 is read as 5, the window it always averaged over'])
    >>> upgrade_saved({"smoothing": 3})
    ({'smoothing': 3}, [])
    """
    smoothing = data.get("smoothing") if isinstance(data, dict) else None
    if isinstance(smoothing, int) and not isinstance(smoothing, bool) and smoothing > 0 and smoothing % 2 == 0:
        return {**data, "smoothing": smoothing + 1}, [
            f"reconstruction.smoothing {smoothing} is read as {smoothing + 1}, the window it always averaged over"]
    return data, []
