"""A plug-in detector's output, checked and turned into TOP's detections: a wrong answer is
an error naming the plug-in and what was wrong, not a crash deep in the localisation."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from top_app.perception.detector.infer import Detection
from top_app.plugins.loading import PluginError, instance


class CheckedDetector:
    """The detector plug-in ``ref`` behind the shipped detector's ``detect``."""

    def __init__(self, ref: str) -> None:
        self.ref = ref
        self.plugin = instance("detector", ref)

    def detect(self, rgb: np.ndarray, threshold: float = 0.3) -> list[Detection]:
        found = self.plugin.detect(rgb, threshold)
        if not isinstance(found, Sequence):
            raise PluginError(f"detector {self.ref}: detect returned a {type(found).__name__}")
        h, w = rgb.shape[:2]
        out = [self._one(d, k, h, w) for k, d in enumerate(found)]
        return [d for d in out if d.score >= threshold]

    def _one(self, d: Any, k: int, h: int, w: int) -> Detection:
        def bad(what: str) -> PluginError:
            return PluginError(f"detector {self.ref}: detection {k}: {what}")

        try:
            label, score, box, mask = d.label, float(d.score), tuple(map(float, d.box)), d.mask
        except (AttributeError, TypeError, ValueError) as exc:
            raise bad(f"needs label, score, box (x0, y0, x1, y1) and mask ({exc})") from exc
        if not isinstance(label, str):
            raise bad(f"label {label!r} is not a string")
        if not (0.0 <= score <= 1.0) or len(box) != 4 or not all(map(math.isfinite, box)):
            raise bad(f"score {score} must be in [0, 1] and box {box} four finite pixels")
        mask = np.asarray(mask)
        if mask.shape != (h, w):
            raise bad(f"mask of shape {mask.shape}, the image is {(h, w)}")
        x0, y0, x1, y1 = box
        return Detection(label, score, (x0, y0, x1, y1), mask.astype(bool))
