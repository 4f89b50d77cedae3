"""COCO instance-segmentation files: categories, RLE masks, reading back for training code.

Why COCO with RLE: pycocotools evaluates it as is (``iscrowd=1`` regions are ignored, so a
barely visible target is neither a miss nor a false positive), and RLE keeps a 640x480 mask at
a few hundred bytes. Extra keys ride along in each annotation and image record.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from pycocotools import mask as mask_util

from top_app.output_files import write_text_atomic
from top_app.perception.dataset.spec import TARGET_KINDS

CATEGORIES = [
    {"id": i + 1, "name": name, "supercategory": "target"} for i, name in enumerate(TARGET_KINDS)
]
CATEGORY_ID = {c["name"]: c["id"] for c in CATEGORIES}


def encode_mask(mask: np.ndarray) -> dict[str, Any]:
    """COCO RLE of a boolean mask, ``counts`` as str so it is JSON."""
    rle = mask_util.encode(np.asfortranarray(mask.astype(np.uint8)))
    return {"size": [int(s) for s in rle["size"]], "counts": rle["counts"].decode("ascii")}


def mask_annotation(
    mask: np.ndarray,
    kind: str,
    iscrowd: bool,
    *,
    category_ids: dict[str, int] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """An annotation without ids: segmentation, bbox [x, y, w, h] enclosing it, area, class.
    ``category_ids``: the data set's own (the work table's bolt and head), else TOP's."""
    rle = encode_mask(mask)
    x, y, w, h = (int(v) for v in mask_util.toBbox(_rle_bytes(rle)))
    return {
        "category_id": (category_ids or CATEGORY_ID)[kind],
        "segmentation": rle,
        "bbox": [x, y, w, h],
        "area": int(mask.sum()),
        "iscrowd": int(iscrowd),
        **extra,
    }


def _rle_bytes(rle: dict[str, Any]) -> dict[str, Any]:
    counts = rle["counts"]
    return {
        "size": rle["size"],
        "counts": counts.encode("ascii") if isinstance(counts, str) else counts,
    }


def decode_mask(annotation: dict[str, Any]) -> np.ndarray:
    """The annotation's mask as an H x W bool array."""
    with warnings.catch_warnings():  # pycocotools 2.0.11 under numpy 2: harmless copy warning
        warnings.simplefilter("ignore", DeprecationWarning)
        return mask_util.decode(_rle_bytes(annotation["segmentation"])).astype(bool)


def load_coco(path: Path | str) -> dict[str, Any]:
    """The dataset JSON (a directory means its ``annotations.json``)."""
    path = Path(path)
    if path.is_dir():
        path = path / "annotations.json"
    return json.loads(path.read_text())


def image_annotations(coco: dict[str, Any]) -> dict[int, list[dict[str, Any]]]:
    """Annotations grouped by image id (every image present, possibly with none)."""
    out: dict[int, list[dict[str, Any]]] = {img["id"]: [] for img in coco["images"]}
    for ann in coco["annotations"]:
        out[ann["image_id"]].append(ann)
    return out


def write_coco(
    path: Path,
    info: dict[str, Any],
    images: list[dict],
    annotations: list[dict],
    categories: list[dict[str, Any]] | None = None,
) -> None:
    """Write the file with ids assigned in image order (images from 1, annotations from 1);
    ``categories`` the data set's own (default TOP's detector classes)."""
    numbered = [{"id": k + 1, **a} for k, a in enumerate(annotations)]
    doc = {
        "info": info,
        "licenses": [],
        "categories": categories or CATEGORIES,
        "images": images,
        "annotations": numbered,
    }
    write_text_atomic(path, json.dumps(doc, separators=(",", ":")))  # never half a file
