"""The held-out evaluation: the shipped evaluation set, and TOP's detector beside the
baseline on it (``top eval-detector``, the model card and ``top bench`` all measure so)."""

from __future__ import annotations

import tempfile
from pathlib import Path

HELDOUT_IMAGES = 60
HELDOUT_SEED = 1000
#: the held-out piles (bins filled by physics, three views each): every class, seed 001's
#: objects among them, as the bin look sees them
PILE_HELDOUT_IMAGES = 90
PILE_HELDOUT_SEED = 2000
#: the held-out work table (bolts under the hand camera, with each bare table): the bolt
#: detector's evaluation and the bench beside the classical method
BOLT_HELDOUT_IMAGES = 80
BOLT_HELDOUT_SEED = 3000


def default_heldout(cache: Path | None = None) -> Path:
    """The shipped evaluation set, regenerated deterministically when not cached."""
    from top_app.perception.dataset import generate

    root = cache or Path(tempfile.gettempdir()) / f"top-heldout-{HELDOUT_SEED}-{HELDOUT_IMAGES}"
    if not (root / "annotations.json").is_file():
        generate(root, HELDOUT_IMAGES, HELDOUT_SEED, split="heldout", workers=2)
    return root


def default_pile_heldout(cache: Path | None = None) -> Path:
    """The shipped held-out piles, regenerated deterministically when not cached."""
    from top_app.perception.dataset import generate

    name = f"top-heldout-piles-{PILE_HELDOUT_SEED}-{PILE_HELDOUT_IMAGES}"
    root = cache or Path(tempfile.gettempdir()) / name
    if not (root / "annotations.json").is_file():
        generate(
            root, PILE_HELDOUT_IMAGES, PILE_HELDOUT_SEED, split="heldout", workers=2,
            scenes="piles",
        )  # fmt: skip
    return root


def default_bolt_heldout(cache: Path | None = None) -> Path:
    """The shipped held-out work-table set, regenerated deterministically when not cached."""
    from top_app.perception.dataset import generate

    name = f"top-heldout-work-table-{BOLT_HELDOUT_SEED}-{BOLT_HELDOUT_IMAGES}"
    root = cache or Path(tempfile.gettempdir()) / name
    if not (root / "annotations.json").is_file():
        generate(
            root, BOLT_HELDOUT_IMAGES, BOLT_HELDOUT_SEED, split="heldout", workers=2,
            scenes="work_table",
        )  # fmt: skip
    return root


def evaluate_both(data: Path, model_dir: Path | None = None):
    from top_app.perception.detector import baseline
    from top_app.perception.detector.evaluate import (
        COCO_MAX_DETECTIONS,
        COCO_SCORE_THRESHOLD,
        OPERATING_THRESHOLD,
        evaluate,
    )
    from top_app.perception.detector.infer import MODEL_DIR, Detector

    detector = Detector(model_dir or MODEL_DIR)
    ours = evaluate(
        lambda rgb: detector.detect(rgb, COCO_SCORE_THRESHOLD, top_k=COCO_MAX_DETECTIONS),
        data,
        timed=lambda rgb: detector.detect(rgb, OPERATING_THRESHOLD),
    )
    return ours, evaluate(baseline.detect, data)
