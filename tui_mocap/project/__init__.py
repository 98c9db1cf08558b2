"""The project folder ``NAME.mocap/``: one model, loader, validator and writer for what
capture grabs, the mark-up places and the reconstruction reads (docs/project-format.md)."""

from .cache import read_cached, write_cached
from .errors import ProjectError, ProjectLockedError, ProjectReadOnlyError
from .history_store import HISTORY_FILE, encode_history, read_history
from .load import default_project_folder, is_project_folder, load_project, open_or_create, read_document, source_changes
from .lock import LOCK_FILE, LockHolder, ProjectLock, read_holder
from .markup_store import MARKUP_FILE, StoredMarkup
from .model import (CACHE_FOLDER, FORMAT_NAME, FORMAT_VERSION, FRAMES_FOLDER, PROJECT_FILE, REMOVED_FOLDER, EditorState,
                    GrabbedFrame, Project, frame_filename, new_project, write_frame_image)
from .reading import (ProjectMarkup, first_frame_size, frame_reader, grabbed_frame_time, project_frame_time,
                      read_project_markup)
from ..reconstruction.settings import ReconstructionSettings
from ..stabilize.settings import StabilizeSettings

__all__ = [
    "CACHE_FOLDER", "EditorState", "FORMAT_NAME", "FORMAT_VERSION", "FRAMES_FOLDER", "GrabbedFrame", "HISTORY_FILE",
    "LOCK_FILE", "LockHolder", "MARKUP_FILE", "PROJECT_FILE", "Project", "ProjectError", "ProjectLock",
    "ProjectLockedError", "ProjectMarkup", "ProjectReadOnlyError", "REMOVED_FOLDER", "ReconstructionSettings",
    "StabilizeSettings", "StoredMarkup", "default_project_folder", "encode_history", "first_frame_size", "frame_filename",
    "frame_reader",
    "grabbed_frame_time", "is_project_folder", "load_project", "new_project", "open_or_create", "project_frame_time",
    "read_cached", "read_document", "read_history", "read_holder", "read_project_markup", "source_changes",
    "write_cached", "write_frame_image",
]
