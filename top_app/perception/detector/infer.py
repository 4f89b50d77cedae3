"""Running the trained detector on a camera image: peaks, boxes, masks, per-class NMS."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F
from torch.nn.utils.fusion import fuse_conv_bn_eval

from top_app.perception.detector.model import CLASSES, STRIDE, TinyTOP

MODEL_DIR = Path(__file__).resolve().parents[3] / "models" / "detector"
#: the bin look's: trained on piles too, it knows seed 001's objects; on the tables'
#: hard cases it is worse than the table detector (its model card), so each does its own work
BIN_MODEL_DIR = MODEL_DIR.parent / "detector_bins"
WEIGHTS = "tinytop.pt"
CONFIG = "config.json"
#: torch's threads for inference: fixed, not the machine's core count, because the last bits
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


def fold_batch_norms(module: nn.Module) -> None:
    """Replace every Conv2d-then-BatchNorm2d pair of a Sequential with one convolution."""
    for child in module.children():
        fold_batch_norms(child)
    if isinstance(module, nn.Sequential):
        for k in range(len(module) - 1):
            conv, bn = module[k], module[k + 1]
            if isinstance(conv, nn.Conv2d) and isinstance(bn, nn.BatchNorm2d):
                module[k] = fuse_conv_bn_eval(conv, bn)
                module[k + 1] = nn.Identity()


class Detector:
    """Loads ``models/detector/`` (or another folder) and detects cards, boxes and coins."""

    def __init__(self, model_dir: Path = MODEL_DIR, threads: int | None = None) -> None:
        config_path, weights_path = model_dir / CONFIG, model_dir / WEIGHTS
        if not weights_path.is_file():
            raise FileNotFoundError(
                f"no detector weights at {weights_path}: run "
                f"`top train-detector` or restore models/detector/"
            )
        self.config = json.loads(config_path.read_text(encoding="utf-8"))
        self.classes: tuple[str, ...] = tuple(self.config.get("classes", CLASSES))
        self.model = TinyTOP(self.config["width"], len(self.classes))
        state = torch.load(weights_path, map_location="cpu", weights_only=True)
        self.model.load_state_dict(state)
        self.model.eval()
        # Folding each batch norm into its convolution is exact in eval mode and saves ~10 %.
        fold_batch_norms(self.model)
        torch.set_num_threads(threads or inference_threads())

    @torch.inference_mode()
    def raw(self, rgb: np.ndarray) -> dict[str, torch.Tensor]:
        # contiguous(): a permuted HWC image is channels-last in memory, 30 % slower here.
        image = torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1)[None]
        image = image.float().contiguous() / 255
        h, w = image.shape[-2:]
        ph, pw = (-h) % 32, (-w) % 32
        if ph or pw:
            image = F.pad(image, (0, pw, 0, ph))
        return self.model(image)

    def detect(
        self, rgb: np.ndarray, threshold: float = 0.3, top_k: int = 30, nms_iou: float = 0.5
    ) -> list[Detection]:
        """Detections above ``threshold``, best first."""
        h, w = rgb.shape[:2]
        return decode(self.raw(rgb), h, w, self.classes, threshold, top_k, nms_iou)


def decode(
    out: dict[str, torch.Tensor],
    h: int,
    w: int,
    classes: tuple[str, ...],
    threshold: float = 0.3,
    top_k: int = 30,
    nms_iou: float = 0.5,
) -> list[Detection]:
    """Heatmap peaks (3x3 local maxima) above ``threshold`` become boxes; per-class NMS drops
    duplicates; each keeps the pixels of its class inside its box as its mask."""
    heat = torch.sigmoid(out["heatmap"][0])
    peaks = heat * (heat == F.max_pool2d(heat[None], 3, 1, 1)[0])
    scores, index = peaks.flatten().topk(min(top_k, peaks.numel()))
    keep = scores >= threshold
    scores, index = scores[keep].numpy(), index[keep].numpy()
    _, gh, gw = heat.shape
    cls, rest = index // (gh * gw), index % (gh * gw)
    ys, xs = rest // gw, rest % gw
    size = out["size"][0].numpy()
    offset = out["offset"][0].numpy()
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
    probs = torch.softmax(out["mask"][0], 0)
    return [
        Detection(
            classes[int(cls[k])],
            float(scores[k]),
            tuple(float(v) for v in boxes[k]),
            _mask(probs, int(cls[k]) + 1, boxes[k], h, w),
        )
        for k in chosen
    ]


def _mask(probs: torch.Tensor, cls: int, box: np.ndarray, h: int, w: int) -> np.ndarray:
    """Pixels inside the (slightly grown) box where the class is the most likely, with the
    stride-4 probabilities upsampled bilinearly so small objects get smooth outlines."""
    x0, y0, x1, y1 = box
    gx, gy = 0.1 * (x1 - x0) + 2, 0.1 * (y1 - y0) + 2
    r0, r1 = int(max(y0 - gy, 0)), int(min(y1 + gy, h))
    c0, c1 = int(max(x0 - gx, 0)), int(min(x1 + gx, w))
    mask = np.zeros((h, w), bool)
    if r1 <= r0 or c1 <= c0:
        return mask
    s0, s1 = r0 // STRIDE, min(-(-r1 // STRIDE) + 1, probs.shape[1])
    t0, t1 = c0 // STRIDE, min(-(-c1 // STRIDE) + 1, probs.shape[2])
    patch = probs[:, s0:s1, t0:t1]
    up = F.interpolate(patch[None], scale_factor=STRIDE, mode="bilinear", align_corners=False)[0]
    ys = np.arange(r0, r1) - s0 * STRIDE  # upsampled pixel j sits at cell (j + 0.5) / 4 - 0.5
    xs = np.arange(c0, c1) - t0 * STRIDE
    ys = np.clip(ys, 0, up.shape[1] - 1)
    xs = np.clip(xs, 0, up.shape[2] - 1)
    labels = up.argmax(0).numpy()[np.ix_(ys, xs)]
    mask[r0:r1, c0:c1] = labels == cls
    if not mask.any():  # a tiny object whose cells fell outside: fall back to its box
        mask[int(y0) : int(np.ceil(y1)), int(x0) : int(np.ceil(x1))] = True
    return mask
