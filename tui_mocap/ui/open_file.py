"""The file browser: a directory tree of motion files, a path input and recent files.

A file that does not load shows its located error in a notification and the dialog
stays open, so the motion already loaded is never lost.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import DirectoryTree, Input, Label, OptionList

from ..errors import MotionFileError
from ..motion_files import load, motion_extensions
from ..motion import Motion
from ..recent import load_recent


def load_error_message(path: Path, error: Exception) -> str:
    """What the notification says: a located error when the reader gave one.

    >>> load_error_message(Path("a.bvh"), PermissionError(13, "Permission denied"))
    'a.bvh: error: Permission denied'
    """
    if isinstance(error, MotionFileError):
        return str(error)
    reason = getattr(error, "strerror", None) or str(error) or type(error).__name__
    return f"{path}: error: {reason}"


class MotionDirectoryTree(DirectoryTree):
    """Only folders and files some reader opens; hidden entries stay hidden."""

    def filter_paths(self, paths: Iterable[Path]) -> Iterable[Path]:
        extensions = set(motion_extensions(standalone=True))
        return [p for p in paths if not p.name.startswith(".") and (p.is_dir() or p.suffix.lower() in extensions)]


class OpenFileScreen(ModalScreen[Motion | None]):
    """Dismisses with the loaded motion, or None when cancelled."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, directory: Path, recent: list[Path] | None = None) -> None:
        super().__init__()
        self.directory = directory
        self.recent = load_recent() if recent is None else recent

    def compose(self) -> ComposeResult:
        kinds = " ".join(motion_extensions(standalone=True))
        with Vertical(id="open-box", classes="dialog"):
            # The focus starts in the path, so the words say typing first; the tree is a Tab away.
            yield Label(f"Open a motion file ({kinds}): type a path, or Tab to pick one in the tree; "
                        "Enter opens, Esc cancels")
            # Typing goes after the folder shown (no select-all on focus), so a file name completes the path.
            yield Input(str(self.directory) + "/", placeholder="path to a motion file", id="open-path",
                        select_on_focus=False)
            yield MotionDirectoryTree(self.directory, id="open-tree")
            if self.recent:
                yield Label("Recent")
                yield OptionList(*[str(p) for p in self.recent], id="open-recent")

    def on_mount(self) -> None:
        path = self.query_one("#open-path", Input)
        path.focus()
        path.cursor_position = len(path.value)

    def open_path(self, path: Path) -> None:
        path = path.expanduser()
        try:
            motion = load(path)
        except Exception as error:  # any failure is the user's to see, never a traceback
            self.app.notify(load_error_message(path, error), title="Cannot open", severity="error", timeout=8)
            return
        motion.source = motion.source or path
        self.dismiss(motion)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        tree = self.query_one(MotionDirectoryTree)
        path = Path(event.value.strip()).expanduser()
        if not path.is_absolute():  # a name typed on its own is in the folder shown
            path = Path(tree.path) / path
        if path.is_dir():
            tree.path = path
            event.input.value = str(path.resolve()).rstrip("/") + "/"
            event.input.cursor_position = len(event.input.value)
            return
        self.open_path(path)

    def on_directory_tree_file_selected(self, event: DirectoryTree.FileSelected) -> None:
        event.stop()
        self.open_path(event.path)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        self.open_path(Path(str(event.option.prompt)))

    def action_cancel(self) -> None:
        self.dismiss(None)
