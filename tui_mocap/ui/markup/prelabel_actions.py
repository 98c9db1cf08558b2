"""Learning on the mark-up screen: `L` learns from the points the user placed and
pre-labels the other frames in a background worker (progress on the info line; `L` again
stops it), the result lands as suggestions in one undo step, and `N` steps through the
frames the model was least sure of. `ctrl+l` does what `L` does with the patch learner,
whichever learner `L` would use (seconds instead of the network's minutes)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from textual import work
from textual.message import Message

from ...learning.model import LearningError
from ...learning.project_prelabel import PrelabelCancelled, PrelabelPlan, PrelabelResult
from ...markup_editor.session import MarkupActionError, MarkupSession
from ...playback import Playback, frame_label

LABEL_NEXT = 10  # frames offered by N after a run, least sure first
PROGRESS_EVERY = 0.25  # s between progress messages from the worker


class LearningProgress(Message):
    def __init__(self, fraction: float, what: str) -> None:
        super().__init__()
        self.fraction = fraction
        self.what = what


class LearningFinished(Message):
    """The learner's predictions to store, or why there are none (an error, or stopped)."""

    def __init__(self, result: PrelabelResult | LearningError | MarkupActionError | PrelabelCancelled) -> None:
        super().__init__()
        self.result = result


def learning_status(fraction: float | None, what: str) -> str:
    """The info line's note while the learner runs.

    >>> learning_status(0.42, "pre-labelling"), learning_status(None, "")
    ('  pre-labelling 42% (L stops)', '')
    """
    return "" if fraction is None else f"  {what} {fraction:.0%} (L stops)"


def run_learning(session: MarkupSession, plan: PrelabelPlan, stop: threading.Event,
                 post: Callable[[Message], bool], method: str = "auto") -> None:
    """The worker's body: learn and predict with ``method``'s learner, posting progress;
    ``stop`` set stops it at the next step. It only reads the session."""
    last = [0.0]

    def progress(fraction: float, what: str) -> None:
        if stop.is_set():
            raise PrelabelCancelled()
        now = time.monotonic()
        if now - last[0] >= PROGRESS_EVERY:
            last[0] = now
            post(LearningProgress(fraction, what))

    try:
        result: PrelabelResult | LearningError | PrelabelCancelled = session.compute_prelabel(plan, progress, method)
    except (LearningError, PrelabelCancelled) as outcome:
        result = outcome
    except Exception as error:  # noqa: BLE001 - a failed run must not end the session the user is marking up
        result = LearningError(f"the learner failed ({type(error).__name__}: {error}); nothing changed")
    post(LearningFinished(result))


class PrelabelActions:
    """For the mark-up screen: it provides the session, ``_attempt``, ``_info``, ``_go_to``
    (select a frame and redraw), its ``playback``, ``notify`` and ``post_message``."""

    session: MarkupSession
    _attempt: Callable[..., object]
    _info: Callable[[], None]
    _go_to: Callable[[int], None]
    playback: Playback
    notify: Callable[..., None]
    post_message: Callable[[Message], bool]
    learning_fraction: float | None = None
    learning_what: str = ""
    _stop_learning: threading.Event | None = None
    _label_next: list[int] = []

    def learning_note(self) -> str:
        return learning_status(self.learning_fraction, self.learning_what)

    def action_learn(self, method: str = "auto") -> None:
        """Learn and pre-label with ``method``'s learner (auto: as the environment says,
        else the network when PyTorch imports); while a run goes on, stop it."""
        if self._stop_learning is not None:
            self._stop_learning.set()
            self.notify("stopping the learner", timeout=2)
            return
        try:
            plan = self.session.plan_prelabel()
        except (LearningError, MarkupActionError) as error:
            self.notify(str(error), severity="warning")
            return
        self._stop_learning = threading.Event()
        self.learning_fraction, self.learning_what = 0.0, "learning"
        self._info()
        self._learn_in_background(plan, self._stop_learning, method)

    @work(thread=True, exclusive=True, group="learning")
    def _learn_in_background(self, plan: PrelabelPlan, stop: threading.Event, method: str) -> None:
        run_learning(self.session, plan, stop, self.post_message, method)

    def on_learning_progress(self, message: LearningProgress) -> None:
        if self._stop_learning is not None:
            self.learning_fraction, self.learning_what = message.fraction, message.what
            self._info()

    def on_learning_finished(self, message: LearningFinished) -> None:
        self._stop_learning = None
        self.learning_fraction = None
        result = message.result
        if isinstance(result, PrelabelCancelled):
            self.notify("learning stopped: nothing changed", timeout=3)
            self._info()
            return
        if isinstance(result, (LearningError, MarkupActionError)):
            self.notify(str(result), severity="warning")
            self._info()
            return
        told = self._attempt(lambda: self.session.apply_prelabel(result))
        if isinstance(told, str):
            self._label_next = self.session.frames_to_label(result, LABEL_NEXT)
            shown = ", ".join(frame_label(row, self.session.frame_count) for row in self._label_next[:5])
            self.notify(f"{told}; least sure (N goes there): {shown}" if shown else told, timeout=8)

    def action_next_to_label(self) -> None:
        if not self._label_next:
            self.notify("no frames to label next yet: L learns from your points and ranks the others", severity="warning")
            return
        row = self._label_next.pop(0)
        self._label_next.append(row)
        self.playback.seek(row)
        self._go_to(row)
        self.notify(f"least sure: {self.session.frame_label()} (place or move its joints, then L again)", timeout=3)
