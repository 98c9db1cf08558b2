"""Frames as the learner reads them."""

from __future__ import annotations

import cv2
import numpy as np


def grey(image: np.ndarray) -> np.ndarray:
    """A frame as float32 grey, whatever its channels.

    >>> grey(np.zeros((2, 3, 3), np.uint8)).shape
    (2, 3)
    """
    if image.ndim == 3:
        image = cv2.cvtColor(image[..., :3], cv2.COLOR_BGR2GRAY)
    return image.astype(np.float32)
