"""Playback state shared by the player, the capture view and the mark-up: VCR semantics, no UI.

The shown frame is derived from a clock times the speed, never from counting timer
ticks, so playback keeps real time and drops frames when the terminal is slow. The
clock is injectable so tests are deterministic.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

SPEEDS = (0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 4.0, 8.0)


def frame_label(index: int, count: int) -> str:
    """The one frame counter of the app: 1-based.

    >>> frame_label(0, 96)
    'Frame 1/96'
    """
    return f"Frame {index + 1 if count else 0}/{count}"


def timecode(seconds: float) -> str:
    """``MM:SS.mmm``.

    >>> timecode(75.25)
    '01:15.250'
    """
    minutes, rest = divmod(max(seconds, 0.0), 60.0)
    return f"{int(minutes):02d}:{rest:06.3f}"


def scrubber_column(frame: int, frame_count: int, width: int) -> int:
    """The scrubber column that shows ``frame``: the inverse of :func:`scrubber_frame`, so a
    click on a mark goes to its frame even when there are fewer frames than columns.

    >>> scrubber_column(0, 100, 10), scrubber_column(99, 100, 10), scrubber_column(50, 100, 10), scrubber_column(4, 5, 100)
    (0, 9, 5, 99)
    >>> scrubber_column(0, 100, 21), scrubber_column(99, 100, 21), scrubber_column(50, 101, 21)
    (0, 20, 10)
    """
    if frame_count <= 1 or width <= 1:
        return 0
    return min(width - 1, max(0, round(frame * (width - 1) / (frame_count - 1))))


def scrubber_frame(column: int, frame_count: int, width: int) -> int:
    """The frame a click on scrubber ``column`` goes to (first and last columns reach both ends).

    >>> scrubber_frame(0, 100, 10), scrubber_frame(9, 100, 10), scrubber_frame(5, 100, 10)
    (0, 99, 55)
    >>> scrubber_frame(0, 100, 21), scrubber_frame(20, 100, 21), scrubber_frame(10, 101, 21)
    (0, 99, 50)
    """
    if frame_count <= 1 or width <= 1:
        return 0
    return min(frame_count - 1, max(0, round(column * (frame_count - 1) / (width - 1))))


@dataclass
class Playback:
    """Which frame is shown, and how it moves.

    >>> now = [0.0]
    >>> p = Playback(frame_count=100, fps=10, clock=lambda: now[0])
    >>> p.play(); now[0] = 1.0; p.update()
    10
    >>> p.reverse(); now[0] = 1.5; p.update()
    5
    """

    frame_count: int
    fps: float
    clock: Callable[[], float] = time.monotonic
    frame: int = 0
    playing: bool = False
    direction: int = 1
    speed: float = 1.0
    loop: bool = True
    _anchor_time: float = field(default=0.0, repr=False)
    _anchor_frame: float = field(default=0.0, repr=False)

    # -- the clock
    def _reanchor(self) -> None:
        self._anchor_time = self.clock()
        self._anchor_frame = float(self.frame)

    def update(self) -> int:
        """Advance to the frame the clock says; returns the shown frame."""
        if not self.playing or self.frame_count == 0:
            return self.frame
        elapsed = self.clock() - self._anchor_time
        position = self._anchor_frame + self.direction * elapsed * self.fps * self.speed
        last = self.frame_count - 1
        if self.loop and self.frame_count > 0:
            self.frame = int(position // 1) % self.frame_count
        else:
            clamped = min(max(position, 0.0), float(last))
            self.frame = int(clamped // 1)
            if position >= last + 1 or position < 0:
                self.frame = last if self.direction > 0 else 0
                self.playing = False
        return self.frame

    # -- VCR actions
    def play(self) -> None:
        if self.frame_count <= 1:  # nothing to move to: a still pose stays paused
            return
        if not self.loop:
            # Play from the start again when at the end, as video players do.
            if self.direction > 0 and self.frame >= self.frame_count - 1:
                self.frame = 0
            elif self.direction < 0 and self.frame <= 0:
                self.frame = self.frame_count - 1
        self.playing = True
        self._reanchor()

    def pause(self) -> None:
        self.update()
        self.playing = False

    def toggle(self) -> None:
        self.pause() if self.playing else self.play()

    def stop(self) -> None:
        """Stop and rewind to the first frame."""
        self.playing = False
        self.frame = 0

    def reverse(self) -> None:
        self.update()
        self.direction = -self.direction
        self._reanchor()

    def step(self, frames: int) -> int:
        """Move by ``frames`` (pauses playback); wraps when looping, else clamps."""
        self.update()
        self.playing = False
        if self.frame_count:
            target = self.frame + frames
            self.frame = target % self.frame_count if self.loop else min(max(target, 0), self.frame_count - 1)
        return self.frame

    def seek(self, frame: int) -> int:
        """Go to a 0-based frame, clamped; keeps playing if playing."""
        self.frame = min(max(int(frame), 0), max(self.frame_count - 1, 0))
        self._reanchor()
        return self.frame

    def first(self) -> int:
        return self.seek(0)

    def last(self) -> int:
        return self.seek(self.frame_count - 1)

    def faster(self) -> float:
        return self._set_speed(next((s for s in SPEEDS if s > self.speed + 1e-9), SPEEDS[-1]))

    def slower(self) -> float:
        return self._set_speed(next((s for s in reversed(SPEEDS) if s < self.speed - 1e-9), SPEEDS[0]))

    def _set_speed(self, speed: float) -> float:
        self.update()
        self.speed = speed
        self._reanchor()
        return speed

    def toggle_loop(self) -> bool:
        self.update()
        self.loop = not self.loop
        self._reanchor()
        return self.loop

    # -- display
    @property
    def time(self) -> float:
        return self.frame / self.fps if self.fps else 0.0

    def state_text(self) -> str:
        """Speed and direction, playing or paused, looping or once: the words every
        screen's counter uses.

        >>> Playback(frame_count=96, fps=30.0, speed=1.5, direction=-1, loop=False).state_text()
        '1.5x rev  paused  once'
        """
        direction = "fwd" if self.direction > 0 else "rev"
        state = "playing" if self.playing else "paused"
        return f"{self.speed:g}x {direction}  {state}  {'loop' if self.loop else 'once'}"

    def status(self) -> str:
        """``Frame N/M``, time and :meth:`state_text`, always, playing or not.

        >>> Playback(frame_count=96, fps=30.0).status()
        'Frame 1/96  00:00.000  1x fwd  paused  loop'
        """
        return f"{frame_label(self.frame, self.frame_count)}  {timecode(self.time)}  {self.state_text()}"
