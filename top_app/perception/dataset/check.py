"""Checking a data set folder before training or evaluating on it.

``top train-detector`` and ``top eval-detector`` read ``annotations.json`` deep inside torch and
pycocotools, where a missing key, an unknown class or an absent image surfaces as a traceback
minutes in. Here the whole file is checked first and the first problem is named: the file, the
record (``annotations[12].bbox``) and the value.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from top_app.perception.dataset.spec import TARGET_KINDS, WORK_TABLE_KINDS

#: every class some data set of TOP's labels: the detector's, the work table's bolt and head
KNOWN_KINDS = (*TARGET_KINDS, *WORK_TABLE_KINDS)

#: what training and evaluation read of each annotation
ANNOTATION_KEYS = ("image_id", "category_id", "bbox", "segmentation", "iscrowd")


class DataSetError(ValueError):
    """A data set the detector commands cannot use; the message names file, record and value."""


def _list(doc: dict[str, Any], key: str, file: Path) -> list[Any]:
    value = doc.get(key)
    if not isinstance(value, list):
        raise DataSetError(f"{file}: {key}: expected a list, got {type(value).__name__}")
    return value


def _record(item: Any, where: str, file: Path, keys: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(item, dict):
        raise DataSetError(f"{file}: {where}: expected an object, got {type(item).__name__}")
    missing = [k for k in keys if k not in item]
    if missing:
        raise DataSetError(f"{file}: {where}: missing {', '.join(missing)}")
    return item


def _image_file(folder: Path, name: Any) -> Path | None:
    if not isinstance(name, str) or not name:
        return None
    for candidate in (folder / name, folder / "images" / name):
        if candidate.is_file():
            return candidate
    return None


def check_data_set(folder: Path) -> dict[str, Any]:
    """The parsed ``folder/annotations.json``; DataSetError for the first problem in it."""
    file = folder / "annotations.json"
    if not folder.is_dir():
        raise DataSetError(f"{folder}: no such folder")
    if not file.is_file():
        raise DataSetError(f"{folder}: no annotations.json there (make one with top dataset)")
    try:
        doc = json.loads(file.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise DataSetError(f"{file}: not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise DataSetError(f"{file}: malformed JSON: line {exc.lineno}: {exc.msg}") from None
    if not isinstance(doc, dict):
        raise DataSetError(f"{file}: expected an object at the top, got {type(doc).__name__}")
    categories = {}
    for i, cat in enumerate(_list(doc, "categories", file)):
        cat = _record(cat, f"categories[{i}]", file, ("id", "name"))
        if cat["name"] not in KNOWN_KINDS:
            raise DataSetError(
                f"{file}: categories[{i}].name: unknown class {cat['name']!r} "
                f"(known: {', '.join(KNOWN_KINDS)})"
            )
        categories[cat["id"]] = cat["name"]
    images = _list(doc, "images", file)
    if not images:
        raise DataSetError(f"{file}: images: the data set has no images")
    ids = set()
    for i, img in enumerate(images):
        img = _record(img, f"images[{i}]", file, ("id", "file_name", "width", "height"))
        if _image_file(folder, img["file_name"]) is None:
            raise DataSetError(
                f"{file}: images[{i}].file_name: no image {img['file_name']!r} in {folder}"
            )
        ids.add(img["id"])
    for i, ann in enumerate(_list(doc, "annotations", file)):
        where = f"annotations[{i}]"
        ann = _record(ann, where, file, ANNOTATION_KEYS)
        if ann["image_id"] not in ids:
            raise DataSetError(f"{file}: {where}.image_id: no image {ann['image_id']!r}")
        if ann["category_id"] not in categories:
            raise DataSetError(f"{file}: {where}.category_id: no category {ann['category_id']!r}")
        box = ann["bbox"]
        if not (
            isinstance(box, list)
            and len(box) == 4
            and all(isinstance(v, int | float) and math.isfinite(v) for v in box)
        ):
            raise DataSetError(f"{file}: {where}.bbox: expected [x, y, w, h], got {box!r}")
        seg = ann["segmentation"]
        if not (isinstance(seg, dict) and "size" in seg and "counts" in seg):
            raise DataSetError(f"{file}: {where}.segmentation: expected an RLE {{size, counts}}")
    return doc
