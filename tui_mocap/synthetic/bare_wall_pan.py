"""A dim, noisy pan over a wall whose fine texture stops for a stretch: the footage on which
a stabiliser that follows corners only has nothing to follow for a while, with the camera's
true path known.

Grey contrast is ~7 levels with sensor noise of 1.5; the pan moves 5 px a frame (with a
small wobble); for the middle frames only soft shading is left, no corner above the noise,
then texture comes back.
"""

from __future__ import annotations

import cv2
import numpy as np


def bare_wall_pan(count: int = 80, size: tuple[int, int] = (320, 180), seed: int = 4) -> tuple[list[np.ndarray], np.ndarray]:
    """``count`` grey frames ``(height, width)`` uint8 and the true transforms ``(count, 3, 3)``
    from frame 0 to each frame.

    >>> frames, truth = bare_wall_pan(3, (64, 36))
    >>> len(frames), frames[0].shape, frames[0].dtype.name, truth.shape
    (3, (36, 64), 'uint8', (3, 3, 3))
    >>> truth[0].round(6).tolist() == np.eye(3).tolist()
    True
    """
    rng = np.random.default_rng(seed)
    coarse = cv2.GaussianBlur(rng.standard_normal((400, 900)).astype(np.float32), (0, 0), 8)
    fine = cv2.GaussianBlur(rng.standard_normal((400, 900)).astype(np.float32), (0, 0), 1.5)
    fine[:, 200:700] = 0  # the bare stretch: about frames 35-70 at 5 px a frame
    wall = 60 + 5 * coarse / coarse.std() + 5 * fine / fine.std()
    frames, truth = [], []
    for f in range(count):
        x, y = 20 + 5.0 * f + 1.5 * np.sin(f / 3), 100 + 2 * np.cos(f / 4)
        picture = cv2.warpAffine(wall, np.float32([[1, 0, -x], [0, 1, -y]]), size, flags=cv2.INTER_LINEAR)
        frames.append(np.clip(np.round(picture + rng.normal(0, 1.5, picture.shape)), 0, 255).astype(np.uint8))
        truth.append(np.array([[1.0, 0, x - 20], [0, 1.0, y - 102], [0, 0, 1.0]]))
    return frames, np.array(truth)
