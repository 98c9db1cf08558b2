"""What the camera's motion is estimated with: the model and the tracking's constants."""

from __future__ import annotations

from dataclasses import dataclass

MODELS = ("similarity", "homography", "rotation")
# Part of the camera-motion cache's key: raise it whenever the estimate a clip gets changes,
# so a project's cached motion from an older estimator is computed again, not reused.
ESTIMATOR_VERSION = 2
WORKING_WIDTH = 640  # wider frames are tracked at this width: as exact for a camera's motion, and faster


@dataclass(frozen=True)
class TrackingSettings:
    model: str = "similarity"
    max_corners: int = 200
    corner_quality: float = 0.01  # of the strongest corner's response: the threshold follows the clip's contrast
    min_corner_distance: int = 8
    # A corner must be this many times stronger (OpenCV's minimum eigenvalue, blockSize 3,
    # 8-bit grey) than the strongest that the picture's own sensor noise gives on a blank
    # wall: noise corners track nowhere. The floor follows the noise measured in each picture.
    noise_corner_margin: float = 2.0
    min_corner_strength: float = 1e-5  # the floor of a picture with no noise at all (rendered)
    min_corners: int = 12
    window: int = 21
    levels: int = 3
    ransac_threshold: float = 1.0  # pixels at the working resolution
    min_inliers: int = 10
    min_inlier_fraction: float = 0.25
    refresh_fraction: float = 0.5  # re-anchor when fewer of the anchor's corners survive than this
    max_cut_fraction: float = 0.1  # more failed steps than this (and more than 3): a moving background
    # Each frame's transform is the previous one moved by the neighbour step, pulled this far
    # towards the fit to the anchor: the step's low jitter, the anchor's freedom from drift
    # (a time constant of 1 / reference_pull frames).
    reference_pull: float = 0.1
    fov_degrees: float | None = None  # horizontal field of view, for the rotation model
    working_width: int = WORKING_WIDTH

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {', '.join(MODELS)}, not {self.model!r}")
        if self.model == "rotation" and not (self.fov_degrees and 0 < self.fov_degrees < 180):
            raise ValueError("the rotation model needs the lens's horizontal field of view (0-180 degrees)")
        if not 0.0 < self.reference_pull <= 1.0:
            raise ValueError("reference_pull must be in (0, 1]")
