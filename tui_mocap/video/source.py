"""Frame sources: a video file decoded by OpenCV, or a folder of images in natural order.

Both give exact random access by 0-based index. Video frames are read sequentially when
the next frame is asked for (the common case while playing) and by seeking otherwise;
``CAP_PROP_POS_FRAMES`` seeking was exact on every codec tested, and the tests check it
again for mp4v, MJPG and H.264.
"""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Iterator
from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..bounded_input import special_file_kind
from ..errors import MotionFileError

# FFmpeg's own log lines ("moov atom not found") would print over the terminal UI and
# duplicate the errors reported here; read when the first capture opens.
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
# Likewise OpenCV's own warnings (a corrupt PNG, a missing file): they would land on top of
# the capture screen, and every failure is reported with its reason anyway.
cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_FATAL)

IMAGE_SUFFIXES = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"})
IMAGE_FOLDER_FPS = 30.0
# Forward jumps up to this many frames are cheaper to decode through than to seek to.
_MAX_FORWARD_SKIP = 24


class SourceError(MotionFileError):
    """A video or image folder cannot be used; the message says why."""

    def __init__(self, path: str | Path, message: str) -> None:
        super().__init__(path, 0, 0, message)


@dataclass(frozen=True)
class SourceInfo:
    """What a source is, as recorded in ``project.json``."""

    path: Path
    kind: str  # "video" or "images"
    width: int
    height: int
    frame_count: int
    fps: float
    codec: str = ""

    @property
    def duration(self) -> float:
        return self.frame_count / self.fps if self.fps else 0.0

    def time_of(self, index: int) -> float:
        """Seconds from the start to frame ``index``.

        >>> SourceInfo(Path("a.mp4"), "video", 4, 4, 10, 25.0).time_of(5)
        0.2
        """
        return index / self.fps if self.fps else 0.0


def natural_key(name: str) -> tuple:
    """Sort key that orders ``img2`` before ``img10``.

    >>> sorted(["img10.png", "img2.png", "Img1.png"], key=natural_key)
    ['Img1.png', 'img2.png', 'img10.png']
    """
    return tuple(int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", name))


def fourcc_text(value: float) -> str:
    """OpenCV's numeric FOURCC as text.

    >>> fourcc_text(cv2.VideoWriter_fourcc(*"MJPG"))
    'MJPG'
    """
    code = int(value)
    text = "".join(chr((code >> (8 * i)) & 0xFF) for i in range(4))
    return text.strip("\x00 ") if text.isprintable() else ""


class FrameSource(ABC):
    """Random access to the frames of one source (BGR ``uint8`` arrays).

    Safe to share between threads: reads are serialised by a lock.
    """

    def __init__(self, info: SourceInfo, warnings: list[str] | None = None) -> None:
        self.info = info
        self.warnings = list(warnings or [])

    available = True

    @abstractmethod
    def read(self, index: int) -> np.ndarray:
        """Frame ``index`` (0-based); raises :class:`SourceError` if it does not decode."""

    def frames(self, start: int = 0, stop: int | None = None) -> Iterator[tuple[int, np.ndarray]]:
        """``start..stop-1`` in order, decoded sequentially: the reference for what frame n is."""
        stop = self.info.frame_count if stop is None else min(stop, self.info.frame_count)
        for index in range(max(start, 0), stop):
            yield index, self.read(index)

    def frame_name(self, index: int) -> str | None:
        """The file a frame came from, for image folders."""
        return None

    def close(self) -> None:
        """Release the decoder."""

    def __enter__(self) -> FrameSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class VideoFileSource(FrameSource):
    """A video file, decoded by OpenCV."""

    def __init__(self, path: Path) -> None:
        capture = cv2.VideoCapture(str(path))
        if not capture.isOpened():
            raise SourceError(path, "not a video OpenCV can decode (or the file is damaged)")
        declared = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        fps = capture.get(cv2.CAP_PROP_FPS)
        fps = fps if np.isfinite(fps) and 0 < fps < 1000 else 30.0
        self._capture = capture
        self._next = 0
        self._lock = threading.Lock()
        self._path = path
        count, first = self._verified_count(declared)
        if count == 0 or first is None:
            capture.release()
            raise SourceError(path, "the video has no frames")
        height, width = first.shape[:2]
        warnings = []
        if count < declared:
            warnings.append(
                f"the video stops decoding after frame {count} of the {declared} its header declares "
                f"(truncated?); frames 1-{count} are usable"
            )
        info = SourceInfo(path, "video", width, height, count, float(fps), fourcc_text(self._capture.get(cv2.CAP_PROP_FOURCC)))
        super().__init__(info, warnings)

    def _verified_count(self, declared: int) -> tuple[int, np.ndarray | None]:
        """The number of frames that really decode, and the first frame.

        Trust the header when its last frame decodes; otherwise (truncated files, or
        containers without a count) count by decoding, which is exact.
        """
        capture = self._capture
        ok, first = capture.read()
        if not ok:
            return 0, None
        if declared > 1:
            capture.set(cv2.CAP_PROP_POS_FRAMES, declared - 1)
            if capture.grab():
                self._rewind()
                return declared, first
        self._reopen()
        count = 0
        while self._capture.grab():
            count += 1
        self._reopen()
        return count, first

    def _rewind(self) -> None:
        self._capture.set(cv2.CAP_PROP_POS_FRAMES, 0)
        self._next = 0

    def _reopen(self) -> None:
        """A fresh decoder at frame 0: for files where seeking back fails (OpenCV cannot
        seek to the start of a video of one frame)."""
        self._capture.release()
        self._capture = cv2.VideoCapture(str(self._path))
        self._next = 0

    def read(self, index: int, sequential: bool = False) -> np.ndarray:
        """Frame ``index``; ``sequential`` decodes from the start of the file instead of
        seeking when the decoder is not already before it (exact even where seeking is not)."""
        if not 0 <= index < self.info.frame_count:
            raise IndexError(f"frame {index} outside 0..{self.info.frame_count - 1}")
        with self._lock:
            skip = index - self._next
            moved = False
            if sequential and (self._next < 0 or skip < 0):
                self._rewind()
                skip, moved = index, True
            if not sequential and (self._next < 0 or skip < 0 or skip > _MAX_FORWARD_SKIP):
                self._capture.set(cv2.CAP_PROP_POS_FRAMES, index)
                moved = True
            else:
                for _ in range(skip):
                    self._capture.grab()
            ok, frame = self._capture.read()
            if not ok and moved:
                # The seek itself failed: decode from the start of a fresh decoder instead.
                self._reopen()
                for _ in range(index):
                    self._capture.grab()
                ok, frame = self._capture.read()
            if not ok:
                self._next = -1  # position unknown: seek next time
                raise SourceError(self._path, f"frame {index + 1} does not decode")
            self._next = index + 1
            return frame

    def frames(self, start: int = 0, stop: int | None = None) -> Iterator[tuple[int, np.ndarray]]:
        stop = self.info.frame_count if stop is None else min(stop, self.info.frame_count)
        for index in range(max(start, 0), stop):
            yield index, self.read(index, sequential=True)

    def close(self) -> None:
        with self._lock:
            self._capture.release()


class ImageFolderSource(FrameSource):
    """Every readable image of a folder, in natural order of file names."""

    def __init__(self, folder: Path, fps: float = IMAGE_FOLDER_FPS) -> None:
        candidates = sorted(
            (p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES),
            key=lambda p: natural_key(p.name),
        )
        self._files: list[Path] = []
        warnings = [f"{p.name}: {special_file_kind(p.stat().st_mode)}, not an image file, skipped"
                    for p in sorted(folder.iterdir(), key=lambda p: natural_key(p.name))
                    if p.suffix.lower() in IMAGE_SUFFIXES and p.exists() and not p.is_file() and not p.is_dir()]
        size = None
        for path in candidates:
            shape = _image_shape(path)
            if shape is None:
                warnings.append(f"{path.name}: not a readable image, skipped")
                continue
            size = size or shape
            self._files.append(path)
        if not self._files:
            raise SourceError(folder, "no readable images in this folder (looked for " + ", ".join(sorted(IMAGE_SUFFIXES)) + ")")
        height, width = size
        info = SourceInfo(folder, "images", width, height, len(self._files), fps)
        super().__init__(info, warnings)

    def read(self, index: int) -> np.ndarray:
        if not 0 <= index < self.info.frame_count:
            raise IndexError(f"frame {index} outside 0..{self.info.frame_count - 1}")
        frame = cv2.imread(str(self._files[index]), cv2.IMREAD_COLOR)
        if frame is None:
            raise SourceError(self._files[index], "not a readable image")
        return frame

    def frame_name(self, index: int) -> str | None:
        return self._files[index].name


class UnavailableSource(FrameSource):
    """A project's source that no longer opens (moved, deleted, unmounted): its recorded
    description stands in, so the frames already grabbed stay reachable."""

    available = False

    def __init__(self, info: SourceInfo, reason: str) -> None:
        super().__init__(info, [f"cannot open the source ({reason}): showing the saved frames; grabbing needs the source"])
        self.reason = reason

    def read(self, index: int) -> np.ndarray:
        raise SourceError(self.info.path, self.reason)


def _image_shape(path: Path) -> tuple[int, int] | None:
    """(height, width) if the image decodes; a header check alone misses truncated files.

    The reduced greyscale decode is several times cheaper than a full one for JPEGs.
    """
    from PIL import Image, UnidentifiedImageError

    if cv2.imread(str(path), cv2.IMREAD_REDUCED_GRAYSCALE_8) is None:
        return None
    try:
        with Image.open(path) as image:
            return image.height, image.width
    except (OSError, UnidentifiedImageError):
        return None


def open_source(path: str | Path) -> FrameSource:
    """A video file or an image folder; raises :class:`SourceError` with a reason."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise SourceError(path, "no such file or folder") from None
    except OSError as exc:
        raise SourceError(path, f"cannot open: {exc.strerror or exc}") from None
    if path.is_dir():
        return ImageFolderSource(path)
    kind = special_file_kind(mode)
    if kind is not None:  # OpenCV would block forever on a fifo, or read a device until it ends
        raise SourceError(path, f"is {kind}, not a video file or a folder of images")
    if path.suffix.lower() in IMAGE_SUFFIXES:
        raise SourceError(path, "a single image is not a video; give the folder that holds the images")
    if path.is_file() and path.stat().st_size == 0:
        raise SourceError(path, "the file is empty (0 bytes)")
    return VideoFileSource(path)
