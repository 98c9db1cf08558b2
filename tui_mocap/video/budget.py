"""How many bytes of pictures a second the terminal may receive, and which frames.

:class:`PictureBudget` paces pictures with a token bucket: a frame may be sent while the
bucket is not in debt, and its bytes are taken out. It keeps full pictures and drops frames
first; only when the budget would show fewer than :data:`MIN_FPS` frames a second does it
step down the quality ladder of :func:`.bandwidth.ladder` (and up again with room to
spare). :class:`LinkMonitor` holds pictures while writes are queued behind the terminal
(back-pressure) and lowers the budget when such a backlog lasts: down by a factor at once,
up by steps while none is seen, as a network's congestion control does.

Times come from the caller (a monotonic clock), so everything here is testable without
sleeping.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..bandwidth_setting import KIB, describe_rate
from .bandwidth import Quality, ladder

MIN_FPS = 12.0  # below this the picture is reduced rather than the frame rate
UPGRADE_MARGIN = 1.4  # step up only when the better picture would still show 1.4 x MIN_FPS
STEP_DOWN_AFTER, STEP_UP_AFTER = 0.4, 2.0  # seconds between quality changes
MEASURED_FRAMES = 2  # frames measured at a quality before it is judged
BURST_SECONDS = 0.25  # the bucket holds at most this much of the rate

# Back-pressure: writes not finished yet for BACKLOG_SECONDS on end mean the link is
# behind; a terminal that keeps up takes even a whole picture within a few milliseconds.
BACKLOG_SECONDS = 0.1
# One decrease when a backlog sets in, another each DECREASE_EVERY while it lasts (a backlog
# takes a while to drain even once the rate is right); an increase each INCREASE_AFTER without.
DECREASE, INCREASE = 0.7, 1.25
DECREASE_EVERY, INCREASE_AFTER = 1.0, 0.5  # seconds
FLOOR_RATE = 8 * KIB


class LinkMonitor:
    """The rate the link is believed to carry, from the back-pressure seen at each tick."""

    def __init__(self, ceiling: float) -> None:
        self.ceiling = ceiling
        self.rate = ceiling
        self.congested = False
        self._last_decrease = float("-inf")
        self._clear_since: float | None = None
        self._backlog_since: float | None = None

    @property
    def limiting(self) -> bool:
        return self.rate < self.ceiling

    def observe(self, now: float, queued_writes: int) -> bool:
        """Note the backlog at ``now``; True while there is one (send nothing new until
        it drains). A backlog that lasts BACKLOG_SECONDS lowers the rate.

        >>> link = LinkMonitor(100_000)
        >>> link.observe(0.0, 3), link.rate, link.observe(0.2, 2), link.observe(0.5, 2), link.rate
        (True, 100000, True, True, 70000.0)
        >>> [link.observe(t, 0) for t in (0.6, 1.1)], round(link.rate)
        ([False, False], 87500)
        """
        backlog = queued_writes > 0
        if backlog:
            if self._backlog_since is None:
                self._backlog_since = now
        else:
            self._backlog_since = None
        was_congested = self.congested
        self.congested = self._backlog_since is not None and now - self._backlog_since >= BACKLOG_SECONDS
        if self.congested:
            self._clear_since = None
            if not was_congested or now - self._last_decrease >= DECREASE_EVERY:
                self.rate = max(FLOOR_RATE, self.rate * DECREASE)
                self._last_decrease = now
        else:
            if self._clear_since is None:
                self._clear_since = now
            elif now - self._clear_since >= INCREASE_AFTER and self.rate < self.ceiling:
                self.rate = min(self.ceiling, self.rate * INCREASE)
                self._clear_since = now
        return backlog


@dataclass
class BudgetState:
    """What the header says: the quality shown and, when reduced, why."""

    quality: Quality
    reduced: bool
    reason: str

    def header(self) -> str:
        """The header's words (short: they must fit beside the project at 80 columns),
        empty when the picture is not reduced.

        >>> BudgetState(Quality(8, 2), True, "budget 250 KiB/s").header()
        'picture reduced: budget 250 KiB/s'
        """
        return f"picture reduced: {self.reason}" if self.reduced else ""


class PictureBudget:
    """Paces pictures within ``rate`` bytes/s (0: no budget) and picks their quality."""

    def __init__(self, rate: float, colour_system: str = "truecolor") -> None:
        self.rate = rate
        self.steps = ladder(colour_system)
        self.colour_system = colour_system
        self.level = 0
        self.link = LinkMonitor(rate) if rate else None
        self._tokens = 0.0
        self._filled_at: float | None = None
        self._frame_bytes: dict[int, float] = {}  # bytes a changed frame costs, per ladder step
        self._measured = 0  # frames measured since the last change of quality
        self._settling = False  # the next frame repaints every cell (the quality changed)
        self._changed_at = float("-inf")
        self.sent_frames = 0
        self.held_frames = 0

    @property
    def quality(self) -> Quality:
        return self.steps[self.level] if self.rate else Quality()

    @property
    def effective_rate(self) -> float:
        """The budget, or less while the link is behind."""
        return min(self.rate, self.link.rate) if self.link else float("inf")

    def may_send(self, now: float, queued_writes: int = 0) -> bool:
        """Whether a new picture may go out at ``now`` (the bucket is not in debt and the
        terminal is not behind)."""
        if not self.rate:
            return True
        assert self.link is not None
        backlog = self.link.observe(now, queued_writes)
        self._refill(now)
        allowed = not backlog and self._tokens >= 0
        if not allowed:
            self.held_frames += 1
        return allowed

    def spent(self, now: float, nbytes: int) -> None:
        """A picture of ``nbytes`` went out at ``now``; adapt the quality to what it cost."""
        self.sent_frames += 1
        if not self.rate or nbytes <= 0:
            return
        self._refill(now)
        self._tokens -= nbytes
        if self._settling:
            self._settling = False
            return  # the first frame after a change repaints every cell: not what this step costs
        self._measured += 1
        previous = self._frame_bytes.get(self.level)
        self._frame_bytes[self.level] = nbytes if previous is None else 0.7 * previous + 0.3 * nbytes
        self._adapt(now)

    def full_picture(self, nbytes: int) -> None:
        """A still picture in full cost ``nbytes``: start playing at the first step
        predicted to show MIN_FPS, rather than learn it from frames that each take
        seconds of the budget (a 200x60 terminal's full picture is ~450 KiB)."""
        if not self.rate or nbytes <= 0:
            return
        self.level, self._frame_bytes = 0, {0: float(nbytes)}
        fitting = [j for j in range(len(self.steps)) if self.effective_rate / self._predicted(j) >= MIN_FPS]
        self.level = fitting[0] if fitting else len(self.steps) - 1
        self._frame_bytes = {}
        self._measured, self._changed_at, self._settling = 0, float("-inf"), self.level > 0

    def state(self) -> BudgetState:
        quality = self.quality
        if self.link is not None and self.link.limiting:
            reason = f"link ~{describe_rate(self.link.rate)}"
        else:
            reason = f"budget {describe_rate(self.rate)}"
        return BudgetState(quality, self.level > 0 or (self.link is not None and self.link.limiting), reason)

    def _refill(self, now: float) -> None:
        if self._filled_at is None:
            self._filled_at = now
        rate = self.effective_rate
        self._tokens = min(rate * BURST_SECONDS, self._tokens + rate * (now - self._filled_at))
        self._filled_at = now

    def _predicted(self, level: int) -> float:
        """Bytes a changed frame would cost at ``level``: as last measured there, else
        scaled from this step by the ladder's costs."""
        measured = self._frame_bytes.get(level)
        if measured is not None:
            return measured
        return self._frame_bytes[self.level] * self.steps[level].cost / self.steps[self.level].cost

    def _adapt(self, now: float) -> None:
        """Step down, at once to the first step predicted to show MIN_FPS, when this one
        cannot; step up one when the better one could with a margin."""
        rate, last = self.effective_rate, len(self.steps) - 1
        if rate / self._frame_bytes[self.level] < MIN_FPS and self.level < last:
            if now - self._changed_at >= STEP_DOWN_AFTER and self._measured >= MEASURED_FRAMES:
                fitting = [j for j in range(self.level + 1, last + 1) if rate / self._predicted(j) >= MIN_FPS]
                self._change(now, fitting[0] if fitting else last)
        elif self.level > 0 and now - self._changed_at >= STEP_UP_AFTER:
            if rate / self._predicted(self.level - 1) >= UPGRADE_MARGIN * MIN_FPS:
                self._change(now, self.level - 1)

    def _change(self, now: float, level: int) -> None:
        self.level = level
        self._changed_at, self._measured, self._settling = now, 0, True
        self._frame_bytes.pop(self.level, None)  # measured afresh: the footage has moved on
