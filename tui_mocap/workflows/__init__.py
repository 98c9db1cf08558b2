"""What the user asks for, end to end: the one place that joins the project, the
reconstruction and the stabilisation. The command line and the mark-up editor call these
and add only their own wording."""

from .marked_clip import reconstruct_markup
from .project_bvh import (CAMERA_STAGE, RECONSTRUCTION_STAGE, SETTINGS_STAGE, ProjectReconstruction, ProjectSnapshot,
                          ProjectWorkflowError, bvh_bytes, camera_motion_needed, effective_settings, open_project,
                          reconstruct_project, take_snapshot, write_bvh_and_report)

__all__ = ["CAMERA_STAGE", "RECONSTRUCTION_STAGE", "SETTINGS_STAGE", "ProjectReconstruction", "ProjectSnapshot",
           "ProjectWorkflowError", "bvh_bytes", "camera_motion_needed", "effective_settings", "open_project",
           "reconstruct_markup", "reconstruct_project", "take_snapshot", "write_bvh_and_report"]
