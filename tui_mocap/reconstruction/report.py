"""What a reconstruction decided, for ``convert`` to print and ``--report FILE.json`` to keep."""

from __future__ import annotations

import numpy as np

from ..annotation.skeleton_definition import SkeletonDefinition
from .options import Reconstruction
from .solved_signs import UNSURE_MARGIN


def reconstruction_report(result: Reconstruction, definition: SkeletonDefinition) -> dict:
    """Scale and how it was found, camera, elevation, and per bone: frames flagged for
    review, frames towards and away from the camera, and how many of its signs are sure."""
    frames = result.positions.shape[0]
    bones = []
    for joint in np.flatnonzero(definition.parents >= 0):
        signs = result.signs[:, joint]
        entry = {"bone": f"{definition.joints[int(definition.parents[joint])].name}->{definition.joints[joint].name}",
                 "flagged_frames": int(result.review[:, joint].sum()),
                 "towards_frames": int((signs > 0).sum()), "away_frames": int((signs < 0).sum())}
        if result.sign_margin is not None:
            margin = result.sign_margin[:, joint]
            entry["sure_share"] = round(float(np.mean(margin >= UNSURE_MARGIN)), 3)
        bones.append(entry)
    return {"frames": frames, "scale": result.scale, "scale_method": result.scale_method,
            "camera": result.camera.describe(), "distance_lengths": result.distance,
            "elevation_degrees": None if result.elevation_degrees is None else round(float(result.elevation_degrees), 2),
            "elevation_method": result.elevation_method, "refined": result.refined, "bones": bones,
            "warnings": list(result.warnings)}


def report_lines(report: dict) -> list[str]:
    """A few lines a person reads after ``convert``.

    >>> report_lines({"frames": 2, "scale": 2.0, "scale_method": "user", "camera": "orthographic",
    ...               "distance_lengths": None, "elevation_degrees": 15.0, "elevation_method": "user",
    ...               "bones": [{"bone": "a->b", "flagged_frames": 1, "towards_frames": 2, "away_frames": 0, "sure_share": 0.5}]})
    ['scale 2 px per unit (user); camera orthographic; elevation 15 deg (user)', 'a->b: 2 towards, 0 away, 50% sure, 1 frame flagged']
    """
    head = f"scale {report['scale']:.4g} px per unit ({report['scale_method']}); camera {report['camera']}"
    if report.get("distance_lengths") is not None:
        head += f"; distance {report['distance_lengths']:.3g} units of length"
    if report.get("elevation_degrees") is not None:
        head += f"; elevation {report['elevation_degrees']:.3g} deg ({report['elevation_method']})"
    if report.get("refined"):
        head += "; refined by least squares"
    lines = [head]
    for bone in report["bones"]:
        sure = f", {100 * bone['sure_share']:.0f}% sure" if "sure_share" in bone else ""
        flagged = bone["flagged_frames"]
        lines.append(f"{bone['bone']}: {bone['towards_frames']} towards, {bone['away_frames']} away{sure}, "
                     f"{flagged} frame{'' if flagged == 1 else 's'} flagged")
    return lines
