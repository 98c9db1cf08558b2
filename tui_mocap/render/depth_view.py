"""A small braille view of one reconstructed frame, seen from the side or from above, so
the user sees at once which way each bone leans out of the picture; under it, the root's
path over the clip, drawn on the floor as the player draws its trail."""

from __future__ import annotations

import numpy as np

from .camera import Camera, fit
from .canvas import BrailleCanvas, Raster
from .pose_text import draw_trail

DEPTH_ROLES = ("trail", "bone", "unsure", "joint", "selected")
THREE_QUARTER = (-60.0, 15.0)  # yaw, pitch: the picture still recognisable, depth across it


def depth_raster(positions: np.ndarray, parents: np.ndarray, unsure: np.ndarray, selected: int, columns: int, rows: int,
                 camera: Camera, trail: np.ndarray | None = None) -> Raster:
    """Bones of ``positions (joints, 3)`` (Y up, Z towards the picture's camera), uncertain
    ones in their own role, the selected joint's bone on top; the view fits the pose, and
    the root's ``trail (frames, 3)`` runs on the floor under its lowest joint, leaving the
    view where it goes further.

    >>> r = depth_raster(np.array([[0, 0, 0], [0, -1.0, 1.0]]), np.array([-1, 0]), np.array([False, True]), 1, 6, 3,
    ...                  Camera().preset("side"), trail=np.array([[0, 0, -1.0], [0, 0, 1.0]]))
    >>> len(r.lines), [any(role == name for row in r.spans for _, _, role in row) for name in ("selected", "trail")]
    (3, [True, True])
    """
    canvas = BrailleCanvas(columns, rows, DEPTH_ROLES)
    finite = np.isfinite(positions).all(axis=1)
    if columns <= 0 or rows <= 0 or not finite.any():
        return canvas.render()
    viewport = canvas.viewport
    fitted = fit(camera, positions[finite], viewport)
    fitted = fitted.zoomed(camera.zoom) if camera.zoom != 1.0 else fitted
    draw_trail(canvas, fitted, trail, float(np.min(positions[finite, 1])))
    dots = fitted.project(np.nan_to_num(positions), viewport)
    bones = np.flatnonzero((parents >= 0) & finite & finite[parents.clip(0)])
    for role, mask in (("bone", ~unsure[bones]), ("unsure", unsure[bones])):
        chosen = bones[mask]
        if chosen.size:
            canvas.lines(np.stack([dots[parents[chosen]], dots[chosen]], axis=1), role)
    canvas.points(dots[finite], "joint")
    if 0 <= selected < len(parents) and finite[selected]:
        if parents[selected] >= 0 and finite[parents[selected]]:
            canvas.lines(np.stack([dots[parents[selected]], dots[selected]])[None], "selected")
        canvas.points(dots[selected][None], "selected", size=2)
    return canvas.render()
