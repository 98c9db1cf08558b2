"""A pose as text: bones, joints, grid and trail drawn on a braille or ASCII canvas; hit-testing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .ascii import AsciiCanvas
from .camera import Camera
from .canvas import BrailleCanvas, Canvas, Raster
from .scene import Scene, subtree_mask

# Lowest priority first: a selected joint shows over the bone it sits on.
SKELETON_ROLES = ("grid", "trail", "bone", "joint", "subtree", "subtree_joint", "selected")
CANVASES: dict[str, type[Canvas]] = {"braille": BrailleCanvas, "ascii": AsciiCanvas}
TEXT_RENDERERS = tuple(CANVASES)


@dataclass(frozen=True)
class Drawing:
    """A rendered pose and where each point landed, in cell coordinates."""

    raster: Raster
    cells: np.ndarray  # (points, 2) column, row (floats)


def draw_trail(canvas: Canvas, camera: Camera, trail: np.ndarray | None, floor: float) -> None:
    """The root's path ``(positions, 3)`` laid on the floor at height ``floor``, oldest first."""
    if trail is None or len(trail) < 2:
        return
    on_floor = np.array(trail, dtype=np.float64)
    on_floor[:, 1] = floor
    projected = camera.project(on_floor, canvas.viewport)
    canvas.lines(np.stack([projected[:-1], projected[1:]], axis=1), "trail")


def draw_pose(canvas: Canvas, camera: Camera, scene: Scene, points: np.ndarray, *, selected: int | None = None,
              trail: np.ndarray | None = None, grid: bool = True) -> np.ndarray:
    """Draw bones, joints, floor grid and trail; returns the points' dot coordinates."""
    viewport = canvas.viewport
    big = canvas.dots_per_cell[0] > 1
    if grid and len(scene.grid):
        canvas.lines(camera.project(scene.grid, viewport), "grid")
    draw_trail(canvas, camera, trail, float(scene.low[1]))
    dots = camera.project(points, viewport)
    mask = subtree_mask(scene.parents, selected)
    bones = scene.bones
    if len(bones):
        segments = dots[bones]
        in_subtree = mask[bones[:, 1]]
        canvas.lines(segments[~in_subtree], "bone")
        canvas.lines(segments[in_subtree], "subtree")
    joint_size = 2 if big else 1
    canvas.points(dots[~mask], "joint", joint_size)
    others = mask.copy()
    if selected is not None and 0 <= selected < len(mask):
        others[selected] = False
    canvas.points(dots[others], "subtree_joint", joint_size)
    if selected is not None and 0 <= selected < len(mask):
        canvas.points(dots[selected : selected + 1], "selected", 4 if big else 1)
    return dots


def render_pose(renderer: str, columns: int, rows: int, camera: Camera, scene: Scene, points: np.ndarray, *,
                selected: int | None = None, trail: np.ndarray | None = None, grid: bool = True) -> Drawing:
    """Render a pose with a text renderer ("braille" or "ascii") into ``columns`` x ``rows`` cells."""
    canvas = CANVASES[renderer](columns, rows, SKELETON_ROLES)
    dots = draw_pose(canvas, camera, scene, points, selected=selected, trail=trail, grid=grid)
    per_cell = np.array(canvas.dots_per_cell, dtype=np.float64)
    return Drawing(canvas.render(), dots / per_cell)


def nearest_point(cells: np.ndarray, column: float, row: float, radius: float = 3.0) -> int | None:
    """The point nearest a cell (measured in cell widths, cells being twice as tall), or None.

    >>> nearest_point(np.array([[2.0, 2.0], [10.0, 5.0]]), 9.5, 5.0)
    1
    >>> nearest_point(np.array([[2.0, 2.0]]), 30, 20) is None
    True
    """
    cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    if len(cells) == 0:
        return None
    # A click lands somewhere in a cell; compare against the cell's centre.
    dx = cells[:, 0] - (column + 0.5)
    dy = (cells[:, 1] - (row + 0.5)) * 2.0
    distance = np.hypot(dx, dy)
    distance[~np.isfinite(distance)] = np.inf
    best = int(np.argmin(distance))
    return best if distance[best] <= radius else None


__all__ = ["Drawing", "SKELETON_ROLES", "TEXT_RENDERERS", "draw_pose", "nearest_point", "render_pose", "subtree_mask"]
