"""Detector speed and quality beside the OpenCV baseline, on the shipped held-out set.

``--quick`` evaluates the first 20 held-out images; the full run all of them. Latency is per
640x480 frame with 2 CPU threads, the target being at most 30 ms. The robot's path (the ONNX
Runtime forward pass) is timed beside torch's on the same frames, alternating frame by frame
so that both see the same load.
"""

from __future__ import annotations

import json
import shutil
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

TARGET_MS = 30.0


def _subset(data: Path, images: int, out: Path) -> Path:
    coco = json.loads((data / "annotations.json").read_text(encoding="utf-8"))
    keep = {i["id"] for i in sorted(coco["images"], key=lambda i: i["id"])[:images]}
    coco["images"] = [i for i in coco["images"] if i["id"] in keep]
    coco["annotations"] = [a for a in coco["annotations"] if a["image_id"] in keep]
    out.mkdir(parents=True, exist_ok=True)
    (out / "annotations.json").write_text(json.dumps(coco), encoding="utf-8")
    for info in coco["images"]:
        target = out / info["file_name"]
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(data / info["file_name"], target)
    return out


def _frames(data: Path) -> list:
    import cv2

    coco = json.loads((data / "annotations.json").read_text(encoding="utf-8"))
    paths = [data / i["file_name"] for i in sorted(coco["images"], key=lambda i: i["id"])]
    return [cv2.cvtColor(cv2.imread(str(p)), cv2.COLOR_BGR2RGB) for p in paths]


def backends_ms(data: Path) -> dict[str, float]:
    """Median ms per frame of detect() through each forward pass, frame by frame in turn."""
    from top_app.perception.detector.evaluate import OPERATING_THRESHOLD
    from top_app.perception.detector.infer import Detector

    detectors = {b: Detector(backend=b) for b in ("onnx", "torch")}
    times: dict[str, list[float]] = {b: [] for b in detectors}
    for rgb in _frames(data):
        for backend, detector in detectors.items():
            start = time.perf_counter()
            detector.detect(rgb, OPERATING_THRESHOLD)
            times[backend].append((time.perf_counter() - start) * 1000)
    return {b: round(statistics.median(t), 2) for b, t in times.items()}


def measure(quick: bool = False) -> dict[str, Any]:
    from top_app.perception.detector.heldout import default_heldout, evaluate_both

    data = default_heldout()
    with tempfile.TemporaryDirectory() as tmp:
        if quick:
            data = _subset(data, 20, Path(tmp) / "subset")
        ours, base = evaluate_both(data)
        backends = backends_ms(data)
    classes = ("card", "box", "coin")
    return {
        "ms_per_frame": ours["latency_ms"],
        "map50": round(sum(ours[c]["map50"] for c in classes) / len(classes), 4),
        "map50_per_class": {c: ours[c]["map50"] for c in classes},
        "map50_95_per_class": {c: ours[c]["map50_95"] for c in classes},
        "baseline_ms_per_frame": base["latency_ms"],
        "baseline_map50": round(sum(base[c]["map50"] for c in classes) / len(classes), 4),
        "baseline_map50_per_class": {c: base[c]["map50"] for c in classes},
        "ms_per_frame_by_backend": backends,
        "images": ours["images"],
        "target_ms": TARGET_MS,
        "meets_latency_target": ours["latency_ms"] <= TARGET_MS,
    }
