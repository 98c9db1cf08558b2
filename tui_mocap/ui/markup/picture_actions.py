"""Placing on the mark-up screen's picture: the cursor keys, panning and zooming, a click
that places the prompted joint or, on a marker's own cell, grabs that joint, and a drag
that moves it (one undo step when let go)."""

from __future__ import annotations

from collections.abc import Callable

from ...markup_editor.session import MarkupSession
from .markup_picture import MarkupPicture


class PictureActions:
    """For the mark-up screen: it provides the session, its ``picture``, ``_attempt`` (run a
    session call, tell what went wrong), ``_say`` (tell what was done), ``_info`` (the info line) and ``redraw``."""

    session: MarkupSession
    picture: MarkupPicture
    _attempt: Callable[..., object]
    _say: Callable[[object], None]
    _info: Callable[[], None]
    redraw: Callable[..., None]

    def action_place(self) -> None:
        self._attempt(self.session.place)

    def action_cursor(self, dx: int, dy: int) -> None:
        self.session.move_cursor(self.picture.view, dx, dy)
        self.redraw(picture_only=True)

    def action_pan(self, dx: int, dy: int) -> None:
        self.picture.set_view(self.picture.view.panned(dx, dy))
        self._info()

    def action_zoom(self, steps: int) -> None:
        self._zoom(steps, *self.session.cursor)

    def _zoom(self, steps: int, x: float, y: float) -> None:
        view = self.picture.view
        zoom = view.zoom * 2 if steps > 0 else view.zoom / 2
        self.picture.set_view(view.zoomed(zoom, x, y))
        self._info()

    def on_markup_picture_pressed(self, event: MarkupPicture.Pressed) -> None:
        self._say(self._attempt(lambda: self.session.press(self.picture.view, event.x, event.y)))

    def on_markup_picture_dragged(self, event: MarkupPicture.Dragged) -> None:
        self.session.drag_to(event.x, event.y)
        self.redraw(picture_only=True)

    def on_markup_picture_released(self, event: MarkupPicture.Released) -> None:
        self._attempt(self.session.drag_end)

    def on_markup_picture_zoom(self, event: MarkupPicture.Zoom) -> None:
        self._zoom(event.steps, event.x, event.y)

    def on_markup_picture_resized(self, event: MarkupPicture.Resized) -> None:
        self.redraw(picture_only=True)
