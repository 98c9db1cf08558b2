"""A learnt model kept in the project's ``cache/prelabel_network.npz`` (or
``prelabel_patches.npz``: one file per learner), signed by what it learnt
from (the learner, the part names, the tree, the labels and the frames' pixels): a second run
on the same labels reuses it instead of learning again; any change to them reads as no model
(but a network can still start from it). Either learner's model is stored as named arrays
(a network's weights with its architecture's numbers), never pickled."""

from __future__ import annotations

import hashlib
import io
import zipfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..atomic import atomic_write_bytes
from .exemplars import ExemplarSet
from .learners import LearntModel
from .locate import BodyTemplates
from .model import PartModel
from .network.state import Architecture, NetworkModel
from .spatial import SpatialModel

FORMAT = "tui-mocap prelabel model 7"  # bumped when the learner's model changes, so old ones read as absent


WEIGHT = "weight:"  # the prefix of a network's weight arrays among the file's names


def training_signature(names: Sequence[str], parents: np.ndarray | None, images: Sequence[np.ndarray],
                       points: np.ndarray, method: str = "patches") -> str:
    """A hash of everything a model learns from, and of the learner.

    >>> a = training_signature(["a", "b"], None, [np.zeros((2, 2), np.uint8)], np.zeros((1, 2, 2)))
    >>> a == training_signature(["a", "b"], None, [np.ones((2, 2), np.uint8)], np.zeros((1, 2, 2)))
    False
    >>> a == training_signature(["a", "b"], None, [np.zeros((2, 2), np.uint8)], np.zeros((1, 2, 2)), "network")
    False
    """
    digest = hashlib.sha1(FORMAT.encode("utf-8"))
    digest.update(method.encode("utf-8"))
    digest.update("\n".join(names).encode("utf-8"))
    digest.update(b"no tree" if parents is None else np.ascontiguousarray(parents, np.int64).tobytes())
    digest.update(np.ascontiguousarray(points, np.float64).tobytes())
    for image in images:
        digest.update(str(image.shape).encode("ascii"))
        digest.update(np.ascontiguousarray(image).tobytes())
    return digest.hexdigest()


def spatial_arrays(spatial: SpatialModel) -> dict[str, np.ndarray]:
    return {"parents": spatial.parents, "length": spatial.length, "spread": spatial.spread, "partners": spatial.partners,
            "axis": np.array(spatial.axis if spatial.axis is not None else (-1, -1)), "side_sign": spatial.side_sign,
            "heading": np.array(spatial.heading), "offset_mean": spatial.offset_mean,
            "offset_precision": spatial.offset_precision}


def spatial_from_arrays(arrays: dict[str, np.ndarray]) -> SpatialModel:
    axis = tuple(int(a) for a in arrays["axis"])
    heading = tuple(int(h) for h in arrays["heading"])
    return SpatialModel(arrays["parents"], arrays["length"], arrays["spread"], arrays["partners"],
                        None if axis == (-1, -1) else (axis[0], axis[1]), arrays["side_sign"],
                        (heading[0], heading[1]), arrays["offset_mean"], arrays["offset_precision"])


def model_arrays(model: LearntModel) -> dict[str, np.ndarray]:
    """The model as named arrays (no pickled objects, so a cache file cannot run code)."""
    common = {"names": np.array(model.names), "size": np.array(model.size), "frame_shape": np.array(model.frame_shape),
              "frames_learnt": np.array(model.frames_learnt), "seconds": np.array(model.seconds),
              **spatial_arrays(model.spatial)}
    if isinstance(model, NetworkModel):
        return {"kind": np.array("network"), **common, "architecture": model.architecture.as_array(),
                "scale": np.array(model.scale), "steps": np.array(model.steps),
                "warm_started": np.array(model.warm_started),
                **{WEIGHT + name: value for name, value in model.weights.items()}}
    exemplars = model.exemplars
    arrays = {"kind": np.array("patches"), **common, "unary_weight": np.array(model.unary_weight),
              "scale": np.array(exemplars.scale), "halves": np.array(exemplars.halves), "crop": np.array(exemplars.crop),
              "origin": exemplars.origin, "windows": exemplars.windows,
              "body_templates": model.body.templates, "body_scale": np.array(model.body.scale)}
    for part, patches in enumerate(exemplars.patches):
        arrays[f"patches_{part}"] = patches
    for part, patches in enumerate(exemplars.confusers or []):
        arrays[f"confusers_{part}"] = patches
    return arrays


def model_from_arrays(arrays: dict[str, np.ndarray]) -> LearntModel:
    names = [str(name) for name in arrays["names"]]
    spatial = spatial_from_arrays(arrays)
    height, width = (int(v) for v in arrays["frame_shape"])
    if str(arrays.get("kind", "patches")) == "network":
        weights = {key[len(WEIGHT):]: value for key, value in arrays.items() if key.startswith(WEIGHT)}
        return NetworkModel(names, Architecture.from_array(arrays["architecture"]), weights, spatial,
                            float(arrays["scale"]), float(arrays["size"]), (height, width), int(arrays["frames_learnt"]),
                            float(arrays["seconds"]), int(arrays["steps"]), bool(arrays["warm_started"]))
    patches = [arrays[f"patches_{part}"] for part in range(len(names))]
    confusers = [arrays[f"confusers_{part}"] for part in range(len(names))] if "confusers_0" in arrays else None
    crop_height, crop_width = (int(v) for v in arrays["crop"])
    exemplars = ExemplarSet(patches, float(arrays["scale"]), arrays["halves"], (crop_height, crop_width), arrays["origin"],
                            arrays["windows"], confusers)
    body = BodyTemplates(arrays["body_templates"], float(arrays["body_scale"]))
    return PartModel(names, exemplars, body, spatial, float(arrays["size"]), (height, width),
                     int(arrays["frames_learnt"]), float(arrays["seconds"]), float(arrays["unary_weight"]))


def cache_file(method: str) -> str:
    """The cache's file of a learner's model: one each, so that the quick patch learner
    never takes the place of a network that took minutes to learn.

    >>> cache_file("network"), cache_file("patches")
    ('prelabel_network.npz', 'prelabel_patches.npz')
    """
    return f"prelabel_{method}.npz"


def write_model(folder: Path, signature: str, model: LearntModel) -> None:
    """Store ``model`` in its learner's file in ``folder`` with the signature of what it learnt from."""
    buffer = io.BytesIO()
    np.savez(buffer, signature=np.array(signature), **model_arrays(model))
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(folder / cache_file("network" if isinstance(model, NetworkModel) else "patches"), buffer.getvalue())


def read_model(folder: Path, signature: str | None, method: str = "network") -> LearntModel | None:
    """``method``'s stored model when it learnt from what ``signature`` names (any with
    None: a network to start from); None when there is none, it learnt from something else,
    or the file is unreadable."""
    try:
        with np.load(folder / cache_file(method), allow_pickle=False) as archive:
            if signature is not None and str(archive["signature"]) != signature:
                return None
            return model_from_arrays({key: archive[key] for key in archive.files})
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):
        return None
