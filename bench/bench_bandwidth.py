"""Video over a thin link: what the capture screen sends while playing, within the bandwidth
budget against today's output (the main repository's code) in the same run.

    python bench/bench_bandwidth.py [--seconds S] [--baseline REF] [--skip-offline] [--skip-live] [--skip-latency]

What it measures:
- Offline, per step of the quality ladder (``tui_mocap.video.bandwidth.ladder``) and for
  ordered dithering: bytes a frame as the terminal would receive them (the estimate of
  ``estimate_bytes``, checked against Rich's own rendering of the first frame) and the
  fidelity of the half-block image against the full-rate rendering (5-bit colours, every
  frame in full): PSNR over the first 96 frames, cells held from earlier frames included.
- Live: the capture app (bench_capture.py's child) plays the video at 1x in a pseudo-terminal
  of 80x24, 120x40 and 200x60, in true colour and in 256 colours (no COLORTERM, as over
  SSH); this process reads the pty master as fast as a terminal (or tmux's pipe-pane) would
  and counts the bytes, the child counts the distinct pictures painted. Today's output is
  the same child run against the code of ``--baseline`` (a git ref, default ``main``,
  exported with ``git archive`` into a temporary folder).
- Key to screen: the same app playing at 120x40 in 256 colours while this process reads the
  pty at only 100 KiB/s (a thin link); ``i`` and then ``o`` are pressed 2 s and 5 s after
  the status line first says ``playing``, and the time until their echo arrives (the
  status line's ``in N`` / ``out N`` or the notification ``In at`` / ``Out at``, which
  covers the end of the status line) is the latency.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from pty_capture import read_like_a_terminal  # noqa: E402
CORPUS = REPO.parent / "shared" / "corpus" / "video"
VIDEOS = [CORPUS / "muybridge_race_horse_gallop.mp4", CORPUS / "handheld_person_walking_plaza.mkv"]
SIZES = [(80, 24), (120, 40), (200, 60)]
KIB = 1024
PICTURE_ROWS_TAKEN = 6  # header, scrubber, status, footer and borders around the picture at any size


# -- offline: bytes and fidelity per quality ---------------------------------------------------

def keys_to_image(keys: np.ndarray) -> np.ndarray:
    """The RGB half-block image (2 pixels a cell) of packed keys."""
    from tui_mocap.video.bandwidth import channels

    values = channels(keys).astype(np.float64) * 255 / 31
    image = np.empty((keys.shape[0] * 2, keys.shape[1], 3))
    image[0::2], image[1::2] = values[..., :3], values[..., 3:]
    return image


def psnr(image: np.ndarray, reference: np.ndarray) -> float:
    import cv2

    if image.shape != reference.shape:
        image = cv2.resize(image, (reference.shape[1], reference.shape[0]), interpolation=cv2.INTER_NEAREST)
    error = float(np.mean((image - reference) ** 2))
    return float("inf") if error == 0 else 10 * np.log10(255 ** 2 / error)


def rendered_bytes(keys: np.ndarray, colour_system: str) -> int:
    """What Rich writes for these cells (styles built fresh: Rich caches a style's codes)."""
    from rich.console import Console
    from rich.segment import Segment
    from rich.style import Style
    from textual.strip import Strip

    from tui_mocap.video.halfblock import CellImage, key_colours

    console = Console(file=io.StringIO(), color_system=colour_system, force_terminal=True)
    Style.parse.cache_clear()  # a Style keeps the codes of the colour system it first met
    total = 0
    cells = CellImage(keys)
    for row in range(cells.rows):
        segments = []
        for key, length in cells.runs(row):
            (tr, tg, tb), (br, bg, bb) = key_colours(key)
            flat = (tr, tg, tb) == (br, bg, bb)
            style = Style.parse(f"on #{br:02x}{bg:02x}{bb:02x}" if flat else f"#{tr:02x}{tg:02x}{tb:02x} on #{br:02x}{bg:02x}{bb:02x}")
            segments.append(Segment((" " if flat else "\u2580") * length, style))
        total += len(Strip(segments, cells.cols).render(console).encode()) + 8
    return total


def offline(video: Path, cols: int, rows: int, frames: int = 96) -> None:
    from tui_mocap.video.bandwidth import Quality, estimate_bytes, ladder, reduce_picture
    from tui_mocap.video.halfblock import fit_cells, to_cells
    from tui_mocap.video.source import open_source

    with open_source(video) as source:
        images = [source.read(index) for index in range(min(frames, source.info.frame_count))]
        width, height = source.info.width, source.info.height
    fit = fit_cells(width, height, cols, rows)
    full = [to_cells(image, *fit).keys for image in images]
    references = [keys_to_image(keys) for keys in full]
    print(f"\n{video.name}, picture {fit[0]}x{fit[1]} cells ({cols}x{rows} of room), {len(images)} frames")
    for colour_system in ("truecolor", "256"):
        everything = np.mean([estimate_bytes(keys, np.full(keys.shape[0], keys.shape[1]), colour_system) for keys in full])
        check = rendered_bytes(full[0], colour_system)
        estimate = estimate_bytes(full[0], np.full(full[0].shape[0], full[0].shape[1]), colour_system)
        print(f"  {colour_system}: today every frame in full {everything / KIB:5.1f} KiB "
              f"(estimate / Rich's rendering of frame 0: {estimate / check:.2f})")
        steps = [*ladder(colour_system), Quality(6, 0, dither=True), Quality(8, 0, dither=True)]
        for quality in steps:
            cells = fit_cells(width, height, round(cols * quality.scale), round(rows * quality.scale))
            shown, sent, fidelity = None, 0, []
            for image, reference in zip(images, references):
                reduced = reduce_picture(shown, to_cells(image, *cells).keys, quality, colour_system)
                shown, sent = reduced.keys, sent + reduced.bytes
                fidelity.append(psnr(keys_to_image(reduced.keys), reference))
            per_frame = sent / len(images)
            print(f"    {quality.describe() + (f', hold {quality.hold}' if quality.hold else ''):32s} {per_frame / KIB:5.1f} KiB/frame "
                  f"({per_frame / everything:4.2f} of today), {250 * KIB / per_frame:5.1f} frames/s in 250 KiB/s, "
                  f"PSNR {np.median(fidelity):4.1f} dB")


# -- live: the app in a pty ------------------------------------------------------------------

def spawn(repo: Path, video: Path, size: tuple[int, int], truecolor: bool, seconds: float, environment: dict[str, str]):
    """The capture child of bench_capture.py under a pty, with ``repo``'s tui_mocap."""
    import fcntl
    import pty
    import struct
    import termios

    report = Path(tempfile.mkstemp(suffix=".json")[1])
    master, slave = pty.openpty()
    cols, rows = size
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("COLORTERM", "TEXTUAL_COLOR_SYSTEM", "TUI_MOCAP_BANDWIDTH")}
    env.update(TERM="xterm-256color", PYTHONPATH=str(repo), **environment)
    if truecolor:
        env["COLORTERM"] = "truecolor"
    env["TUI_MOCAP_CODE"] = str(repo)
    command = [sys.executable, str(REPO / "bench" / "bench_capture.py"), "--child", "play", str(video),
               "--seconds", str(seconds), "--report", str(report)]
    process = subprocess.Popen(command, stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True, start_new_session=True)
    os.close(slave)
    return process, master, report


def finish(process: subprocess.Popen, master: int, report: Path) -> dict:
    process.wait()
    os.close(master)
    result = json.loads(report.read_text()) if report.stat().st_size else {}
    report.unlink()
    return result


def live(repo: Path, video: Path, size: tuple[int, int], truecolor: bool, seconds: float, environment: dict[str, str]) -> dict:
    process, master, report = spawn(repo, video, size, truecolor, seconds, environment)
    chunks = read_like_a_terminal(master, process)
    result = finish(process, master, report)
    if "start" in result:
        span = result["end"] - result["start"]
        result["kib_per_s"] = sum(n for at, n in chunks if result["start"] <= at <= result["end"]) / span / KIB
        result["fps"] = result["painted"] / span
    return result


def key_latency(repo: Path, video: Path, environment: dict[str, str], rate: float = 100 * KIB,
                presses: tuple[tuple[float, bytes, bytes], ...] = ((2.0, b"i", rb"In at|  in \d"), (5.0, b"o", rb"Out at| out \d")),
                seconds: float = 12.0) -> list[float | None]:
    """Seconds from each key press to its echo on a pty read at ``rate`` bytes/s (None:
    not seen before the app stopped). Presses are timed from the moment the status line
    first says ``playing`` (start-up on a loaded machine takes seconds of its own)."""
    process, master, report = spawn(repo, video, (120, 40), False, seconds, environment)
    tokens, last = 0.0, time.monotonic()
    playing_since: float | None = None
    pending = list(presses)
    waiting: list[tuple[float, re.Pattern[bytes]]] = []
    seen, latencies = b"", []
    while process.poll() is None or select.select([master], [], [], 0)[0]:
        now = time.monotonic()
        tokens = min(rate * 0.05, tokens + rate * (now - last))
        last = now
        while playing_since is not None and pending and now - playing_since >= pending[0][0]:
            _, key, echo = pending.pop(0)
            os.write(master, key)
            waiting.append((time.monotonic(), re.compile(echo)))
        if tokens >= 1024 and select.select([master], [], [], 0.005)[0]:
            try:
                data = os.read(master, int(tokens))
            except OSError:
                break
            if not data:
                break
            tokens -= len(data)
            if b"\x1b[c" in data or b"\x1b[>c" in data:
                os.write(master, b"\x1b[?62;22c")
            seen = seen[-64:] + data
            if playing_since is None and b"playing" in seen:
                playing_since = time.monotonic()
            if waiting and waiting[0][1].search(seen):
                latencies.append(time.monotonic() - waiting.pop(0)[0])
                seen = b""
        else:
            time.sleep(0.005)
    finish(process, master, report)
    return latencies + [None] * (len(presses) - len(latencies))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--baseline", default="main", help="git ref of today's code (default main)")
    parser.add_argument("--skip-offline", action="store_true")
    parser.add_argument("--skip-live", action="store_true")
    parser.add_argument("--skip-latency", action="store_true")
    args = parser.parse_args()
    missing = [video for video in VIDEOS if not video.exists()]
    if missing:
        sys.exit(f"{missing[0]}:0:0: error: no such video (the corpus lives in ../shared/corpus)")
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", args.baseline], capture_output=True, text=True,
                            check=True).stdout.strip()
    baseline = Path(tempfile.mkdtemp(prefix="bench-baseline-"))
    archive = subprocess.run(["git", "-C", str(REPO), "archive", commit], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(baseline)], input=archive, check=True)
    print(f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; today's output: {args.baseline} at {commit}")
    try:
        measure(args, baseline)
    finally:
        shutil.rmtree(baseline, ignore_errors=True)
    return 0


def measure(args: argparse.Namespace, baseline: Path) -> None:
    if not args.skip_offline:
        for video in VIDEOS:
            offline(video, 120, 40 - PICTURE_ROWS_TAKEN)
    if not args.skip_live:
        print("\nlive, playing at 1x: KiB/s to the terminal and pictures shown per second, budget against today")
        for video in VIDEOS:
            for size in SIZES:
                for truecolor in (True, False):
                    today = live(baseline, video, size, truecolor, args.seconds, {})
                    budget = live(REPO, video, size, truecolor, args.seconds, {})
                    colours = "truecolor" if truecolor else "256"
                    print(f"  {video.name[:24]:24s} {size[0]:3d}x{size[1]:<3d} {colours:9s} today {today['kib_per_s']:6.0f} KiB/s "
                          f"{today['fps']:4.1f} fps | budget {budget['kib_per_s']:5.0f} KiB/s {budget['fps']:4.1f} fps "
                          f"(bytes {budget['kib_per_s'] / today['kib_per_s']:.2f} of today, frames {budget['fps'] / today['fps']:.2f}; "
                          f"{budget.get('budget', {}).get('quality', '?')})")
    if not args.skip_latency:
        print("\nkey to screen while playing, 120x40, 256 colours, the terminal reading 100 KiB/s")
        for video in VIDEOS:
            for label, repo, environment in (("today", baseline, {}), ("budget", REPO, {})):
                found = key_latency(repo, video, environment)
                words = ", ".join("not seen" if t is None else f"{t:.2f} s" for t in found)
                print(f"  {video.name[:24]:24s} {label:7s} i, o: {words}")


if __name__ == "__main__":
    raise SystemExit(main())
