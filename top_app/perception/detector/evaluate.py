"""Detector evaluation with pycocotools (the reference COCO implementation): mAP@0.5 and
mAP@0.5:0.95 per class, the centre error in millimetres at the object's distance, and the
latency per frame, for TinyTOP and the OpenCV baseline on the same images.

mAP ranks every detection down to ``COCO_SCORE_THRESHOLD`` (the COCO protocol, as torchvision
and detectron2 evaluate): a higher cut would truncate the precision-recall curve and measure
the cut, not the detector. What the robot gets is a separate figure: precision, recall and
centre error at the find worker's ``operating_threshold``."""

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

COCO_SCORE_THRESHOLD = 0.05
COCO_MAX_DETECTIONS = 100
OPERATING_THRESHOLD = 0.5  # the missions' default ``detection_threshold``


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


def evaluate(
    detect: DetectFn,
    data: Path,
    fx: float = 537.5,
    operating_threshold: float = OPERATING_THRESHOLD,
    timed: DetectFn | None = None,
) -> dict[str, Any]:
    """Run ``detect`` on every image of ``data`` and score it against the labels. The latency
    is that of ``timed`` (the call the robot makes, at its threshold) when given, else of
    ``detect``."""
    gt = _quiet(lambda: COCO(str(data / "annotations.json")))
    names = {c["id"]: c["name"] for c in gt.loadCats(gt.getCatIds())}
    by_name = {v: k for k, v in names.items()}
    results, latencies = [], []
    point = {n: _OperatingPoint() for n in names.values()}
    for image_id in sorted(gt.getImgIds()):
        info = gt.loadImgs(image_id)[0]
        rgb = cv2.cvtColor(cv2.imread(str(image_path(data, info["file_name"]))), cv2.COLOR_BGR2RGB)
        scale = info["width"] / 640.0
        start = time.perf_counter()
        detections = detect(rgb)
        if timed is not None:
            start = time.perf_counter()
            timed(rgb)
        latencies.append((time.perf_counter() - start) * 1000)
        for d in detections:
            if d.label not in by_name:  # a class this set has no labels of (older sets)
                continue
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
        kept = [d for d in detections if d.score >= operating_threshold]
        anns = gt.loadAnns(gt.getAnnIds(imgIds=image_id, iscrowd=False))
        for label, stats in point.items():
            stats.add(
                [d for d in kept if d.label == label],
                [a for a in anns if names[a["category_id"]] == label],
                fx * scale,
            )
    report: dict[str, Any] = {}
    for iou_type in ("bbox", "segm"):
        if results:
            dt = _quiet(lambda: gt.loadRes(results))
            ev = COCOeval(gt, dt, iou_type)
            ev.params.maxDets = [1, 10, COCO_MAX_DETECTIONS]
            _quiet(lambda ev=ev: (ev.evaluate(), ev.accumulate()))
            scores = _per_class(ev, sorted(names))
        else:
            scores = {cat: (0.0, 0.0) for cat in names}
        for cat, (ap50, ap) in scores.items():
            entry = report.setdefault(names[cat], {})
            prefix = "" if iou_type == "bbox" else "mask_"
            entry[f"{prefix}map50"] = round(ap50, 4)
            entry[f"{prefix}map50_95"] = round(ap, 4)
    for label, stats in point.items():
        report[label].update(stats.summary())
    report["operating_threshold"] = operating_threshold
    report["latency_ms"] = round(statistics.median(latencies), 2) if latencies else None
    report["images"] = len(latencies)
    return report


class _OperatingPoint:
    """Greedy one-to-one matching at IoU 0.5 of the detections the robot would act on."""

    def __init__(self) -> None:
        self.detections = self.instances = self.matched = 0
        self.errors_mm: list[float] = []

    def add(self, detections: list[Detection], anns: list[dict[str, Any]], fx: float) -> None:
        self.detections += len(detections)
        self.instances += len(anns)
        free = list(anns)
        for d in sorted(detections, key=lambda d: -d.score):
            boxes = [
                (
                    a["bbox"][0],
                    a["bbox"][1],
                    a["bbox"][0] + a["bbox"][2],
                    a["bbox"][1] + a["bbox"][3],
                )
                for a in free
            ]
            ious = [_box_iou(d.box, b) for b in boxes]
            if not ious or max(ious) < 0.5:
                continue
            k = int(np.argmax(ious))
            x0, y0, x1, y1 = boxes[k]
            pixels = float(np.hypot(d.centre[0] - (x0 + x1) / 2, d.centre[1] - (y0 + y1) / 2))
            self.errors_mm.append(pixels * free[k].get("distance_m", 1.0) / fx * 1000)
            self.matched += 1
            free.pop(k)

    def summary(self) -> dict[str, Any]:
        return {
            "center_error_mm": round(statistics.median(self.errors_mm), 2)
            if self.errors_mm
            else None,
            "instances_matched": self.matched,
            "recall": round(self.matched / self.instances, 4) if self.instances else None,
            "precision": round(self.matched / self.detections, 4) if self.detections else None,
        }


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
