"""The scaled-orthographic scale ``s`` (pixels per unit of relative bone length).

Taylor's bound ``s >= max(d / l)`` taken literally follows the noise on short bones (on
the procedural horse at 1 px noise it came out 14% high), so the estimate takes, for each
long bone, a high percentile of ``d / l`` over the clip, and the median over those bones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LONG_BONE_QUANTILE = 0.5  # bones at least as long as the median known bone count as long
RATIO_PERCENTILE = 90.0  # of d / l over the clip: high enough to catch in-plane frames


@dataclass(frozen=True)
class ScaleEstimate:
    scale: float  # pixels per unit of relative length
    lengths: np.ndarray  # (joints,) relative lengths used: given ones, estimated elsewhere; NaN for the root
    method: str  # "user", "side-on frame", "long bones" or "projected lengths"


def estimate_scale(bone_pixels: np.ndarray, lengths: np.ndarray, *, scale: float | None = None,
                   side_on_frame: int | None = None) -> ScaleEstimate:
    """Scale and relative lengths from projected bone lengths ``(frames, joints)`` (NaN for
    the root) and given relative lengths ``(joints,)`` (NaN where unknown).

    With no length given, lengths are the bones' longest projections (a high percentile)
    and the scale is 1.

    >>> d = np.array([[np.nan, 20.0, 10.0], [np.nan, 16.0, 10.0]])
    >>> est = estimate_scale(d, np.array([np.nan, 2.0, 1.0]), scale=10.0)
    >>> est.scale, est.lengths.tolist()
    (10.0, [nan, 2.0, 1.0])
    >>> estimate_scale(d, np.array([np.nan, 2.0, 1.0]), side_on_frame=1).scale
    8.0
    """
    lengths = np.asarray(lengths, dtype=np.float64).copy()
    bones = np.isfinite(bone_pixels).any(axis=0)
    known = bones & np.isfinite(lengths)
    if scale is not None:
        method = "user"
    elif side_on_frame is not None and known.any():
        # Bones across the body (hips, shoulders) are short and never in the plane.
        long_bones = known & (lengths >= np.quantile(lengths[known], LONG_BONE_QUANTILE))
        scale = float(np.nanmedian(bone_pixels[side_on_frame, long_bones] / lengths[long_bones]))
        method = "side-on frame"
    elif known.any():
        long_bones = known & (lengths >= np.quantile(lengths[known], LONG_BONE_QUANTILE))
        ratios = bone_pixels[:, long_bones] / lengths[long_bones]
        per_bone = np.nanpercentile(ratios, RATIO_PERCENTILE, axis=0)
        scale = float(np.median(per_bone))
        method = "long bones"
    else:
        scale = 1.0
        method = "side-on frame" if side_on_frame is not None else "projected lengths"
    unknown = bones & ~known
    if unknown.any():
        if side_on_frame is not None:
            lengths[unknown] = bone_pixels[side_on_frame, unknown] / scale
        else:
            lengths[unknown] = np.nanpercentile(bone_pixels[:, unknown], RATIO_PERCENTILE, axis=0) / scale
    lengths[~bones] = np.nan
    return ScaleEstimate(float(scale), lengths, method)
