"""Training targets at stride 4: class heatmaps with Gaussian peaks at instance centres, the
size and sub-cell offset at each centre, and a semantic mask; COCO "ignore" instances
(iscrowd) are excluded from every loss instead of being taught as background."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from top_app.perception.detector.model import STRIDE

IGNORE = 255


@dataclass
class Instance:
    category: int  # 0-based class index
    box: np.ndarray  # x0, y0, x1, y1 in pixels
    mask: np.ndarray  # HxW bool
    ignore: bool


@dataclass
class Targets:
    heatmap: np.ndarray  # (C, h, w) float32
    heat_weight: np.ndarray  # (h, w) float32: 0 inside ignored instances
    semantic: np.ndarray  # (h, w) uint8: 0 background, 1.. classes, 255 ignore
    centres: np.ndarray  # (N, 2) int cell coordinates (x, y)
    sizes: np.ndarray  # (N, 2) log of (w, h) in pixels
    offsets: np.ndarray  # (N, 2) sub-cell offsets


def gaussian_sigma(w: float, h: float) -> float:
    """Peak width in cells grows with the object, never below one cell for a coin."""
    return max(0.8, min(w, h) / STRIDE / 6.0)


def make_targets(instances: list[Instance], height: int, width: int, classes: int) -> Targets:
    gh, gw = height // STRIDE, width // STRIDE
    heat = np.zeros((classes, gh, gw), np.float32)
    weight = np.ones((gh, gw), np.float32)
    semantic = np.zeros((gh, gw), np.uint8)
    ys, xs = np.mgrid[0:gh, 0:gw]
    centres, sizes, offsets = [], [], []
    # paint larger instances first so a card lying on the box keeps its own pixels
    order = sorted(instances, key=lambda i: -float(i.mask.sum()))
    for inst in order:
        small = inst.mask[STRIDE // 2 :: STRIDE, STRIDE // 2 :: STRIDE][:gh, :gw]
        x0, y0, x1, y1 = inst.box
        if inst.ignore:
            cx0, cy0 = int(x0 // STRIDE), int(y0 // STRIDE)
            cx1, cy1 = int(np.ceil(x1 / STRIDE)), int(np.ceil(y1 / STRIDE))
            weight[cy0 : cy1 + 1, cx0 : cx1 + 1] = 0.0
            semantic[small] = IGNORE
            continue
        semantic[small] = inst.category + 1
        cx, cy = (x0 + x1) / 2 / STRIDE, (y0 + y1) / 2 / STRIDE
        ix, iy = min(int(cx), gw - 1), min(int(cy), gh - 1)
        sigma = gaussian_sigma(x1 - x0, y1 - y0)
        g = np.exp(-((xs - ix) ** 2 + (ys - iy) ** 2) / (2 * sigma**2))
        heat[inst.category] = np.maximum(heat[inst.category], g)
        heat[inst.category, iy, ix] = 1.0
        centres.append((ix, iy))
        sizes.append((np.log(max(x1 - x0, 1.0)), np.log(max(y1 - y0, 1.0))))
        offsets.append((cx - ix, cy - iy))
    return Targets(
        heat,
        weight,
        semantic,
        np.array(centres, np.int64).reshape(-1, 2),
        np.array(sizes, np.float32).reshape(-1, 2),
        np.array(offsets, np.float32).reshape(-1, 2),
    )
