"""The few most recent frame pictures of a project, read on demand."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

IMAGE_CACHE_SIZE = 8


class FrameImages:
    """``images(row)`` is row ``row``'s picture (BGR) or None when its file cannot be read;
    the last few are kept, so stepping back and forth does not decode again."""

    def __init__(self, path_of: Callable[[int], Path], size: int = IMAGE_CACHE_SIZE) -> None:
        self._path_of = path_of
        self._size = size
        self._images: OrderedDict[int, np.ndarray | None] = OrderedDict()

    def __call__(self, row: int) -> np.ndarray | None:
        if row in self._images:
            self._images.move_to_end(row)
            return self._images[row]
        image = cv2.imread(str(self._path_of(row)), cv2.IMREAD_COLOR)
        self._images[row] = image
        while len(self._images) > self._size:
            self._images.popitem(last=False)
        return image

    def read_fresh(self, row: int) -> np.ndarray | None:
        """A read that shares nothing with the cache, safe in a worker thread."""
        return cv2.imread(str(self._path_of(row)), cv2.IMREAD_COLOR)
