"""Colours of the drawing roles, shared by the terminal view and the matplotlib pictures."""

from __future__ import annotations

BACKGROUND = "#101418"
ROLE_COLOURS: dict[str, str] = {
    "grid": "#4e5660",
    "trail": "#d7af5f",
    "bone": "#d0d0d0",
    "joint": "#5fafff",
    "subtree": "#ffaf00",
    "subtree_joint": "#ffd75f",
    "selected": "#ff5f5f",
    "unsure": "#d75fd7",  # a bone whose depth sign the reconstruction is not sure of
    "cursor": "#8a8a8a",
    "curve_x": "#ff5f5f",
    "curve_y": "#5fd75f",
    "curve_z": "#5f87ff",
}


def hex_to_rgb(colour: str) -> tuple[int, int, int]:
    """``"#ff8000"`` to ``(255, 128, 0)``.

    >>> hex_to_rgb("#ff8000")
    (255, 128, 0)
    """
    value = colour.lstrip("#")
    return int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16)
