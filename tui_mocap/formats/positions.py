"""World positions of every joint (and End Site) as text: JSON, or CSV with one row per
frame and one ``NAME.x``, ``NAME.y``, ``NAME.z`` column per point."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence

import numpy as np


def positions_json(names: Sequence[str], points: np.ndarray) -> str:
    """``{"joints": names, "frames": (frames, points, 3) rounded to 6 decimals}`` on one line.

    >>> positions_json(["hips"], np.array([[[1.0, 2.0, 1 / 3]]]))
    '{"joints": ["hips"], "frames": [[[1.0, 2.0, 0.333333]]]}\\n'
    """
    return json.dumps({"joints": list(names), "frames": np.round(points, 6).tolist()}, ensure_ascii=False) + "\n"


def positions_csv(names: Sequence[str], points: np.ndarray, first_frame: int = 0) -> str:
    """A header, then each frame's number (from ``first_frame``) and its points, shortest
    decimals up to 6.

    >>> print(positions_csv(["hips"], np.array([[[1.0, 2.5, 1 / 3]]]), first_frame=7), end="")
    frame,hips.x,hips.y,hips.z
    7,1,2.5,0.333333
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["frame"] + [f"{n}.{a}" for n in names for a in "xyz"])
    flat = np.round(points.reshape(points.shape[0], -1), 6)
    for number, row in enumerate(flat.tolist(), start=first_frame):
        writer.writerow([number] + [f"{v:.6f}".rstrip("0").rstrip(".") for v in row])
    return buffer.getvalue()
