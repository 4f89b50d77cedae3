"""What a real RGB sensor adds to a clean render: exposure, white balance, blur, grain, JPEG.

Why: TinyRenderer's images are noiseless and perfectly sharp; a detector trained only on them
learns edges no Xtion-class camera delivers. Every parameter is drawn from the image's own
generator and returned, so an image's noise is reproducible and recorded.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np


def sample_noise(rng: np.random.Generator) -> dict[str, Any]:
    """Noise parameters for one image."""
    return {
        "contrast": float(rng.uniform(0.8, 1.2)),
        "brightness": float(rng.uniform(-20, 20)),
        "gains": [float(g) for g in rng.uniform(0.92, 1.08, 3)],
        "gamma": float(rng.uniform(0.85, 1.15)),
        "blur_sigma": float(rng.uniform(0.3, 1.1)) if rng.random() < 0.4 else 0.0,
        "noise_sigma": float(rng.uniform(0.0, 6.0)),
        "jpeg_quality": int(rng.integers(35, 92)) if rng.random() < 0.5 else None,
        "noise_seed": int(rng.integers(2**31)),
    }


def apply_noise(rgb: np.ndarray, params: dict[str, Any]) -> np.ndarray:
    """The noisy RGB uint8 image for a clean one."""
    img = rgb.astype(np.float32) / 255.0
    img = np.power(np.clip(img, 0, 1), params["gamma"]) * 255.0
    img = (img - 128.0) * params["contrast"] + 128.0 + params["brightness"]
    img *= np.asarray(params["gains"], np.float32)
    if params["blur_sigma"] > 0:
        img = cv2.GaussianBlur(img, (0, 0), params["blur_sigma"])
    if params["noise_sigma"] > 0:
        grain = np.random.default_rng(params["noise_seed"]).standard_normal(img.shape)
        img += grain.astype(np.float32) * params["noise_sigma"]
    out = np.clip(np.round(img), 0, 255).astype(np.uint8)
    if params["jpeg_quality"] is not None:
        bgr = cv2.cvtColor(out, cv2.COLOR_RGB2BGR)
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, params["jpeg_quality"]])
        if not ok:
            raise RuntimeError("JPEG encoding failed")
        out = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    return out
