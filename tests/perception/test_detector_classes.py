"""A detector's classes come from its data and travel in its config.json: a model trained on
the work table learns bolt and bolt_head, and the shipped table and bin detectors still load
with the classes their own config names."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from top_app.perception.dataset import generate
from top_app.perception.detector.infer import BIN_MODEL_DIR, MODEL_DIR, Detector
from top_app.perception.detector.model import CLASSES
from top_app.perception.detector.train import TrainConfig, data_classes, load_samples, train

BOLTS_MODEL_DIR = MODEL_DIR.parent / "detector_bolts"


def _categories(folder: Path, names: list[str]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    doc = {"images": [], "annotations": [],
           "categories": [{"id": k + 1, "name": n} for k, n in enumerate(names)]}  # fmt: skip
    (folder / "annotations.json").write_text(json.dumps(doc), encoding="utf-8")
    return folder


def test_the_classes_are_the_data_sets_categories_in_id_order(tmp_path):
    tables = _categories(tmp_path / "tables", list(CLASSES))
    piles = _categories(tmp_path / "piles", list(CLASSES))
    assert data_classes([tables, piles]) == CLASSES  # the shipped detectors' recipe
    bolts = _categories(tmp_path / "bolts", ["bolt", "bolt_head"])
    assert data_classes(bolts) == ("bolt", "bolt_head")
    with pytest.raises(ValueError, match="differ"):
        data_classes([tables, bolts])
    with pytest.raises(ValueError, match="not among"):
        load_samples(bolts, CLASSES)


@pytest.mark.parametrize("folder", [MODEL_DIR, BIN_MODEL_DIR])
def test_the_shipped_detectors_load_with_their_own_classes(folder):
    config = json.loads((folder / "config.json").read_text(encoding="utf-8"))
    detector = Detector(folder)
    assert detector.classes == tuple(config["classes"])
    assert detector.classes[:3] == ("card", "box", "coin")
    out = detector.raw(np.zeros((64, 64, 3), np.uint8))
    assert out["heatmap"].shape[1] == len(detector.classes)
    assert out["mask"].shape[1] == len(detector.classes) + 1


def test_the_shipped_bolt_detector_names_the_bolt_and_its_head():
    detector = Detector(BOLTS_MODEL_DIR)
    assert detector.classes == ("bolt", "bolt_head")
    assert (BOLTS_MODEL_DIR / "tinytop.pt").stat().st_size < 5e6


def test_a_model_trained_on_the_work_table_saves_and_reloads_its_classes(tmp_path):
    data = tmp_path / "data"
    generate(data, 2, 3, scenes="work_table", progress=False)
    cfg = TrainConfig(epochs=1, batch=2, crop=(224, 288), width=8, threads=1)
    config = train(data, tmp_path / "model", cfg)
    assert config["classes"] == ["bolt", "bolt_head"]
    saved = json.loads((tmp_path / "model" / "config.json").read_text(encoding="utf-8"))
    assert saved["classes"] == ["bolt", "bolt_head"]
    detector = Detector(tmp_path / "model", threads=1)
    out = detector.raw(np.zeros((240, 320, 3), np.uint8))
    assert out["heatmap"].shape[1] == 2 and out["mask"].shape[1] == 3
    assert {d.label for d in detector.detect(np.zeros((240, 320, 3), np.uint8), 0.0)} <= {
        "bolt",
        "bolt_head",
    }
