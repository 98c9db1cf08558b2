"""What the user asks for, end to end: the one place that joins the project, the
reconstruction and the stabilisation. The command line and the mark-up editor call these
and add only their own wording."""

from ..reconstruction.resample import Resampled
from ..stabilize.project_link import Stabilized
from .labels import reconstruct_labels
from .marked_clip import reconstruct_markup
from .project_bvh import (CAMERA_STAGE, RECONSTRUCTION_STAGE, SETTINGS_STAGE, ProjectReconstruction, ProjectSnapshot,
                          ProjectWorkflowError, bvh_bytes, camera_motion_needed, effective_settings, open_project,
                          reconstruct_project, take_snapshot, write_bvh_and_report)

# Resampled and Stabilized: what an outcome holds (the motion at the source's rate, the
# points with the camera's motion taken out), for callers above the workflows.
__all__ = ["CAMERA_STAGE", "RECONSTRUCTION_STAGE", "SETTINGS_STAGE", "ProjectReconstruction", "ProjectSnapshot",
           "ProjectWorkflowError", "Resampled", "Stabilized", "bvh_bytes", "camera_motion_needed", "effective_settings", "open_project",
           "reconstruct_labels", "reconstruct_markup", "reconstruct_project", "take_snapshot", "write_bvh_and_report"]
