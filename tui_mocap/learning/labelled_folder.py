"""Pre-labelling a DeepLabCut labelled-data folder: learn from the rows that have labels,
predict the rows whose cells are all empty (and, when asked, every image of a folder),
and write DeepLabCut's CSV with the labelled rows kept as they were."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from ..formats.dlc_csv import Labels, format_dlc_csv, read_dlc_csv
from .learners import LearntModel, chosen_method, predict_any, train_any
from .model import LearningError, Progress, no_progress, least_sure

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


@dataclass
class FolderResult:
    labels: Labels
    points: np.ndarray  # (rows, parts, 2) the labels as read, predictions where a row had none
    likelihood: np.ndarray  # (rows, parts) 1 for the labels, the confidence for predictions
    index: list[str]
    predicted_rows: list[int]
    warnings: list[str] = field(default_factory=list)
    model: LearntModel | None = None


def image_path(csv_path: Path, index: str) -> Path | None:
    """Where a row's image is, as DeepLabCut lays it out: the index relative to the
    project (two folders above the CSV), else the file of that name beside the CSV."""
    relative = Path(index.replace("\\", "/"))
    for candidate in (csv_path.parent.parent.parent / relative, csv_path.parent / relative.name):
        if candidate.is_file():
            return candidate
    return None


def read_image(path: Path) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise LearningError(f"{path}: not an image OpenCV can read")
    return image


def prelabel_folder(csv_path: str | Path, images_dir: str | Path | None = None, progress: Progress = no_progress,
                    method: str = "auto") -> FolderResult:
    """Learn from ``csv_path``'s labelled rows and predict the others (and every image in
    ``images_dir`` the CSV does not name), with the learner ``method`` names."""
    csv_path = Path(csv_path)
    method = chosen_method(method)  # before any image is read: a missing learner is told at once
    labels = read_dlc_csv(csv_path)
    warnings: list[str] = []
    paths: list[Path | None] = []
    for row, index in enumerate(labels.index):
        found = image_path(csv_path, index)
        if found is None:
            line = labels.frame_lines[row] if row < len(labels.frame_lines) else 0
            warnings.append(f"{csv_path}:{line}: no image {index!r} (looked two folders above the CSV and beside it): row skipped")
        paths.append(found)
    points, index = labels.points.copy(), list(labels.index)
    if images_dir is not None:
        named = {p.resolve() for p in paths if p is not None}
        extra = sorted(p for p in Path(images_dir).iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.resolve() not in named)
        for path in extra:
            paths.append(path)
            index.append(str(path.name))
        points = np.concatenate([points, np.full((len(extra),) + points.shape[1:], np.nan)])
    labelled = np.isfinite(points).all(axis=-1).any(axis=1)
    usable = np.array([p is not None for p in paths])
    if not (~labelled & usable).any():  # before minutes of learning for nothing
        more = "" if images_dir is not None else ", or give --images DIR to predict a folder's images"
        raise LearningError(f"every row with an image has labels: nothing to predict (add rows with empty cells{more})")
    train_rows = np.flatnonzero(labelled & usable)
    images = []
    for row in train_rows:
        images.append(_read_located(csv_path, labels, row, paths[row]))
    progress(0.0, "learning")
    share = 0.3 if method == "patches" else 0.8
    model = train_any(labels.bodyparts, None, images, points[train_rows],
                      lambda fraction, what: progress(share * fraction, what), method)
    likelihood = np.where(np.isfinite(points).all(axis=-1), 1.0, np.nan)
    predict_rows = [int(r) for r in np.flatnonzero(~labelled & usable)]
    done = []
    for n, row in enumerate(predict_rows):
        try:
            found = predict_any(model, read_image(paths[row]))
        except LearningError as error:
            warnings.append(f"{index[row]}: {error}: row skipped")
            continue
        points[row], likelihood[row] = found.points, found.confidence
        done.append(row)
        progress(share + (1.0 - share) * (n + 1) / max(len(predict_rows), 1), "predicting")
    return FolderResult(labels, points, likelihood, index, done, warnings, model)


def _read_located(csv_path: Path, labels: Labels, row: int, path: Path) -> np.ndarray:
    try:
        return read_image(path)
    except LearningError as error:
        line = labels.frame_lines[row] if row < len(labels.frame_lines) else 0
        raise LearningError(f"{csv_path}:{line}: {error}") from None


def format_result(result: FolderResult, scorer: str | None = None) -> str:
    """The DeepLabCut CSV of a result: x, y, likelihood for each part."""
    return format_dlc_csv(result.labels.bodyparts, result.points, np.nan_to_num(result.likelihood, nan=0.0),
                          result.index, scorer or result.labels.scorer or "tui-mocap")


def least_sure_rows(result: FolderResult, count: int) -> list[tuple[str, float]]:
    """The predicted rows to label next (least sure first) and their weakest confidence."""
    if not result.predicted_rows:
        return []
    rows = np.array(result.predicted_rows)
    confidence = result.likelihood[rows]
    order = least_sure(confidence, count)
    return [(result.index[rows[o]], float(confidence[o].min())) for o in order]
