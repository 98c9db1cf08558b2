"""The camera motion as CSV, for other tools (``tui-mocap stabilize VIDEO -o camera.csv``).

One row per source frame. ``frame`` is the 0-based source index. A similarity is written
as ``a, b, tx, ty``: the matrix ``[[a, -b, tx], [b, a, ty], [0, 0, 1]]`` (a scale ``s`` and
roll ``t`` give ``a = s cos t``, ``b = s sin t``); a homography or rotation model as its
nine entries ``h11 .. h33`` row by row. Either maps frame pixels into the pixels of the
shot's first frame. ``inliers`` counts the background points that agree, ``residual`` is
their median misfit in pixels, ``status`` is ``reference``, ``ok``, ``weak`` (fewer than 20
points agree, the frame was fitted from the previous frame or the shot's first frame alone,
or it held still for want of anything to follow) or ``cut`` (a new shot starts here, its
own reference), and ``shot`` numbers the shots from 0.
"""

from __future__ import annotations

import numpy as np

from .camera_motion import STATUS_NAMES, CameraMotion

SIMILARITY_COLUMNS = ("a", "b", "tx", "ty")
MATRIX_COLUMNS = tuple(f"h{r}{c}" for r in range(1, 4) for c in range(1, 4))


def _number(value: float) -> str:
    text = f"{float(value):.9g}"
    return "0" if text in ("-0", "0") else text


def camera_motion_csv(motion: CameraMotion) -> str:
    """CSV text of ``motion``, header first.

    >>> from tui_mocap.stabilize.camera_motion import CameraMotion
    >>> m = CameraMotion(5, np.array([np.eye(3), [[1, -0.5, 3], [0.5, 1, -2], [0, 0, 1]]]), np.array([40, 38]),
    ...                  np.array([0.0, 0.25]), np.array([0, 1], np.int8), np.array([0, 0]), "similarity", (64, 48))
    >>> print(camera_motion_csv(m), end="")
    frame,a,b,tx,ty,inliers,residual,status,shot
    5,1,0,0,0,40,0,reference,0
    6,1,0.5,3,-2,38,0.25,ok,0
    """
    similarity = motion.model == "similarity"
    columns = SIMILARITY_COLUMNS if similarity else MATRIX_COLUMNS
    lines = [",".join(("frame", *columns, "inliers", "residual", "status", "shot"))]
    for offset in range(motion.frame_count):
        matrix = motion.transforms[offset]
        values = (matrix[0, 0], matrix[1, 0], matrix[0, 2], matrix[1, 2]) if similarity else (matrix / matrix[2, 2]).ravel()
        lines.append(",".join((str(motion.start + offset), *map(_number, values), str(int(motion.inliers[offset])),
                               _number(round(float(motion.residual[offset]), 4)), STATUS_NAMES[motion.status[offset]],
                               str(int(motion.segment[offset])))))
    return "\n".join(lines) + "\n"
