"""Pile images for the detector: bins filled by physics, labelled from the renderer's ids."""

from __future__ import annotations

import numpy as np
import pytest

from top_app.perception.dataset import coco, generate, piles
from top_app.perception.dataset.check import check_data_set
from top_app.sim.object_catalog import object_type


def _only(monkeypatch, family: str) -> None:
    monkeypatch.setattr(piles, "FAMILIES", {family: piles.FAMILIES[family]})


@pytest.mark.parametrize("family", ["workpiece", "cracker"])
def test_a_pile_is_seen_three_times_and_every_label_is_its_own_object(monkeypatch, family):
    _only(monkeypatch, family)
    views = piles.render_pile(11)
    assert len(views) == piles.VIEWS
    types = set(piles.FAMILIES[family][0])
    names = {c["id"]: c["name"] for c in coco.CATEGORIES}
    for rgb, record, anns in views:
        assert rgb.shape == (480, 640, 3) and record["family"] == family
        assert anns, "a pile in view has labels"
        for a in anns:
            assert names[a["category_id"]] in types
            mask = coco.decode_mask(a)
            assert mask.sum() == a["area"] == a["visible_pixels"]
            assert a["iscrowd"] == (a["ignore_reason"] is not None)
            assert 0 < a["visible_fraction"] <= 1
    # lying on each other: some object is partly hidden in some view
    assert min(a["visible_fraction"] for _, _, anns in views for a in anns) < 0.95


def test_the_same_seed_gives_the_same_pile(monkeypatch):
    _only(monkeypatch, "sauce")
    a, b = piles.render_pile(5), piles.render_pile(5)
    for (rgb_a, _, anns_a), (rgb_b, _, anns_b) in zip(a, b, strict=True):
        assert np.array_equal(rgb_a, rgb_b)
        assert [x["segmentation"] for x in anns_a] == [x["segmentation"] for x in anns_b]


def test_a_pile_set_is_a_valid_data_set(tmp_path, monkeypatch):
    _only(monkeypatch, "top")
    generate(tmp_path, 4, seed=3, scenes="piles", progress=False)
    doc = check_data_set(tmp_path)
    assert len(doc["images"]) == 4 and doc["info"]["scenes"] == "piles"
    assert {img["view"] for img in doc["images"]} == {0, 1, 2}  # two piles: 3 views, then 1


def test_every_family_drops_catalog_objects_the_detector_knows():
    for types, _, _ in piles.FAMILIES.values():
        assert all(object_type(t).detector_class == t for t in types)
