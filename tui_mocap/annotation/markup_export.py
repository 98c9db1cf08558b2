"""Mark-up to other tools' formats."""

from __future__ import annotations

import numpy as np

from ..formats.dlc_csv import format_dlc_csv
from .markup import Markup, PointSource, Visibility

OCCLUDED_LIKELIHOOD = 0.5  # below DeepLabCut's usual 0.9 threshold: a guess, not a sighting


def markup_likelihood(markup: Markup) -> np.ndarray:
    """(frames, joints) likelihood to export: 1 for the user's points, the tracker's
    confidence for tracked ones (suggestions too: a consumer's threshold leaves them out
    as the reconstruction does), at most 0.5 for occluded (guessed) ones."""
    tracked = np.isin(markup.source, (PointSource.TRACKED, PointSource.SUGGESTED))
    likelihood = np.where(tracked, markup.confidence, 1.0).astype(np.float64)
    occluded = markup.visibility == Visibility.OCCLUDED
    return np.where(occluded, np.minimum(likelihood, OCCLUDED_LIKELIHOOD), likelihood)


def markup_to_dlc_csv(markup: Markup, frame_names: list[str], scorer: str = "tui-mocap") -> str:
    points = markup.present_points
    return format_dlc_csv(markup.skeleton.names, points, markup_likelihood(markup), frame_names, scorer)
