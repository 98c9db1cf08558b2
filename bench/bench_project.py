"""Autosave benchmark: what one mark-up edit costs the UI thread, at 1000 frames x 29 joints.

    python bench/bench_project.py [--frames 1000] [--joints 29] [--edits 200]

How it measures (same run, same machine, same mark-up):
- now: ``MarkupSession.place`` on the document (the edit, the history, the merge into the
  project document and the snapshot handed to the background writer), timed on the calling
  thread with ``perf_counter`` while the writer thread saves in the background;
- before: the previous release's save after every edit, i.e. the mark-up as JSON
  (``markup_to_dict``), the whole project.json pretty-printed (indent 2) and written with
  fsync, on the calling thread;
- the writer's own time per save of ``markup.npz`` + ``project.json`` (off the UI thread).
Reports medians and 95th percentiles in milliseconds and the ratio before/now.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup, markup_to_dict  # noqa: E402
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition  # noqa: E402
from tui_mocap.atomic import atomic_write_bytes  # noqa: E402
from tui_mocap.markup_editor.session import MarkupSession  # noqa: E402
from tui_mocap.project import GrabbedFrame, new_project  # noqa: E402
from tui_mocap.video.source import SourceInfo  # noqa: E402


def marked_project(folder: Path, frames: int, joints: int):
    project = new_project(folder, SourceInfo(folder.parent / "clip.mp4", "video", 1280, 720, frames, 30.0))
    for index in range(frames):
        project.record(GrabbedFrame(index, index / 30))
    skeleton = SkeletonDefinition(tuple(JointSpec(f"joint_{j}", None if j == 0 else f"joint_{j - 1}") for j in range(joints)))
    markup = empty_markup(skeleton, frames)
    rng = np.random.default_rng(1)
    markup.points[:] = rng.uniform(0, 700, (frames, joints, 2))
    markup.visibility[:] = Visibility.VISIBLE
    markup.source[:] = PointSource.TRACKED
    markup.confidence[:] = rng.uniform(0.5, 1, (frames, joints))
    project.store_markup(markup)
    project.save()
    return project, markup


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1000)
    parser.add_argument("--joints", type=int, default=29)
    parser.add_argument("--edits", type=int, default=200)
    args = parser.parse_args()
    rng = np.random.default_rng(2)
    with tempfile.TemporaryDirectory() as tmp:
        project, markup = marked_project(Path(tmp) / "bench.mocap", args.frames, args.joints)
        writes: list[float] = []
        original_write = project._write

        def timed_write(snapshot):
            start = time.perf_counter()
            original_write(snapshot)
            writes.append((time.perf_counter() - start) * 1000)

        project._write = timed_write
        session = MarkupSession.for_project(project)
        session.building = False
        now: list[float] = []
        for _ in range(args.edits):
            session.select_frame(int(rng.integers(args.frames)))
            session.select_joint(int(rng.integers(args.joints)))
            x, y = rng.uniform(0, 700, 2)
            start = time.perf_counter()
            session.place(float(x), float(y))
            now.append((time.perf_counter() - start) * 1000)
            time.sleep(0.005)  # a fast typist: the writer saves between bursts
        session.project.close()

        before: list[float] = []
        legacy = project.to_json()
        for _ in range(max(args.edits // 10, 10)):
            start = time.perf_counter()
            legacy["markup"] = markup_to_dict(session.markup)
            text = json.dumps(legacy, indent=2, ensure_ascii=False) + "\n"
            atomic_write_bytes(Path(tmp) / "bench.mocap" / "legacy.json", text.encode("utf-8"))
            before.append((time.perf_counter() - start) * 1000)

    median_now, median_before = statistics.median(now), statistics.median(before)
    print(f"mark-up {args.frames} frames x {args.joints} joints, {args.edits} edits")
    print(f"  now (UI thread per edit):        median {median_now:7.2f} ms  p95 {percentile(now, 95):7.2f} ms")
    print(f"  before (full rewrite per edit):  median {median_before:7.2f} ms  p95 {percentile(before, 95):7.2f} ms")
    print(f"  ratio before/now:                {median_before / median_now:7.1f}x")
    if writes:
        print(f"  background writer, per save:     median {statistics.median(writes):7.2f} ms over {len(writes)} saves")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
