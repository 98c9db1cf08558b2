"""Which part of a source image is shown, and how big: the map between source pixels and
displayed pixels.

A displayed pixel is half a terminal cell (one half block), so a widget of ``cols`` x
``rows`` cells shows ``cols`` x ``2 * rows`` square pixels. At zoom 1 the whole image
fits; zooming keeps the point under the cursor where it is on screen. Source coordinates
are floats with (0, 0) at the top-left corner of the first pixel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

MIN_ZOOM = 1.0
MAX_ZOOM = 8.0


@dataclass(frozen=True)
class ImageViewport:
    image_width: int
    image_height: int
    cols: int
    rows: int
    zoom: float = 1.0
    centre_x: float | None = None  # source point shown at the middle; None: the image's middle
    centre_y: float | None = None

    @property
    def pixel_width(self) -> int:
        return self.cols

    @property
    def pixel_height(self) -> int:
        return 2 * self.rows

    @property
    def fit_scale(self) -> float:
        """Displayed pixels per source pixel at zoom 1.

        >>> ImageViewport(960, 540, 80, 20).fit_scale
        0.07407407407407407
        """
        if self.image_width <= 0 or self.image_height <= 0 or self.cols <= 0 or self.rows <= 0:
            return 1.0
        return min(self.pixel_width / self.image_width, self.pixel_height / self.image_height)

    @property
    def scale(self) -> float:
        return self.fit_scale * self.zoom

    @property
    def centre(self) -> tuple[float, float]:
        x = self.image_width / 2 if self.centre_x is None else self.centre_x
        y = self.image_height / 2 if self.centre_y is None else self.centre_y
        return x, y

    @property
    def origin(self) -> tuple[float, float]:
        """The source point at the top-left corner of the first displayed pixel."""
        x, y = self.centre
        return x - self.pixel_width / 2 / self.scale, y - self.pixel_height / 2 / self.scale

    @property
    def source_per_pixel(self) -> float:
        """How far one displayed pixel is in source pixels: one cursor step."""
        return 1.0 / self.scale

    def to_display(self, x: float, y: float) -> tuple[float, float]:
        """Source point to displayed-pixel coordinates (pixel ``i`` spans ``i..i+1``).

        >>> ImageViewport(100, 100, 50, 25).to_display(50.0, 50.0)
        (25.0, 25.0)
        """
        ox, oy = self.origin
        return (x - ox) * self.scale, (y - oy) * self.scale

    def to_source(self, px: float, py: float) -> tuple[float, float]:
        ox, oy = self.origin
        return ox + px / self.scale, oy + py / self.scale

    def cell_to_source(self, col: int, row: int) -> tuple[float, float]:
        """The source point at the middle of a cell (where a mouse click lands).

        >>> ImageViewport(100, 100, 50, 25).cell_to_source(0, 0)
        (1.0, 2.0)
        """
        return self.to_source(col + 0.5, 2 * row + 1.0)

    def source_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """The cell a source point is drawn in (a marker's own cell).

        >>> ImageViewport(100, 100, 50, 25).source_to_cell(1.0, 2.0)
        (0, 0)
        >>> ImageViewport(100, 100, 50, 25).source_to_cell(3.9, 7.9)
        (1, 1)
        """
        px, py = self.to_display(x, y)
        return math.floor(px), math.floor(py / 2)

    def resized(self, cols: int, rows: int) -> ImageViewport:
        return self._clamped(replace(self, cols=cols, rows=rows))

    def zoomed(self, zoom: float, x: float, y: float) -> ImageViewport:
        """Zoom to ``zoom`` (clamped to 1..8) keeping source point (x, y) where it is on screen.

        >>> v = ImageViewport(100, 100, 50, 25).zoomed(2, 25.0, 25.0)
        >>> v.to_display(25.0, 25.0), v.zoom
        ((12.5, 12.5), 2.0)
        """
        zoom = min(max(float(zoom), MIN_ZOOM), MAX_ZOOM)
        if zoom == MIN_ZOOM:
            return replace(self, zoom=zoom, centre_x=None, centre_y=None)
        px, py = self.to_display(x, y)
        scale = self.fit_scale * zoom
        origin_x, origin_y = x - px / scale, y - py / scale
        moved = replace(self, zoom=zoom, centre_x=origin_x + self.pixel_width / 2 / scale,
                        centre_y=origin_y + self.pixel_height / 2 / scale)
        return self._clamped(moved)

    def panned(self, dx_pixels: float, dy_pixels: float) -> ImageViewport:
        """Move the view by displayed pixels (positive: show what lies right / below)."""
        x, y = self.centre
        return self._clamped(replace(self, centre_x=x + dx_pixels / self.scale, centre_y=y + dy_pixels / self.scale))

    def following(self, x: float, y: float, margin: int = 2) -> ImageViewport:
        """The view panned just enough that source point (x, y) is on screen."""
        px, py = self.to_display(x, y)
        dx = dy = 0.0
        if px < margin:
            dx = px - margin
        elif px > self.pixel_width - margin:
            dx = px - (self.pixel_width - margin)
        if py < margin:
            dy = py - margin
        elif py > self.pixel_height - margin:
            dy = py - (self.pixel_height - margin)
        return self.panned(dx, dy) if dx or dy else self

    def _clamped(self, view: ImageViewport) -> ImageViewport:
        """Keep the middle of the view on the image, so it can never be panned away."""
        if view.zoom <= MIN_ZOOM:
            return replace(view, centre_x=None, centre_y=None)
        x, y = view.centre
        return replace(view, centre_x=min(max(x, 0.0), float(view.image_width)),
                       centre_y=min(max(y, 0.0), float(view.image_height)))
