"""Detector evaluation with pycocotools (the reference COCO implementation): mAP@0.5 and
mAP@0.5:0.95 per class, the centre error in millimetres at the object's distance, and the
latency per frame, for TinyTOP and the OpenCV baseline on the same images."""

from __future__ import annotations

import contextlib
import io
import json
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

from top_app.perception.detector.infer import Detection

DetectFn = Callable[[np.ndarray], list[Detection]]


def image_path(data: Path, file_name: str) -> Path:
    """COCO file names are relative to the data set folder, or to its ``images/`` folder."""
    direct = data / file_name
    return direct if direct.is_file() else data / "images" / file_name


def _quiet(fn: Callable[[], Any]) -> Any:
    with contextlib.redirect_stdout(io.StringIO()):
        return fn()


def _per_class(coco_eval: COCOeval, cat_ids: list[int]) -> dict[int, tuple[float, float]]:
    precision = coco_eval.eval["precision"]  # [IoU, recall, class, area, maxDets]
    out = {}
    for k, cat in enumerate(cat_ids):
        p = precision[:, :, k, 0, -1]
        valid50, valid = p[0][p[0] > -1], p[p > -1]
        out[cat] = (
            float(valid50.mean()) if valid50.size else float("nan"),
            float(valid.mean()) if valid.size else float("nan"),
        )
    return out


def evaluate(detect: DetectFn, data: Path, fx: float = 537.5) -> dict[str, Any]:
    """Run ``detect`` on every image of ``data`` and score it against the labels."""
    gt = _quiet(lambda: COCO(str(data / "annotations.json")))
    names = {c["id"]: c["name"] for c in gt.loadCats(gt.getCatIds())}
    by_name = {v: k for k, v in names.items()}
    results, latencies, errors = [], [], {n: [] for n in names.values()}
    for image_id in sorted(gt.getImgIds()):
        info = gt.loadImgs(image_id)[0]
        rgb = cv2.cvtColor(cv2.imread(str(image_path(data, info["file_name"]))), cv2.COLOR_BGR2RGB)
        scale = info["width"] / 640.0
        start = time.perf_counter()
        detections = detect(rgb)
        latencies.append((time.perf_counter() - start) * 1000)
        for d in detections:
            x0, y0, x1, y1 = d.box
            rle = mask_utils.encode(np.asfortranarray(d.mask.astype(np.uint8)))
            rle["counts"] = rle["counts"].decode()
            results.append(
                {
                    "image_id": image_id,
                    "category_id": by_name[d.label],
                    "bbox": [x0, y0, x1 - x0, y1 - y0],
                    "score": d.score,
                    "segmentation": rle,
                }
            )
        for ann in gt.loadAnns(gt.getAnnIds(imgIds=image_id, iscrowd=False)):
            label = names[ann["category_id"]]
            x, y, w, h = ann["bbox"]
            same = [d for d in detections if d.label == label]
            best = max(same, key=lambda d: _box_iou(d.box, (x, y, x + w, y + h)), default=None)
            if best is None or _box_iou(best.box, (x, y, x + w, y + h)) < 0.5:
                continue
            pixels = float(np.hypot(best.centre[0] - (x + w / 2), best.centre[1] - (y + h / 2)))
            distance = ann.get("distance_m", 1.0)
            errors[label].append(pixels * distance / (fx * scale) * 1000)
    report: dict[str, Any] = {}
    for iou_type in ("bbox", "segm"):
        if results:
            dt = _quiet(lambda: gt.loadRes(results))
            ev = COCOeval(gt, dt, iou_type)
            _quiet(lambda ev=ev: (ev.evaluate(), ev.accumulate()))
            scores = _per_class(ev, sorted(names))
        else:
            scores = {cat: (0.0, 0.0) for cat in names}
        for cat, (ap50, ap) in scores.items():
            entry = report.setdefault(names[cat], {})
            prefix = "" if iou_type == "bbox" else "mask_"
            entry[f"{prefix}map50"] = round(ap50, 4)
            entry[f"{prefix}map50_95"] = round(ap, 4)
    for label, errs in errors.items():
        report[label]["center_error_mm"] = round(statistics.median(errs), 2) if errs else None
        report[label]["instances_matched"] = len(errs)
    report["latency_ms"] = round(statistics.median(latencies), 2) if latencies else None
    report["images"] = len(latencies)
    return report


def _box_iou(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[2], b[2]), min(a[3], b[3])
    inter = max(0.0, x1 - x0) * max(0.0, y1 - y0)
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def write_json(path: Path, detector: dict[str, Any], baseline: dict[str, Any]) -> None:
    path.write_text(
        json.dumps({"detector": detector, "baseline": baseline}, indent=2) + "\n", encoding="utf-8"
    )
