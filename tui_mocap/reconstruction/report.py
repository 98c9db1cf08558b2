"""What a reconstruction decided, for ``convert`` to print and ``--report FILE.json`` to keep."""

from __future__ import annotations

import numpy as np

from ..annotation.skeleton_definition import SkeletonDefinition
from .options import Reconstruction
from .priors import BodyModel, facing_known


def reconstruction_report(result: Reconstruction, definition: SkeletonDefinition) -> dict:
    """Scale and how it was found, camera, elevation, and per bone: its length (relative,
    and in pixels), where the length came from and how sure it is, frames flagged for
    review, frames towards and away from the camera, and the share of frames whose depth
    is not doubtful (:attr:`Reconstruction.doubtful`, what the warnings and the 3D check
    flag too)."""
    frames = result.positions.shape[0]
    bones = []
    doubtful = result.doubtful
    for joint in np.flatnonzero(definition.parents >= 0):
        signs = result.signs[:, joint]
        entry = {"bone": f"{definition.joints[int(definition.parents[joint])].name}->{definition.joints[joint].name}",
                 "flagged_frames": int(result.review[:, joint].sum()),
                 "towards_frames": int((signs > 0).sum()), "away_frames": int((signs < 0).sum()),
                 "sure_share": round(float(np.mean(~doubtful[:, joint])), 3)}
        length = result.lengths[joint]
        if np.isfinite(length):
            entry["length"] = round(float(length), 6)
            entry["length_pixels"] = round(float(length * result.scale), 2) if result.distance is None else None
        if result.length_source:
            entry["length_source"] = result.length_source[joint]
        if result.length_confidence is not None and np.isfinite(result.length_confidence[joint]):
            entry["length_sure"] = round(float(result.length_confidence[joint]), 3)
        bones.append(entry)
    return {"frames": frames, "scale": result.scale, "scale_method": result.scale_method,
            "camera": result.camera.describe(), "distance_lengths": result.distance,
            "elevation_degrees": None if result.elevation_degrees is None else round(float(result.elevation_degrees), 2),
            "elevation_method": result.elevation_method, "refined": result.refined,
            "priors": None if result.body_model is None else priors_record(result.body_model, definition.names),
            "bones": bones, "warnings": list(result.warnings)}


def priors_record(model: BodyModel, names: list[str]) -> dict:
    """Which depth priors ran and on what: the pairs of limbs (and where their left came
    from), the hinges faced, the bones held to the midplane, the sibling pairs kept rigid.

    >>> from .priors import body_model
    >>> model = body_model(["pelvis", "hip_a", "knee_a", "hip_b", "knee_b"], np.array([-1, 0, 1, 0, 3]),
    ...                    np.array([0, 0, 1, 0, 1]), np.ones(5))
    >>> record = priors_record(model, ["pelvis", "hip_a", "knee_a", "hip_b", "knee_b"])
    >>> record["pairs"], record["hinge"]["joints"], record["hinge"]["off_because"]
    ([{'left': None, 'right': None, 'pair': ['hip_a', 'hip_b'], 'side_from': 'unknown'}], [], 'no pair of limbs has a known left')
    """
    pairs = []
    for pair in (model.sides.pairs if model.sides is not None else ()):
        a, b = names[pair.left], names[pair.right]
        pairs.append({"left": a if pair.known else None, "right": b if pair.known else None, "pair": [a, b],
                      "side_from": pair.source if pair.known else "unknown"})
    hinge_off = None
    if not facing_known(model):
        hinge_off = "no pair of limbs" if not pairs else "no pair of limbs has a known left"
    return {"pairs": pairs,
            "hinge": {"joints": [] if hinge_off else [names[j] for j in model.hinge_joints.tolist()], "off_because": hinge_off},
            "midplane_bones": [names[j] for j in model.sagittal.tolist()],
            "lateral": len(pairs) >= 2,
            "rigid_sibling_pairs": int(model.rigid_pairs.shape[0])}


def priors_line(priors: dict) -> str:
    """The priors in one line.

    >>> priors_line({"pairs": [{"left": "l_hip", "right": "r_hip", "pair": ["l_hip", "r_hip"], "side_from": "names"}],
    ...              "hinge": {"joints": ["l_knee", "r_knee"], "off_because": None}, "midplane_bones": ["spine"],
    ...              "lateral": False, "rigid_sibling_pairs": 1})
    'depth priors: pairs l_hip / r_hip (left from names); hinges 2; midplane 1 bone; 1 rigid sibling pair'
    """
    pairs = "; ".join(f"{p['pair'][0]} / {p['pair'][1]}" + (f" (left from {p['side_from']})" if p["left"] else " (no side)")
                      for p in priors["pairs"]) or "none"
    hinge = priors["hinge"]
    hinges = f"hinges {len(hinge['joints'])}" if hinge["off_because"] is None else f"hinges off ({hinge['off_because']})"
    bones, rigid = len(priors["midplane_bones"]), priors["rigid_sibling_pairs"]
    return (f"depth priors: pairs {pairs}; {hinges}; midplane {bones} bone{'' if bones == 1 else 's'}"
            + ("; hips and shoulders agree" if priors["lateral"] else "")
            + f"; {rigid} rigid sibling pair{'' if rigid == 1 else 's'}")


def report_lines(report: dict) -> list[str]:
    """A few lines a person reads after ``convert``.

    >>> report_lines({"frames": 2, "scale": 2.0, "scale_method": "user", "camera": "orthographic",
    ...               "distance_lengths": None, "elevation_degrees": 15.0, "elevation_method": "user",
    ...               "bones": [{"bone": "a->b", "flagged_frames": 1, "towards_frames": 2, "away_frames": 0, "sure_share": 0.5,
    ...                          "length": 0.5, "length_pixels": 1.0, "length_source": "marks", "length_sure": 0.95}]})
    ['scale 2 px per unit (user); camera orthographic; elevation 15 deg (user)', 'a->b: length 0.5 (1 px, from the marks, 95% sure); 2 towards, 0 away, 50% sure, 1 frame flagged']
    """
    head = f"scale {report['scale']:.4g} px per unit ({report['scale_method']}); camera {report['camera']}"
    if report.get("distance_lengths") is not None:
        head += f"; distance {report['distance_lengths']:.3g} units of length"
    if report.get("elevation_degrees") is not None:
        head += f"; elevation {report['elevation_degrees']:.3g} deg ({report['elevation_method']})"
    if report.get("refined"):
        head += "; refined by least squares"
    lines = [head] + ([priors_line(report["priors"])] if report.get("priors") else [])
    if report.get("worst_reprojection_frames"):
        lines.append(worst_frames_line(report["worst_reprojection_frames"]))
    for bone in report["bones"]:
        sure = f", {100 * bone['sure_share']:.0f}% sure" if "sure_share" in bone else ""
        flagged = bone["flagged_frames"]
        lines.append(f"{bone['bone']}: {_length_text(bone)}{bone['towards_frames']} towards, {bone['away_frames']} away{sure}, "
                     f"{flagged} frame{'' if flagged == 1 else 's'} flagged")
    return lines


def worst_frames_line(entries: list[dict]) -> str:
    """The frames the reconstruction, projected back, misses most.

    >>> worst_frames_line([{"frame": 12, "row": 4, "mean_error_pixels": 3.21, "max_error_pixels": 9.5, "worst_joint": "hock"}])
    'worst reprojection: frame 12 (mean 3.2 px, hock 9.5 px)'
    """
    return "worst reprojection: " + ", ".join(
        f"frame {entry['frame']} (mean {entry['mean_error_pixels']:.1f} px, {entry['worst_joint']} {entry['max_error_pixels']:.1f} px)"
        for entry in entries)


_SOURCES = {"marks": "from the marks", "template": "the template's", "measured": "measured"}


def _length_text(bone: dict) -> str:
    """``length 0.5 (120 px, from the marks, 95% sure); `` or nothing without a length."""
    if "length" not in bone:
        return ""
    details = [f"{bone['length_pixels']:.4g} px"] if bone.get("length_pixels") is not None else []
    if bone.get("length_source"):
        details.append(_SOURCES.get(bone["length_source"], bone["length_source"]))
    if "length_sure" in bone:
        details.append(f"{100 * bone['length_sure']:.0f}% sure")
    return f"length {bone['length']:.4g}" + (f" ({', '.join(details)})" if details else "") + "; "
