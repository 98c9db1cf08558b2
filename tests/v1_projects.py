"""A version-1 project as the previous release wrote it, built in code: everything in
``project.json``, the mark-up under ``"markup"`` with its rows' source frames in the
editor state (``markup_to_dict`` is still that release's mark-up writer)."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup, markup_to_dict
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition

V1_FRAMES = (2, 5, 9)  # source frames grabbed
V1_REMOVED = 7  # grabbed, marked, then removed: its row waits in the mark-up


def v1_markup():
    skeleton = SkeletonDefinition((JointSpec("withers"), JointSpec("neck", "withers", 0.8), JointSpec("head", "neck")),
                                  name="pony")
    markup = empty_markup(skeleton, 4)  # rows: source frames 2, 5, 7 (removed since) and 9
    rng = np.random.default_rng(3)
    markup.points[:] = np.round(rng.uniform(5, 60, (4, 3, 2)), 3)
    markup.visibility[:] = Visibility.VISIBLE
    markup.visibility[1, 2] = Visibility.OCCLUDED
    markup.visibility[3, 1] = Visibility.ABSENT
    markup.points[3, 1] = np.nan
    markup.source[:] = PointSource.USER
    markup.source[1] = PointSource.TRACKED
    markup.confidence[:] = 1.0
    markup.confidence[1] = [0.9, 0.4, 0.75]
    markup.source[3, 1] = PointSource.NONE
    markup.review[1, 1] = True
    markup.keyframes[0] = True
    markup.depth_signs[2, 2] = -1
    markup.typed_depth[0, 1] = 0.25
    markup.selected_frame, markup.selected_joint = 3, 2
    markup.extra = {"editor": {"frame_indices": [2, 5, 7, 9], "building": False, "choosing_parent": False,
                               "next_parent": None}, "future_key": [1, 2],
                    # side_on_frame a row, as version 1 kept it; an even window, as it allowed
                    "reconstruction": {"scale": 41.5, "side_on_frame": 1, "smoothing": 2}}
    return markup


def write_v1_project(folder: Path, source_path: Path, width: int = 64, height: int = 64) -> dict:
    """The folder and its version-1 project.json; returns the document written."""
    def frame(index: int) -> dict:
        return {"index": index, "time": round(index / 10.0, 6), "file": f"frames/frame_{index:06d}.png"}

    for index in (*V1_FRAMES, V1_REMOVED):
        where = "frames" if index in V1_FRAMES else "removed"
        (folder / where).mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(folder / where / f"frame_{index:06d}.png"), np.full((height, width, 3), index * 10, np.uint8))
    document = {
        "format": "tui-mocap project",
        "version": 1,
        "source": {"path": str(source_path), "relative_path": "../clip.avi", "kind": "video", "width": width,
                   "height": height, "frame_count": 20, "fps": 10.0, "codec": "MJPG"},
        "marks": {"in": 2, "out": 9},
        "frames": [frame(i) for i in V1_FRAMES],
        "removed": [[frame(V1_REMOVED)]],
        "markup": markup_to_dict(v1_markup()),
        "plugin": {"kept": True},
    }
    (folder / "project.json").write_text(json.dumps(document, indent=2) + "\n")
    return document
