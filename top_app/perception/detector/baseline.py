"""The classical baseline: colour thresholds and contour shape, the kind of detector one writes
without learning. It is evaluated on the same data as TinyTOP so that the gain is visible.

Card: bright, low-saturation rectangles with an ID-1 aspect ratio. Gelatin box: red
rectangles. Coin: small, round, gold-brown blobs. The score is how well the contour fits the
expected shape.
"""

from __future__ import annotations

import cv2
import numpy as np

from top_app.perception.detector.infer import Detection


def _rect_detections(
    mask: np.ndarray, label: str, aspect: tuple[float, float], min_area: float, max_area: float
) -> list[Detection]:
    found = []
    contours, _ = cv2.findContours(
        mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE
    )
    for contour in contours:
        area = cv2.contourArea(contour)
        if not min_area <= area <= max_area:
            continue
        (_, _), (w, h), _ = cv2.minAreaRect(contour)
        if min(w, h) < 2:
            continue
        ratio = max(w, h) / min(w, h)
        fill = area / max(w * h, 1e-6)
        if not aspect[0] <= ratio <= aspect[1] or fill < 0.7:
            continue
        x, y, bw, bh = cv2.boundingRect(contour)
        instance = np.zeros(mask.shape, np.uint8)
        cv2.drawContours(instance, [contour], -1, 1, -1)
        found.append(Detection(label, float(fill), (x, y, x + bw, y + bh), instance.astype(bool)))
    return found


def _coins(mask: np.ndarray) -> list[Detection]:
    found = []
    contours, _ = cv2.findContours(
        mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE
    )
    for contour in contours:
        area = cv2.contourArea(contour)
        perimeter = cv2.arcLength(contour, True)
        if not 20 <= area <= 3000 or perimeter == 0:
            continue
        circularity = 4 * np.pi * area / perimeter**2
        if circularity < 0.6:
            continue
        x, y, bw, bh = cv2.boundingRect(contour)
        instance = np.zeros(mask.shape, np.uint8)
        cv2.drawContours(instance, [contour], -1, 1, -1)
        found.append(
            Detection(
                "coin", float(min(circularity, 1.0)), (x, y, x + bw, y + bh), instance.astype(bool)
            )
        )
    return found


def detect(rgb: np.ndarray, threshold: float = 0.0) -> list[Detection]:
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    hue, sat, val = hsv[..., 0].astype(int), hsv[..., 1], hsv[..., 2]
    kernel = np.ones((3, 3), np.uint8)
    white = cv2.morphologyEx(
        ((sat < 50) & (val > 170)).astype(np.uint8), cv2.MORPH_CLOSE, kernel, iterations=2
    )
    red = cv2.morphologyEx(
        (((hue < 8) | (hue > 165)) & (sat > 110) & (val > 70)).astype(np.uint8),
        cv2.MORPH_CLOSE,
        kernel,
        iterations=2,
    )
    gold = cv2.morphologyEx(
        ((hue >= 10) & (hue <= 30) & (sat > 70) & (val > 60)).astype(np.uint8),
        cv2.MORPH_OPEN,
        kernel,
    )
    detections = (
        _rect_detections(white, "card", (1.2, 2.2), 60, 60_000)
        + _rect_detections(red, "box", (1.0, 1.6), 100, 80_000)
        + _coins(gold)
    )
    return [d for d in detections if d.score >= threshold]
