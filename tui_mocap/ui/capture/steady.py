"""The capture screen's steadied picture: each frame warped by the camera's motion into the
first grabbed frame's view, so what is left moving is the subject.

The camera motion is computed (in a thread, with its progress on the status line) over the
grabbed range and cached in the project folder; frames outside that range are shown as filmed.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Protocol

import numpy as np
from textual.message import Message

from ...progress import progress_line
from ...project import Project
from ...stabilize.apply import into_shot_reference, steadied_image
from ...stabilize.camera_motion import CameraMotion, CameraMotionError
from ...stabilize.project_link import project_camera_motion, project_subject
from ...video.source import SourceError

Load = Callable[[], np.ndarray]
Post = Callable[[Message], bool]


class SteadyProgress(Message):
    """How far following the camera has got."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text


class SteadyComputed(Message):
    """The camera's motion over the grabbed frames, or why it could not be followed."""

    def __init__(self, result: CameraMotion | str) -> None:
        super().__init__()
        self.result = result


class SteadyScreen(Protocol):
    """What the steadied picture asks of its screen."""

    def notify(self, message: str, *, severity: str = ..., timeout: float | None = ...) -> None: ...

    def refresh_picture(self) -> None: ...

    def refresh_status(self) -> None: ...

    def start_following_camera(self) -> None:
        """Run :func:`follow_camera` in a worker; its messages come back to
        :meth:`SteadyPicture.show_progress` and :meth:`SteadyPicture.done`."""


def follow_camera(project: Project, post: Post) -> None:
    """Follow the camera over the grabbed frames (slow: run it in a thread), posting progress
    and then the motion."""
    last = [-1]

    def report(done: int, total: int, _: str) -> None:
        if done == total or done - last[0] >= 10:
            last[0] = done
            post(SteadyProgress(progress_line(done, total, "frames steadied", width=16)))

    try:
        result: CameraMotion | str = project_camera_motion(project, project_subject(project), progress=report)
    except (CameraMotionError, SourceError) as error:
        result = f"Cannot steady the picture: {error.message}"
    post(SteadyComputed(result))


class SteadyPicture:
    """The toggle's state: wanted by the user, and the camera motion once computed."""

    def __init__(self, project: Project, screen: SteadyScreen) -> None:
        self.project = project
        self.screen = screen
        self.wanted = False
        self.motion: CameraMotion | None = None
        self.progress = ""  # non-empty while the camera motion is computed
        self._computed_for: list[int] = []  # the grabbed frames the motion was computed over

    @property
    def computing(self) -> bool:
        return bool(self.progress)

    @property
    def on(self) -> bool:
        return self.wanted and self.motion is not None and not self.computing

    def toggle(self) -> None:
        screen = self.screen
        if self.wanted:
            self.wanted = False
            screen.notify("Showing the picture as filmed", timeout=3)
            screen.refresh_picture()
            return
        if not self.project.frames:
            screen.notify("Grab frames first: the camera's motion is followed over the grabbed frames", severity="warning")
            return
        self.wanted = True
        if self.motion is not None and self._computed_for == self.project.indices:
            screen.refresh_picture()
        elif not self.computing:
            self._start()

    def _start(self) -> None:
        self.progress = "Steadying..."
        self._computed_for = list(self.project.indices)
        self.screen.refresh_picture()
        self.screen.start_following_camera()

    def show_progress(self, text: str) -> None:
        if self.progress:
            self.progress = text
            self.screen.refresh_status()

    def done(self, result: CameraMotion | str) -> None:
        self.progress = ""
        if isinstance(result, str):
            self.wanted = False
            self.motion = None
            self.screen.notify(result, severity="warning", timeout=10)
            self.screen.refresh_picture()
            return
        self.motion = result
        if self.wanted:
            first, last = result.start + 1, result.stop
            cuts = f"; the footage cuts before frame {', '.join(str(c + 1) for c in result.cuts)}" if result.cuts else ""
            self.screen.notify(f"Steadied picture: the camera's motion taken out over frames {first}-{last}{cuts}", timeout=5)
        self.screen.refresh_picture()

    def status(self) -> str:
        return self.progress or ("steady" if self.on else "")

    def wrap(self, key: Hashable, load: Load, index: int) -> tuple[Hashable, Load]:
        """The picture request for source frame ``index``, steadied when the toggle is on
        and the frame is in the computed range."""
        if self.wanted and not self.computing and self.project.indices != self._computed_for:
            if self.project.frames:
                self._start()  # frames were grabbed or removed: follow the camera over the new range
            else:
                self.wanted = False
            return key, load
        motion = self.motion
        if not self.on or motion is None or not motion.start <= index < motion.stop:
            return key, load
        transform = into_shot_reference(motion, index)
        return (*key, "steady"), lambda: steadied_image(load(), transform)
