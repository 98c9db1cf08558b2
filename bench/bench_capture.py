"""Capture-screen benchmark: how fast the source view plays, what it costs the terminal,
and how much memory scrubbing takes.

    python bench/bench_capture.py [VIDEO] [--seconds S]

How it measures:
- Display fps: the real app runs in a child process on a pseudo-terminal of the given size
  (80x40, 160x50 cells), plays the video at 1x and at 8x (8x asks for more frames than any
  terminal shows, so it finds the ceiling), and counts distinct pictures painted by the
  source view's ``render_line`` during S seconds after a 1 s warm-up.
- Bytes per second: everything the app writes to the pseudo-terminal in the same window,
  read by this process from the pty master (truecolor, and 256 colours as over SSH).
- CPU: the child's user+system time over the window divided by the wall time (2 cores = 200%).
- Peak memory: the child's peak resident set (ru_maxrss) after seeking to every frame of the
  file in a shuffled order through the screen (each frame decoded, downscaled and shown),
  against its resident set before; the whole video decoded into memory would take
  frames x width x height x 3 bytes.
- Per-frame pipeline cost in this process, without Textual: decode, resize + pack, strips.
"""

from __future__ import annotations

import argparse
import asyncio
import fcntl
import json
import os
import pty
import random
import resource
import struct
import subprocess
import sys
import tempfile
import termios
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
# bench_bandwidth.py runs this child against another tree's code (today's, to compare).
sys.path.insert(0, os.environ.get("TUI_MOCAP_CODE", str(REPO)))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from pty_capture import read_like_a_terminal  # noqa: E402

HORSE = REPO.parent / "shared" / "corpus" / "video" / "muybridge_race_horse_gallop.mp4"


def child(video: Path, mode: str, seconds: float, speed: float, report: Path) -> None:
    """Run inside the pty: the capture app with a scripted workload."""
    from tui_mocap.project import new_project
    from tui_mocap.ui.capture import CaptureApp
    from tui_mocap.ui.halfblock_picture import HalfBlockPicture
    from tui_mocap.video.source import open_source

    source = open_source(video)
    project = new_project(Path(tempfile.mkdtemp()) / "bench.mocap", source.info)
    result: dict = {}

    class BenchApp(CaptureApp):
        async def on_mount(self) -> None:
            super().on_mount()
            self.run_worker(self.workload(), exclusive=True)

        async def workload(self) -> None:
            await asyncio.sleep(0.5)
            screen = self.screen
            picture = screen.query_one("#source-picture", HalfBlockPicture)
            result["picture_cells"] = list(picture.size_shown) if picture.size_shown != (0, 0) else None
            if mode == "play":
                delivered = [0]
                original = screen.fetcher._deliver

                def counting(*picture_ready) -> None:
                    delivered[0] += 1
                    original(*picture_ready)

                screen.fetcher._deliver = counting
                screen.playback.speed = speed
                screen.action_vcr_toggle()
                await asyncio.sleep(1.0)  # warm-up
                painted, cpu, start, before = picture.painted_frames, _cpu(), time.monotonic(), delivered[0]
                await asyncio.sleep(seconds)
                end = time.monotonic()
                result.update(painted=picture.painted_frames - painted, delivered=delivered[0] - before,
                              start=start, end=end, cpu=(_cpu() - cpu) / (end - start))
                if (budget := getattr(screen, "picture_budget", None)) is not None:  # bench_bandwidth.py reads these
                    state = budget.budget
                    result["budget"] = {"level": state.level, "quality": state.quality.describe(), "rate": state.rate,
                                        "effective_rate": state.effective_rate, "sent": state.sent_frames,
                                        "held": state.held_frames, "header": budget.header()}
            else:
                result["rss_before_kib"] = _rss_kib()
                order = list(range(source.info.frame_count))
                random.Random(0).shuffle(order)
                start = time.monotonic()
                for index in order:
                    screen.playback.seek(index)
                    screen._refresh_all()
                    while picture.shown_key != ("source", index):
                        await asyncio.sleep(0.001)
                result.update(seconds=time.monotonic() - start, frames=len(order), rss_peak_kib=_rss_kib())
            result["picture_cells"] = list(picture.size_shown)
            self.exit(0)

    BenchApp(source, project).run()
    report.write_text(json.dumps(result))


def _cpu() -> float:
    times = os.times()
    return times.user + times.system


def _rss_kib() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def run_in_pty(video: Path, cols: int, rows: int, mode: str, seconds: float, speed: float, truecolor: bool) -> dict:
    report = Path(tempfile.mkstemp(suffix=".json")[1])
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("COLORTERM", "TEXTUAL_COLOR_SYSTEM")}
    env.update(TERM="xterm-256color", PYTHONPATH=str(REPO))
    if truecolor:
        env["COLORTERM"] = "truecolor"
    command = [sys.executable, __file__, "--child", mode, str(video), "--seconds", str(seconds), "--speed", str(speed), "--report", str(report)]
    process = subprocess.Popen(command, stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True, start_new_session=True)
    os.close(slave)
    chunks = read_like_a_terminal(master, process)
    process.wait()
    os.close(master)
    result = json.loads(report.read_text()) if report.stat().st_size else {}
    report.unlink()
    if mode == "play" and result:
        sent = sum(size for at, size in chunks if result["start"] <= at <= result["end"])
        result["bytes_per_s"] = sent / (result["end"] - result["start"])
        result["fps"] = result["painted"] / (result["end"] - result["start"])
    return result


def pipeline_costs(video: Path, cols: int, rows: int, frames: int = 120) -> dict:
    from tui_mocap.ui.halfblock_picture import cells_to_strips
    from tui_mocap.video.halfblock import fit_cells, to_cells
    from tui_mocap.video.source import open_source

    with open_source(video) as source:
        fit = fit_cells(source.info.width, source.info.height, cols, rows)
        decode = pack = strips = 0.0
        for index in range(frames):
            t0 = time.perf_counter()
            image = source.read(index)
            t1 = time.perf_counter()
            cells = to_cells(image, *fit)
            t2 = time.perf_counter()
            cells_to_strips(cells)
            t3 = time.perf_counter()
            decode, pack, strips = decode + t1 - t0, pack + t2 - t1, strips + t3 - t2
    return {"cells": fit, "decode_ms": 1000 * decode / frames, "pack_ms": 1000 * pack / frames, "strips_ms": 1000 * strips / frames}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("video", nargs="?", default=str(HORSE))
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--child", choices=["play", "scrub"])
    parser.add_argument("--speed", type=float, default=1.0)
    parser.add_argument("--report")
    args = parser.parse_args()
    video = Path(args.video)
    if args.child:
        child(video, args.child, args.seconds, args.speed, Path(args.report))
        return
    if not video.exists():
        sys.exit(f"{video}:0:0: error: no such video (the corpus lives in ../shared/corpus)")
    import cv2

    capture = cv2.VideoCapture(str(video))
    count, fps = int(capture.get(cv2.CAP_PROP_FRAME_COUNT)), capture.get(cv2.CAP_PROP_FPS)
    width, height = int(capture.get(3)), int(capture.get(4))
    capture.release()
    print(f"{video.name}: {width}x{height}, {count} frames at {fps:.2f} fps; {os.cpu_count()} cores")
    print(f"whole video decoded in memory would take {count * width * height * 3 / 2**20:.0f} MiB\n")
    for cols, rows in ((80, 40), (160, 50)):
        costs = pipeline_costs(video, cols, rows - 4)
        print(f"terminal {cols}x{rows}: picture {costs['cells'][0]}x{costs['cells'][1]} cells; per frame: decode {costs['decode_ms']:.1f} ms, "
              f"resize+pack {costs['pack_ms']:.2f} ms, strips {costs['strips_ms']:.2f} ms")
        for truecolor in (True, False):
            for speed in (1.0, 8.0):
                r = run_in_pty(video, cols, rows, "play", args.seconds, speed, truecolor)
                colours = "truecolor" if truecolor else "256 colours"
                print(f"  play {speed:g}x {colours:>11}: {r['fps']:5.1f} fps shown ({r['delivered'] / (r['end'] - r['start']):4.1f} decoded), {r['bytes_per_s'] / 1024:7.0f} KiB/s to the terminal "
                      f"({r['bytes_per_s'] / max(r['fps'], 1e-9) / 1024:5.1f} KiB/frame), CPU {100 * r['cpu']:.0f}%")
        scrub = run_in_pty(video, cols, rows, "scrub", args.seconds, 1.0, True)
        print(f"  scrub all {scrub['frames']} frames in random order: {scrub['frames'] / scrub['seconds']:.1f} frames/s, "
              f"peak RSS {scrub['rss_peak_kib'] / 1024:.0f} MiB (before scrubbing {scrub['rss_before_kib'] / 1024:.0f} MiB)\n")


if __name__ == "__main__":
    main()
