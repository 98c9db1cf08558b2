"""What a reconstruction is asked to do (:class:`ReconstructionOptions`) and what it gives
back (:class:`Reconstruction`); the stages that get from one to the other are in
:mod:`.pipeline`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..motion import Motion
from .camera_model import CameraModel
from .priors import BodyModel

NEAR_PLANE_FRACTION = 0.2  # |dZ| below 20% of the bone (within ~12 degrees of the image plane)


class ReconstructionError(ValueError):
    """The points cannot be reconstructed (e.g. no frame has every joint)."""


@dataclass(frozen=True)
class ReconstructionOptions:
    scale: float | None = None  # pixels per unit of relative length; None: estimate
    side_on_frame: int | None = None  # a frame where every bone lies in the image plane
    smoothing: int = 0  # moving-average window over frames for the 2D points (odd; 0: off)
    signs: np.ndarray | None = None  # (frames, joints) int8: +1 towards camera, -1 away, 0 not set
    typed_depth: np.ndarray | None = None  # (frames, joints): depth from the parent in length units; NaN: not set
    frame_time: float = 1 / 30
    near_plane_fraction: float = NEAR_PLANE_FRACTION
    depth: str = "kept"  # "kept": the user's signs carried forward; "auto": solved over the clip (solved_signs)
    refine: bool = False  # whole-clip least squares after the signs (refine)
    camera: CameraModel = CameraModel()
    elevation_degrees: float | None = None  # camera above the subject; None: estimated ("auto" only)
    # A window of a clip already solved whole: its signs there, the one start of the sign
    # solve ("auto"), instead of every bone towards and every bone away from the camera.
    start_signs: np.ndarray | None = None
    # The signs chosen again after the first fit, where that pays (pipeline.second_pass_pays);
    # a window keeps the whole clip's scale, the pass's reason, and leaves it out.
    second_pass: bool = True
    # (joints,) relative lengths of an earlier whole-clip solve (NaN for the root), in place
    # of those a window's few frames would give: its signs are then weighed as the clip's.
    lengths: np.ndarray | None = None


@dataclass
class Reconstruction:
    motion: Motion
    positions: np.ndarray  # (frames, joints, 3) in definition order
    points: np.ndarray  # (frames, joints, 2) the image points used (filled, smoothed)
    scale: float
    scale_method: str
    lengths: np.ndarray  # (joints,) relative bone lengths used (NaN for the root)
    rest_frame: int
    signs: np.ndarray  # (frames, joints) int8 sign used per bone (0 for the root)
    clamped: np.ndarray  # (frames, joints) radicand was negative: bone drawn longer than its length
    filled: np.ndarray  # (frames, joints) absent point filled by interpolation
    near_plane: np.ndarray  # (frames, joints) bone passes near the image plane here
    origin: np.ndarray  # (2,) image point of X = 0, Y = 0
    point_names: list[str]  # each joint's name among the BVH's points (End Sites: ``parent_End``)
    warnings: list[str] = field(default_factory=list)
    sign_margin: np.ndarray | None = None  # (frames, joints) "auto": how much the other sign would cost
    elevation_degrees: float | None = None
    elevation_method: str = "not used"
    camera: CameraModel = CameraModel()
    distance: float | None = None  # pinhole: the subject's mean distance in relative length units
    refined: bool = False
    length_source: tuple[str, ...] = ()  # per joint: "measured", "marks" or "template" (lengths.py); "" for the root
    length_confidence: np.ndarray | None = None  # (joints,) 0-1: how sure each length is; NaN for the root
    body_model: BodyModel | None = None  # "auto": what the depth priors knew of the body (its pairs, hinges)

    @property
    def doubtful(self) -> np.ndarray:
        """(frames, joints) bones whose depth the user should check: a sign the solve is
        unsure of where it matters, or a length the marks disagree with. The warnings, the
        report's "sure" share and the 3D check's magenta all count these."""
        return self.clamped | self.near_plane

    @property
    def review(self) -> np.ndarray:
        """(frames, joints) what the user should look at."""
        return self.clamped | self.near_plane | self.filled
