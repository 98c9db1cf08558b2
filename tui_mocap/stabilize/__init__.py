"""The hand-held camera's own motion, read from the background and taken out of the 2D points.

:mod:`.camera_motion` estimates per-frame transforms into the first frame's image,
:mod:`.subject_mask` keeps the subject out of the background's features, :mod:`.apply`
maps points, :mod:`.table` writes the motion as CSV, and :mod:`.project_link` is the one
adapter to the project folder (setting and cache).
"""

from .apply import camera_rotations, stabilize_points, transforms_for_frames
from .camera_motion import (CUT, MODELS, REFERENCE, STATUS_NAMES, TRACKED, WEAK, CameraMotion, CameraMotionError,
                            FeaturelessBackgroundError, MovingBackgroundError, TrackingSettings, apply_homography,
                            estimate_camera_motion, intrinsics, rotation_homography)
from .subject_mask import SubjectMask, subject_mask_from_points, subject_size

__all__ = ["CUT", "MODELS", "REFERENCE", "STATUS_NAMES", "TRACKED", "WEAK", "CameraMotion", "CameraMotionError",
           "FeaturelessBackgroundError", "MovingBackgroundError", "SubjectMask", "TrackingSettings", "apply_homography",
           "camera_rotations", "estimate_camera_motion", "intrinsics", "rotation_homography", "stabilize_points",
           "subject_mask_from_points", "subject_size", "transforms_for_frames"]
