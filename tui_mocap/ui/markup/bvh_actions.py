"""Writing the BVH from the mark-up screen: ``w`` reconstructs in a thread, says so at once
and shows in the info line what it is doing; a project opened read-only asks for a file
outside it, in a dialog that refuses a path inside the project in place."""

from __future__ import annotations

from collections.abc import Callable

from textual import work
from textual.app import App

from ...errors import MotionFileError
from ...markup_editor.session import MarkupActionError, MarkupSession
from ...workflows import ProjectSnapshot
from .markup_workers import BvhProgress, BvhWritten, write_bvh_in_background
from .prompts import NamePrompt


class BvhActions:
    """For the mark-up screen: it provides the session, ``_attempt`` (run a session call,
    tell what went wrong), ``_info`` (the info line), ``redraw`` and the 3D check's
    ``_solved_for`` and ``_show_depth_check``."""

    session: MarkupSession
    app: App
    bvh_progress: str
    _solved_for: bytes | None
    _attempt: Callable[..., object]
    _info: Callable[[], None]
    _show_depth_check: Callable[[], None]
    redraw: Callable[..., None]
    notify: Callable[..., None]
    post_message: Callable[..., bool]

    def action_write_bvh(self) -> None:
        if self.bvh_progress:
            self.notify("the BVH is being written; w again when it is done", severity="warning")
            return
        if self.session.read_only:  # the project is another session's: the user names a file outside it
            self.app.push_screen(NamePrompt("The project is open read-only. Write the BVH to (outside the project):",
                                            str(self.session.default_bvh_path()), self._bvh_path_problem),
                                 lambda path: path is not None and self._write_bvh(path.strip() or None))
            return
        self._write_bvh(None)

    def _bvh_path_problem(self, path: str) -> str | None:
        """Why the BVH cannot go to ``path`` (inside a project opened read-only), said in the
        dialog, which stays open to name another."""
        try:
            self.session.bvh_target(path.strip() or None)
        except MarkupActionError as error:
            return error.message
        return None

    def _write_bvh(self, path: str | None) -> None:
        """Reconstructing takes seconds on a long clip: in a thread, with progress in the
        info line and a word at once, so a key never seems to do nothing."""
        following = self.session.camera_motion_needed()
        self.bvh_progress = "following the camera..." if following else "writing the BVH: reconstructing..."
        frames = self.session.frame_count
        self.notify(f"writing the BVH of {frames} frame{'s' if frames != 1 else ''}"
                    + (": following the camera through the source first" if following else "") + "...", timeout=3)
        self._info()
        self._write_in_background(self.session.snapshot(), path)

    @work(thread=True, exclusive=True, group="bvh")
    def _write_in_background(self, snapshot: ProjectSnapshot, path: str | None) -> None:
        write_bvh_in_background(self.session, snapshot, path, self.post_message)

    def on_bvh_progress(self, message: BvhProgress) -> None:
        self.bvh_progress = message.text
        self._info()

    def on_bvh_written(self, message: BvhWritten) -> None:
        result = message.result
        self.bvh_progress = ""
        self._info()
        self._solved_for = None  # the camera motion may be cached now: the root's path can be steadied
        self._show_depth_check()
        if isinstance(result, MarkupActionError):
            self.notify(result.message, severity="warning")
        elif isinstance(result, MotionFileError):
            self.notify(str(result), severity="error")
        else:
            self._wrote(self._attempt(lambda: self.session.bvh_written(result), redraw=False))

    def _wrote(self, written: object) -> None:
        if written is None:
            return
        path, warnings = written
        self.notify(f"wrote {path}" + (f"\n{len(warnings)} warnings: " + "; ".join(warnings) if warnings else ""),
                    timeout=6)
        self.redraw()  # the doubtful depths are flagged on the timeline now
