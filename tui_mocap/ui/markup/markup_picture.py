"""The frame with its skeleton as half-block cells; mouse presses and drags become source
points (the core's viewport does the mapping).

Only the rows that changed are sent to the terminal (a marker moved costs a few rows), and
while the screen plays, frames keep within the bandwidth budget (:mod:`..picture_budget`):
skipped when over it, reduced in colour when twelve a second would not fit.
"""

from __future__ import annotations

from itertools import count

from textual import events
from textual.message import Message

from ...markup_editor.overlay import SkeletonOverlay, render_markup_view
from ...markup_editor.viewport import ImageViewport
from ..halfblock_picture import HalfBlockPicture, cells_to_strips
from ..picture_budget import ScreenBudget

_pictures = count()


class MarkupPicture(HalfBlockPicture):
    """Paints what :func:`render_markup_view` gives for the current frame and view."""

    DEFAULT_CSS = """
    MarkupPicture { width: 1fr; height: 1fr; background: #181818; }
    """

    class Pressed(Message):
        def __init__(self, x: float, y: float) -> None:
            super().__init__()
            self.x, self.y = x, y

    class Dragged(Message):
        def __init__(self, x: float, y: float) -> None:
            super().__init__()
            self.x, self.y = x, y

    class Released(Message):
        pass

    class Zoom(Message):
        def __init__(self, steps: int, x: float, y: float) -> None:
            super().__init__()
            self.steps, self.x, self.y = steps, x, y

    class Resized(Message):
        pass

    def __init__(self, image_width: int, image_height: int, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.view = ImageViewport(image_width, image_height, 1, 1)
        self._image = None
        self._overlay: SkeletonOverlay | None = None
        self._dragging = False
        self.budget: ScreenBudget | None = None  # made on mount, when the terminal is known

    def on_mount(self) -> None:
        self.budget = ScreenBudget(self.app)

    @property
    def has_image(self) -> bool:
        return self._image is not None

    def show_frame(self, image, overlay: SkeletonOverlay | None) -> None:
        self._image, self._overlay = image, overlay
        self._rebuild()

    def set_view(self, view: ImageViewport) -> None:
        self.view = view
        self._rebuild()

    def _rebuild(self) -> None:
        width, height = self.size
        if width <= 0 or height <= 0:
            return
        if (self.view.cols, self.view.rows) != (width, height):
            self.view = self.view.resized(width, height)
        playback = getattr(self.screen, "playback", None)
        if self.budget is not None and not self.budget.may_send(bool(getattr(playback, "playing", False))):
            return  # over budget while playing: this frame is skipped
        cells = render_markup_view(self._image, self.view, self._overlay)
        if self.budget is None:
            self.show(next(_pictures), cells_to_strips(cells), cells.cols, cells.keys)
            return
        strips, keys = self.budget.reduce(cells)
        self.budget.shown(keys, self.show(next(_pictures), strips, cells.cols, keys))

    def on_resize(self, event: events.Resize) -> None:
        self._rebuild()
        self.post_message(self.Resized())

    def _source_point(self, event: events.MouseEvent) -> tuple[float, float] | None:
        offset = event.get_content_offset(self)
        if offset is None:
            return None
        return self.view.cell_to_source(offset.x, offset.y)

    def on_mouse_down(self, event: events.MouseDown) -> None:
        if event.button != 1 or (point := self._source_point(event)) is None:
            return
        self._dragging = True
        self.capture_mouse()
        self.post_message(self.Pressed(*point))

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if not self._dragging:
            return
        offset = event.get_content_offset(self)
        if offset is None:  # outside the picture while captured: keep the last point
            return
        self.post_message(self.Dragged(*self.view.cell_to_source(offset.x, offset.y)))

    def on_mouse_up(self, event: events.MouseUp) -> None:
        if not self._dragging:
            return
        self._dragging = False
        self.release_mouse()
        self.post_message(self.Released())

    def on_mouse_scroll_up(self, event: events.MouseScrollUp) -> None:
        if (point := self._source_point(event)) is not None:
            self.post_message(self.Zoom(1, *point))

    def on_mouse_scroll_down(self, event: events.MouseScrollDown) -> None:
        if (point := self._source_point(event)) is not None:
            self.post_message(self.Zoom(-1, *point))
