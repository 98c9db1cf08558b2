"""Finding the animal before its parts: the labelled frames' whole bodies, turned to each of
36 headings (and mirrored) and averaged, are matched over the frame at a coarse scale; the
strongest matches, with their headings, are where the parts are then looked for."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .body_frame import body_affine, warp
from .exemplars import odd, scaled, to_scaled
from .features import grey
from .peaks import peak_candidates

LOCATE_POSE_PX = 24.0  # the coarse pass sees the pose about this big: the body, not its parts
LOCATE_HEADINGS = 36  # every 10 degrees
HYPOTHESES = 3  # places handed to the fine pass, each with its best heading and the opposite one
KEPT_SCORE = 0.8  # of the best place's correlation: weaker places are not worth the fine pass


@dataclass
class BodyTemplates:
    templates: np.ndarray  # (headings, side, side) float32: the mean body turned to each heading
    scale: float  # the coarse scale over the frame's

    @property
    def headings(self) -> np.ndarray:
        return np.arange(len(self.templates)) * 2 * np.pi / len(self.templates)


def body_mask(side: int, heading: float, reach: np.ndarray) -> np.ndarray:
    """(side, side) bool: the ellipse about the square's centre, ``reach`` (x along the body,
    y across it, in its pixels) on each side, turned to ``heading``: where the body is, so that
    what lay around the labelled bodies (a wall they kept to) does not count.

    >>> body_mask(5, 0.0, np.array([2.0, 1.0])).sum(axis=1).tolist()
    [0, 1, 5, 1, 0]
    """
    half = side // 2
    v, u = np.mgrid[-half:half + 1, -half:half + 1].astype(float)
    c, s = np.cos(heading), np.sin(heading)
    along, across = c * u + s * v, -s * u + c * v
    return (along / reach[0]) ** 2 + (across / reach[1]) ** 2 <= 1.0


def build_body_templates(images: list[np.ndarray], centres: np.ndarray, angles: np.ndarray, reach: np.ndarray,
                         size: float) -> BodyTemplates:
    """The mean of the labelled bodies (and of their mirror images) about each body's centre,
    turned to every heading, inside the ellipse ``reach`` px along and across the body (outside
    it the template is flat, so it adds nothing to the correlation)."""
    scale = min(1.0, LOCATE_POSE_PX / size)
    reach = np.maximum(np.asarray(reach, float) * scale, 1.0)
    side = odd(2 * reach.max())
    origin = np.array([side // 2, side // 2], float)
    headings = np.arange(LOCATE_HEADINGS) * 2 * np.pi / LOCATE_HEADINGS
    sums = np.zeros((LOCATE_HEADINGS, side, side), np.float64)
    for image, centre, angle in zip(images, centres, angles):
        coarse = scaled(grey(image), scale)
        for mirrored in (False, True):
            for h, heading in enumerate(headings):
                matrix = body_affine(to_scaled(centre, scale), float(angle), 1.0, origin, mirrored, float(heading))
                sums[h] += warp(coarse, matrix, (side, side))
    templates = sums / max(1, 2 * len(images))
    for template, heading in zip(templates, headings):
        inside = body_mask(side, float(heading), reach)
        template[~inside] = template[inside].mean()
    return BodyTemplates(templates.astype(np.float32), scale)


def body_scores(body: BodyTemplates, image: np.ndarray) -> np.ndarray:
    """(headings, height, width) correlation of each heading's body centred on each pixel of
    the coarse frame (its edge repeated outwards, so a body half out of the picture is found)."""
    coarse = scaled(grey(image), body.scale)
    half = body.templates.shape[1] // 2
    padded = cv2.copyMakeBorder(coarse, half, half, half, half, cv2.BORDER_REPLICATE)
    scores = np.stack([cv2.matchTemplate(padded, template, cv2.TM_CCOEFF_NORMED) for template in body.templates])
    return np.nan_to_num(scores, nan=-1.0)


def body_hypotheses(body: BodyTemplates, image: np.ndarray, count: int = HYPOTHESES) -> np.ndarray:
    """``(2 * count, 4)`` places the body may be: x, y (frame pixels), heading, score; the
    ``count`` best places apart by a third of the body's side, each with its best heading and
    the best one at least 90 degrees from it (a body read back to front); places whose score
    is under :data:`KEPT_SCORE` of the best one's are left out."""
    scores = body_scores(body, image)
    best = scores.max(axis=0)
    spacing = max(1, body.templates.shape[1] // 3)
    places, values = peak_candidates(best, count, spacing)
    kept = values >= KEPT_SCORE * values[0]
    kept[0] = True  # the best place, even on a frame where nothing correlates
    places = places[kept]
    headings = body.headings
    found = []
    for x, y in places:
        column = scores[:, y, x]
        first = int(np.argmax(column))
        apart = np.abs(np.angle(np.exp(1j * (headings - headings[first])))) >= np.pi / 2
        second = int(np.flatnonzero(apart)[np.argmax(column[apart])])
        centre = (np.array([x, y], float) + 0.5) / body.scale - 0.5
        found += [(*centre, headings[k], column[k]) for k in (first, second)]
    return np.array(found)
