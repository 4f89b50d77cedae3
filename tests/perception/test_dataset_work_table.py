"""The work-table scenes of ``top dataset --scenes work_table`` (seed 002's bolt and head):
each bolt's head mask lies inside its bolt mask and at its head's end, an image is the same
from its seed, and a held-out set keeps each bare table for the background difference."""

from __future__ import annotations

import numpy as np
import pytest

from top_app.perception.dataset import coco, generate, geometry
from top_app.perception.dataset.check import check_data_set
from top_app.perception.dataset.spec import Camera
from top_app.perception.dataset.work_table import (
    CATEGORY_ID,
    HEAD_H,
    SHANK_L,
    render_work_table,
)

SEED = 1000  # five bolts, two of them touching


@pytest.fixture(scope="module")
def scene():
    return render_work_table(SEED)


def _camera(record: dict) -> Camera:
    cam = record["camera"]
    return Camera(
        tuple(cam["position"]), tuple(cam["quaternion_xyzw"]), (0.0, 0.0, 0.0),
        cam["fx"], cam["fy"], cam["cx"], cam["cy"], record["width"], record["height"],
    )  # fmt: skip


def test_each_head_lies_inside_its_bolt_and_at_its_head_end(scene):
    rgb, record, anns, bare = scene
    assert rgb.shape == (240, 320, 3) and bare.shape == rgb.shape
    camera = _camera(record)
    bolts = {a["bolt"]: a for a in anns if a["category_id"] == CATEGORY_ID["bolt"]}
    heads = {a["bolt"]: a for a in anns if a["category_id"] == CATEGORY_ID["bolt_head"]}
    assert len(bolts) >= 3 and set(heads) <= set(bolts)
    assert any(a["touching"] for a in bolts.values())  # the seed's hard case is there
    checked = 0
    for k, head in heads.items():
        bolt_mask, head_mask = coco.decode_mask(bolts[k]), coco.decode_mask(head)
        assert head_mask.any() and not (head_mask & ~bolt_mask).any()
        assert head_mask.sum() < bolt_mask.sum()
        if head["iscrowd"] or bolts[k]["visible_fraction"] < 0.9:
            continue
        origin = np.array(bolts[k]["position"])
        tip = origin + np.array(bolts[k]["axis"]) * (HEAD_H / 2 + SHANK_L)
        (head_uv, tip_uv), _ = geometry.project(np.stack([origin, tip]), camera)
        ys, xs = np.nonzero(head_mask)
        centroid = np.array([xs.mean(), ys.mean()])
        assert np.linalg.norm(centroid - head_uv) < 2.5  # px: the head's own centre
        assert np.linalg.norm(centroid - head_uv) < 0.3 * np.linalg.norm(centroid - tip_uv)
        checked += 1
    assert checked >= 3


def test_an_image_is_the_same_from_its_seed(scene):
    rgb, record, anns, bare = scene
    again = render_work_table(SEED)
    assert np.array_equal(again[0], rgb) and np.array_equal(again[3], bare)
    assert again[1] == record and again[2] == anns


def test_the_bare_table_differs_where_the_bolts_lie_only(scene):
    rgb, _, anns, bare = scene
    changed = np.abs(rgb.astype(int) - bare.astype(int)).max(axis=2) > 40
    bolts = np.any([coco.decode_mask(a) for a in anns], axis=0)
    assert changed[bolts].mean() > 0.5
    assert changed[~bolts].mean() < 0.02


def test_a_held_out_work_table_set_has_both_classes_and_its_bare_tables(tmp_path):
    path = generate(tmp_path, 2, 7, split="heldout", scenes="work_table", progress=False)
    doc = check_data_set(tmp_path)
    assert path == tmp_path / "annotations.json"
    assert [c["name"] for c in doc["categories"]] == ["bolt", "bolt_head"]
    assert doc["info"]["width"] == 320 and doc["info"]["scenes"] == "work_table"
    for image in doc["images"]:
        assert (tmp_path / image["bare_file_name"]).is_file()
        assert image["camera"]["fx"] == 210.0
    train = generate(tmp_path / "train", 1, 7, scenes="work_table", progress=False)
    assert "bare_file_name" not in coco.load_coco(train)["images"][0]
