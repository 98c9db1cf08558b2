"""``tui-mocap render``: a motion to PNG, GIF or MP4 through matplotlib."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..kinematics import positions
from ..motion import Motion
from .camera import PRESETS, Camera, fit
from .picture import PosePicture
from .scene import Scene

OUTPUT_TYPES = (".png", ".gif", ".mp4")
# GIF delays are whole hundredths of a second and viewers slow down anything under 2.
GIF_MAX_FPS = 50.0
MP4_MAX_FPS = 60.0

Progress = Callable[[int, int], None]


def parse_size(text: str) -> tuple[int, int]:
    """``WxH`` in pixels.

    >>> parse_size("640x360")
    (640, 360)
    """
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ValueError(f"--size expects WIDTHxHEIGHT in pixels, e.g. 640x480, got {text!r}")
    width, height = (int(p) for p in parts)
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise ValueError(f"--size must be between 16x16 and 8192x8192, got {text!r}")
    return width, height


def frame_step(frame_time: float, max_fps: float) -> int:
    """Take every n-th frame so the output rate stays at or under ``max_fps``.

    >>> frame_step(1 / 120, 50), frame_step(1 / 30, 50)
    (3, 1)
    """
    fps = 1.0 / frame_time if frame_time > 0 else max_fps
    # Files round their frame time (0.0083333 s), so 120.0005 fps still counts as 120.
    return max(1, math.ceil(fps / max_fps - 1e-3))


GIF_MAX_DELAY_MS = 655350
MP4_MIN_FPS = 0.05


def gif_delays(count: int, seconds_per_frame: float) -> list[int]:
    """Per-frame GIF delays in ms: whole hundredths that add up to real time.

    A 40 fps clip needs 25 ms a frame, which GIF cannot say; 30 and 20 in turn keep time.

    >>> gif_delays(4, 0.025), gif_delays(3, 1 / 30)
    ([30, 20, 30, 20], [30, 40, 30])
    """
    ticks = [math.floor(k * seconds_per_frame * 100 + 0.5) for k in range(count + 1)]
    # A GIF delay is 16 bits of hundredths: a longer frame is shown for the longest it can say.
    return [min(max((b - a) * 10, 20), GIF_MAX_DELAY_MS) for a, b in zip(ticks, ticks[1:])]


def output_frames(motion: Motion, frames: slice, suffix: str) -> range:
    """Frames written: the first for a PNG, else the range thinned to the format's rate."""
    start, stop, _ = frames.indices(motion.frame_count)
    if suffix == ".png":
        return range(start, min(start + 1, stop))
    step = frame_step(motion.frame_time, GIF_MAX_FPS if suffix == ".gif" else MP4_MAX_FPS)
    return range(start, stop, step)


def render_motion(motion: Motion, output: str | Path, frames: slice | None = None, view: str = "front",
                  size: tuple[int, int] = (640, 480), progress: Progress | None = None) -> int:
    """Write ``output`` (.png: one frame; .gif, .mp4: animation); returns frames written."""
    output = Path(output)
    suffix = output.suffix.lower()
    if suffix not in OUTPUT_TYPES:
        raise ValueError(f"cannot render to {suffix or 'a file without an extension'!r}; use .png, .gif or .mp4")
    if view not in PRESETS:
        raise ValueError(f"unknown view {view!r}; use {', '.join(PRESETS)}")
    chosen = output_frames(motion, frames or slice(None), suffix)
    if len(chosen) == 0:
        raise ValueError("the frame range is empty")
    every_point = positions(motion)
    scene = Scene.build(motion.skeleton, every_point)
    picture = PosePicture(scene, *size)
    camera = fit(Camera().preset(view), every_point[chosen.start : chosen.stop], picture.viewport)
    images = _images(picture, camera, every_point, chosen, progress)
    if suffix == ".png":
        from PIL import Image

        Image.fromarray(next(images)).save(output)
        return 1
    if suffix == ".gif":
        return _write_gif(output, images, motion.frame_time * chosen.step, len(chosen))
    return _write_mp4(output, images, motion.frame_time * chosen.step, size)


def _images(picture: PosePicture, camera: Camera, every_point: np.ndarray, chosen: range, progress: Progress | None):
    for count, frame in enumerate(chosen, start=1):
        yield picture.draw(camera, every_point[frame])
        if progress is not None:
            progress(count, len(chosen))


def _write_gif(output: Path, images, seconds_per_frame: float, count: int) -> int:
    from PIL import Image

    # The picture has a handful of flat colours: 64 palette entries keep it crisp and small.
    # Frames are made as Pillow asks for them, so only its own (cropped) copies pile up.
    frames = (Image.fromarray(image).quantize(colors=64, method=Image.Quantize.MEDIANCUT) for image in images)
    temporary = output.with_name(output.name + ".part")
    try:
        next(frames).save(temporary, format="GIF", save_all=True, append_images=frames,
                          duration=gif_delays(count, seconds_per_frame), loop=0)
        temporary.replace(output)
    finally:
        temporary.unlink(missing_ok=True)  # only there if something failed
    return count


def _write_mp4(output: Path, images, seconds_per_frame: float, size: tuple[int, int]) -> int:
    import cv2

    fps = 1.0 / seconds_per_frame if seconds_per_frame > 0 else 30.0
    # The encoder refuses rates under about 0.01 fps: a slower motion shows each picture
    # several times at a rate it takes, so the clip still lasts as long as the motion.
    repeat = math.ceil(MP4_MIN_FPS / fps) if fps < MP4_MIN_FPS else 1
    fps *= repeat
    temporary = output.with_name(output.stem + ".part.mp4")
    # mp4v is the MPEG-4 codec the headless OpenCV wheel can write; H.264 writing fails there.
    writer = cv2.VideoWriter(str(temporary), cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
    if not writer.isOpened():
        raise OSError(f"OpenCV could not open an mp4v writer for {output}")
    count = 0
    try:
        for image in images:
            picture = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
            for _ in range(repeat):
                writer.write(picture)
            count += 1
        writer.release()
        temporary.replace(output)
    finally:
        writer.release()
        temporary.unlink(missing_ok=True)  # only there if something failed
    return count
