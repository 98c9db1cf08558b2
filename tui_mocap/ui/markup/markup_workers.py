"""What the mark-up screen runs off the event loop, and the messages the workers post back:
tracking, writing the BVH (following the camera through the source first when it must),
the 3D check's solves (a window around the edit, then the whole clip). A worker never touches
the screen; the screen handles the message on its loop."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from textual.message import Message

from ...errors import MotionFileError
from ...markup_editor.depth_check import WHOLE_CLIP, ClipCheck, ClipDepth
from ...markup_editor.session import MarkupActionError, MarkupSession
from ...markup_editor.tracking_plan import TrackingResult
from ...progress import progress_line
from ...workflows import ProjectReconstruction, ProjectSnapshot

Post = Callable[[Message], bool]
Written = tuple[Path, ProjectReconstruction]  # the file and what was reconstructed, for the session to take in


class TrackingFinished(Message):
    """The tracker is done: its result to store, or why it could not run."""

    def __init__(self, result: TrackingResult | MarkupActionError) -> None:
        super().__init__()
        self.result = result


class BvhProgress(Message):
    """Progress of writing the BVH: following the camera through the source, reconstructing."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text


class BvhWritten(Message):
    """The BVH written in the background (its file and warnings), or why it was not."""

    def __init__(self, result: Written | MarkupActionError | MotionFileError) -> None:
        super().__init__()
        self.result = result


class CheckSolved(Message):
    """An answer of the 3D check (None: it failed) and how the root's path was drawn;
    ``generation`` counts the edits it was solved after (an older one is of marks gone)."""

    def __init__(self, clip: ClipDepth | None, subtitle: str = "", note: str = "", generation: int = 0,
                 span: str = WHOLE_CLIP) -> None:
        super().__init__()
        self.clip = clip
        self.subtitle = subtitle
        self.note = note
        self.generation = generation
        self.span = span


class ClipSolved(CheckSolved):
    """The 3D check's whole-clip solve."""


class WindowSolved(CheckSolved):
    """The frames around an edit solved (``span`` says which) and spliced into the last
    solve; None when they could not be (the last solve stays)."""


class ClipUnsolved(Message):
    """The 3D check could not solve the clip; the text says why."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text


def solve_for_the_check(solve: Callable[[], ClipCheck], generation: int, post: Post, cancelled: Callable[[], bool],
                        message: type[CheckSolved] = ClipSolved) -> None:
    """Run one of the 3D check's solves (:func:`~tui_mocap.markup_editor.depth_check.solve_window`
    or ``solve_clip`` on a snapshot) and post its answer as ``message``, unless it was
    cancelled meanwhile (the next edit came): then nothing is posted. Whatever the solver
    raises is told (a failed check must not end the session the user is marking up)."""
    try:
        check = solve()
    except Exception as error:  # noqa: BLE001 - see above
        if not cancelled():
            post(ClipUnsolved(f"3D check: could not solve the clip ({type(error).__name__}: {error})"))
        check = ClipCheck(None, "", "")
    if not cancelled():
        post(message(check.clip, check.subtitle, check.note, generation, check.span))


def track(session: MarkupSession, post: Post) -> None:
    """Plan and run the tracker (it only reads the session); the result is posted."""
    try:
        plan = session.plan_tracking()
        result: TrackingResult | MarkupActionError = session.compute_tracking(plan)
    except MarkupActionError as error:
        result = error
    post(TrackingFinished(result))


def write_bvh_in_background(session: MarkupSession, snapshot: ProjectSnapshot, path: str | None, post: Post) -> None:
    """Write the BVH of ``snapshot`` (it reads only the snapshot), following the camera
    through the source first when the setting asks for it, with progress; the screen hands
    the result to the session."""
    last = [-1]

    def report(done: int, total: int, _: str) -> None:
        if done == total or done - last[0] >= 10:
            last[0] = done
            post(BvhProgress(progress_line(done, total, "frames: following the camera", width=12)))
            if done == total:
                post(BvhProgress("writing the BVH: reconstructing..."))

    try:
        result: Written | MarkupActionError | MotionFileError = session.compute_bvh(snapshot, path, progress=report)
    except (MarkupActionError, MotionFileError) as error:
        result = error
    post(BvhWritten(result))
