"""Synthetic training and heldout data for TOP's detector (card, gelatin box, coin).

Why: the thesis's Mask R-CNN, fine-tuned on 120 photos, missed a card behind a spam can, took
the gelatin box for a card, missed a card lying on the box and found coins only sometimes. TOP
trains its detector from scratch on images its own simulator renders, with exactly those cases
in them, under domain randomisation (tables, tilt, floor, walls, lighting, camera pose, clutter,
look-alike decoys, sensor noise).

This package is offline data generation, not robot perception: it reads the simulator's
segmentation and poses to make labels (that is what labels are). Nothing outside
``top_app.perception.dataset`` may use it at run time; the robot's detector only ever sees
camera images.

Modules: ``spec`` (plain scene data), ``layout`` (table, room, light, camera), ``placement``
and ``sampler`` (objects and hard cases), ``geometry`` (projection, silhouettes), ``renderer``
(pybullet client with an object pool), ``annotate`` (masks, visible fractions, tags), ``noise``
(sensor effects), ``coco`` (file format), ``generator`` (``generate``).
"""

from top_app.perception.dataset.coco import (
    CATEGORIES,
    CATEGORY_ID,
    decode_mask,
    image_annotations,
    load_coco,
)
from top_app.perception.dataset.generator import generate, image_seed, render_image

__all__ = [
    "CATEGORIES",
    "CATEGORY_ID",
    "decode_mask",
    "generate",
    "image_annotations",
    "image_seed",
    "load_coco",
    "render_image",
]
