"""Finding the animal before its parts: the labelled frames' whole bodies, turned to each of
36 headings and averaged (and apart from them, their mirror images), are matched over the frame at a coarse scale; the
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
OWN_BODIES = 8  # labelled bodies kept as templates of their own where their mean does not find them
LOST_RATIO = 0.25  # of the pose's size: a body found farther than this from its labels is lost
KEPT_SCORE = 0.8  # of the best place's correlation: weaker places are not worth the fine pass


@dataclass
class BodyTemplates:
    templates: np.ndarray  # (headings, side, side) float32: the mean body turned to each heading
    scale: float  # the coarse scale over the frame's

    @property
    def headings(self) -> np.ndarray:
        """Each template's heading: the body as labelled at every heading, then (where kept
        apart) the body seen from its other side at every heading."""
        turns = np.arange(LOCATE_HEADINGS) * 2 * np.pi / LOCATE_HEADINGS
        return np.tile(turns, max(1, len(self.templates) // LOCATE_HEADINGS))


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
                         size: float, own_bodies: int = 0) -> BodyTemplates:
    """The mean of the labelled bodies about each body's centre (and apart, of their mirror
    images), turned to every heading, inside the ellipse ``reach`` px along and across the body
    (outside it the template is flat, so it adds nothing to the correlation); and beside it up
    to ``own_bodies`` of the labelled bodies each on its own."""
    scale = min(1.0, LOCATE_POSE_PX / size)
    reach = np.maximum(np.asarray(reach, float) * scale, 1.0)
    side = odd(2 * reach.max())
    origin = np.array([side // 2, side // 2], float)
    headings = np.arange(LOCATE_HEADINGS) * 2 * np.pi / LOCATE_HEADINGS
    # The body and its mirror image are kept apart: a body seen from the side is not its own
    # mirror image (its legs would be on both sides of its heading), and averaged together
    # neither looks like the body any more.
    own = np.unique(np.linspace(0, len(images) - 1, min(len(images), own_bodies)).round().astype(int)) \
        if own_bodies else np.zeros(0, int)
    sums = np.zeros((1 + len(own), 2, LOCATE_HEADINGS, side, side), np.float64)
    for number, (image, centre, angle) in enumerate(zip(images, centres, angles)):
        coarse = scaled(grey(image), scale)
        slots = [0] + [1 + int(k) for k in np.flatnonzero(own == number)]
        for mirrored in (False, True):
            for h, heading in enumerate(headings):
                matrix = body_affine(to_scaled(centre, scale), float(angle), 1.0, origin, mirrored, float(heading))
                warped = warp(coarse, matrix, (side, side))
                for slot in slots:
                    sums[slot, int(mirrored), h] += warped
    sums[0] /= max(1, len(images))
    templates = sums.reshape(-1, side, side)
    for template, heading in zip(templates, np.tile(headings, 2 * (1 + len(own)))):
        inside = body_mask(side, float(heading), reach)
        template[~inside] = template[inside].mean()
    return BodyTemplates(templates.astype(np.float32), scale)


def located_templates(images: list[np.ndarray], centres: np.ndarray, angles: np.ndarray, reach: np.ndarray,
                      size: float) -> BodyTemplates:
    """The mean body's templates when they find every labelled body where its labels are;
    else (a camera going round the animal shows it differently from frame to frame) with a few
    labelled bodies of their own beside them."""
    with_own = build_body_templates(images, centres, angles, reach, size, OWN_BODIES)
    # The mean body's templates come first (and its mirror image's): 2 per heading.
    body = BodyTemplates(with_own.templates[:2 * LOCATE_HEADINGS], with_own.scale)
    found = np.array([body_hypotheses(body, image)[0, :2] for image in images])
    if (np.linalg.norm(found - centres, axis=1) <= LOST_RATIO * size).all():
        return body
    return with_own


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
