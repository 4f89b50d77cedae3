"""Running the trained detector on a camera image: peaks, boxes, masks, per-class NMS.

The forward pass runs through ONNX Runtime (:mod:`onnx_model`) unless ``backend="torch"``;
decoding is numpy, so detecting never imports torch.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import cv2
import numpy as np
from scipy.ndimage import maximum_filter

from top_app.perception.detector import onnx_model
from top_app.robot.object_classes import DETECTOR_CLASSES

#: the model's output stride (the heads are at a quarter of the input's resolution)
STRIDE = 4
MODEL_DIR = Path(__file__).resolve().parents[3] / "models" / "detector"
#: the bin look's: trained on piles too, it knows seed 001's objects; on the tables'
#: hard cases it is worse than the table detector (its model card), so each does its own work
BIN_MODEL_DIR = MODEL_DIR.parent / "detector_bins"
WEIGHTS = "tinytop.pt"
CONFIG = "config.json"
#: the forward pass's threads: fixed, not the machine's core count, because the last bits
#: of a convolution's sums depend on how it is split and a seed must give the same detections
#: on any machine; a user's ``OMP_NUM_THREADS`` wins (the test suite's workers set it to 1)
THREADS = 2


def inference_threads() -> int:
    value = os.environ.get("OMP_NUM_THREADS", "")
    return int(value) if value.isdigit() and int(value) > 0 else THREADS


@dataclass(frozen=True)
class Detection:
    label: str
    score: float
    box: tuple[float, float, float, float]  # x0, y0, x1, y1 in pixels
    mask: np.ndarray  # HxW bool

    @property
    def centre(self) -> tuple[float, float]:
        return ((self.box[0] + self.box[2]) / 2, (self.box[1] + self.box[3]) / 2)


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    x0, y0 = np.maximum(a[0], b[:, 0]), np.maximum(a[1], b[:, 1])
    x1, y1 = np.minimum(a[2], b[:, 2]), np.minimum(a[3], b[:, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    area = (a[2] - a[0]) * (a[3] - a[1]) + (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    return inter / np.maximum(area - inter, 1e-9)


Backend = Literal["onnx", "torch"]


class Detector:
    """Loads ``models/detector/`` (or another folder) and detects cards, boxes and coins."""

    def __init__(
        self, model_dir: Path = MODEL_DIR, threads: int | None = None, backend: Backend = "onnx"
    ) -> None:
        config_path, weights_path = model_dir / CONFIG, model_dir / WEIGHTS
        if not weights_path.is_file():
            raise FileNotFoundError(
                f"no detector weights at {weights_path}: run "
                f"`top train-detector` or restore models/detector/"
            )
        self.config = json.loads(config_path.read_text(encoding="utf-8"))
        self.classes: tuple[str, ...] = tuple(self.config.get("classes", DETECTOR_CLASSES))
        self.backend = backend
        self.weights = weights_path
        threads = threads or inference_threads()
        if backend == "torch":
            self._forward = _TorchForward(self._folded_model, threads)
        else:
            self._forward = onnx_model.load(model_dir, weights_path, threads, self._folded_model)

    def _folded_model(self):
        """TinyTOP with the weights, in eval mode, each batch norm folded into its convolution
        (exact in eval mode, and ~10 % faster)."""
        import torch

        from top_app.perception.detector.model import TinyTOP, fold_batch_norms

        model = TinyTOP(self.config["width"], len(self.classes))
        state = torch.load(self.weights, map_location="cpu", weights_only=True)
        model.load_state_dict(state)
        model.eval()
        fold_batch_norms(model)
        return model

    def raw(self, rgb: np.ndarray) -> dict[str, np.ndarray]:
        """The model's outputs for an HxWx3 uint8 image, padded to multiples of 32."""
        h, w = rgb.shape[:2]
        image = np.zeros((1, 3, h + (-h) % 32, w + (-w) % 32), np.float32)
        image[0, :, :h, :w] = np.moveaxis(rgb, 2, 0)
        image *= np.float32(1 / 255)
        return self._forward(image)

    def detect(
        self, rgb: np.ndarray, threshold: float = 0.3, top_k: int = 30, nms_iou: float = 0.5
    ) -> list[Detection]:
        """Detections above ``threshold``, best first."""
        h, w = rgb.shape[:2]
        return decode(self.raw(rgb), h, w, self.classes, threshold, top_k, nms_iou)


class _TorchForward:
    """The same forward pass through torch (training's path; the bench compares the two)."""

    def __init__(self, build_model, threads: int) -> None:
        import torch

        torch.set_num_threads(threads)
        self.model = build_model()

    def __call__(self, image: np.ndarray) -> dict[str, np.ndarray]:
        import torch

        with torch.inference_mode():
            out = self.model(torch.from_numpy(image))
        return {k: v.numpy() for k, v in out.items()}


def decode(
    out: dict[str, np.ndarray],
    h: int,
    w: int,
    classes: tuple[str, ...],
    threshold: float = 0.3,
    top_k: int = 30,
    nms_iou: float = 0.5,
) -> list[Detection]:
    """Heatmap peaks (3x3 local maxima) above ``threshold`` become boxes; per-class NMS drops
    duplicates; each keeps the pixels of its class inside its box as its mask."""
    logits = np.asarray(out["heatmap"], np.float32)[0]
    heat = 1 / (1 + np.exp(-logits))
    # edges replicated: the same maxima as padding with -inf (an edge cell is in its window)
    peaks = np.where(heat == maximum_filter(heat, size=(1, 3, 3), mode="nearest"), heat, 0)
    flat = peaks.ravel()
    k = min(top_k, flat.size)
    index = np.argpartition(-flat, k - 1)[:k]
    index = index[np.argsort(-flat[index], kind="stable")]
    scores = flat[index]
    keep = scores >= threshold
    scores, index = scores[keep], index[keep]
    _, gh, gw = heat.shape
    cls, rest = index // (gh * gw), index % (gh * gw)
    ys, xs = rest // gw, rest % gw
    size = np.asarray(out["size"], np.float32)[0]
    offset = np.asarray(out["offset"], np.float32)[0]
    boxes = np.zeros((len(scores), 4))
    for k in range(len(scores)):
        y, x = ys[k], xs[k]
        cx, cy = (x + offset[0, y, x]) * STRIDE, (y + offset[1, y, x]) * STRIDE
        bw, bh = np.exp(size[0, y, x]), np.exp(size[1, y, x])
        boxes[k] = [
            max(cx - bw / 2, 0),
            max(cy - bh / 2, 0),
            min(cx + bw / 2, w),
            min(cy + bh / 2, h),
        ]
    chosen: list[int] = []
    for k in range(len(scores)):
        same = [j for j in chosen if cls[j] == cls[k]]
        if same and (_iou(boxes[k], boxes[same]) > nms_iou).any():
            continue
        chosen.append(k)
    mask_logits = np.asarray(out["mask"], np.float32)[0]
    return [
        Detection(
            classes[int(cls[k])],
            float(scores[k]),
            tuple(float(v) for v in boxes[k]),
            _mask(mask_logits, int(cls[k]) + 1, boxes[k], h, w),
        )
        for k in chosen
    ]


def _softmax(logits: np.ndarray) -> np.ndarray:
    """Softmax over the first axis."""
    e = np.exp(logits - logits.max(0, keepdims=True))
    return e / e.sum(0, keepdims=True)


def _mask(logits: np.ndarray, cls: int, box: np.ndarray, h: int, w: int) -> np.ndarray:
    """Pixels inside the (slightly grown) box where the class is the most likely, with the
    stride-4 probabilities upsampled bilinearly so small objects get smooth outlines."""
    x0, y0, x1, y1 = box
    gx, gy = 0.1 * (x1 - x0) + 2, 0.1 * (y1 - y0) + 2
    r0, r1 = int(max(y0 - gy, 0)), int(min(y1 + gy, h))
    c0, c1 = int(max(x0 - gx, 0)), int(min(x1 + gx, w))
    mask = np.zeros((h, w), bool)
    if r1 <= r0 or c1 <= c0:
        return mask
    s0, s1 = r0 // STRIDE, min(-(-r1 // STRIDE) + 1, logits.shape[1])
    t0, t1 = c0 // STRIDE, min(-(-c1 // STRIDE) + 1, logits.shape[2])
    probs = np.ascontiguousarray(np.moveaxis(_softmax(logits[:, s0:s1, t0:t1]), 0, 2))
    # half-pixel centres, edges clamped: torch's bilinear interpolate, align_corners=False
    size = ((t1 - t0) * STRIDE, (s1 - s0) * STRIDE)
    up = cv2.resize(probs, size, interpolation=cv2.INTER_LINEAR).reshape(size[1], size[0], -1)
    ys = np.arange(r0, r1) - s0 * STRIDE  # upsampled pixel j sits at cell (j + 0.5) / 4 - 0.5
    xs = np.arange(c0, c1) - t0 * STRIDE
    ys = np.clip(ys, 0, up.shape[0] - 1)
    xs = np.clip(xs, 0, up.shape[1] - 1)
    labels = up.argmax(2)[np.ix_(ys, xs)]
    mask[r0:r1, c0:c1] = labels == cls
    if not mask.any():  # a tiny object whose cells fell outside: fall back to its box
        mask[int(y0) : int(np.ceil(y1)), int(x0) : int(np.ceil(x1))] = True
    return mask
