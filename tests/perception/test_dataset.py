"""The synthetic COCO data set: reproducible, worker-count independent, and labelled right."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

from top_app.perception.dataset import (
    CATEGORIES,
    annotate,
    decode_mask,
    generate,
    image_annotations,
    image_seed,
    load_coco,
    render_image,
)
from top_app.perception.dataset.layout import HARD_CASES
from top_app.perception.dataset.placement import Layout
from top_app.perception.dataset.renderer import SceneRenderer
from top_app.perception.dataset.sampler import sample_scene
from top_app.perception.dataset.spec import SceneSpec

N = 6


def _gen(root: Path, name: str, **kw) -> Path:
    out = root / name
    generate(out, kw.pop("images", N), progress=False, **kw)
    return out


@pytest.fixture(scope="module")
def sets(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("datasets")
    return {
        "a": _gen(root, "a", seed=0),
        "b": _gen(root, "b", seed=0),
        "w2": _gen(root, "w2", seed=0, workers=2),
        "other": _gen(root, "other", seed=1, images=2),
        "heldout": _gen(root, "heldout", seed=0, split="heldout"),
    }


@pytest.fixture(scope="module")
def renderer():
    r = SceneRenderer()
    yield r
    r.close()


def _pngs(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((d / "images").glob("*.png"))}


def test_same_seed_gives_identical_bytes_and_annotations(sets) -> None:
    a, b = sets["a"], sets["b"]
    assert len(_pngs(a)) == N
    assert _pngs(a) == _pngs(b)
    assert (a / "annotations.json").read_bytes() == (b / "annotations.json").read_bytes()


def test_two_workers_give_the_same_data_set_as_one(sets) -> None:
    assert _pngs(sets["w2"]) == _pngs(sets["a"])
    assert load_coco(sets["w2"]) == load_coco(sets["a"])


def test_another_seed_or_split_differs(sets) -> None:
    other, a = _pngs(sets["other"]), _pngs(sets["a"])
    assert all(other[name] != a[name] for name in other)
    assert (
        load_coco(sets["other"])["images"][0]["seed"] != load_coco(sets["a"])["images"][0]["seed"]
    )
    seeds = {image_seed(0, i, "train") for i in range(100)}
    assert not seeds & {image_seed(0, i, "heldout") for i in range(100)}


@pytest.mark.parametrize("restart_every", [400, 1])
def test_an_image_is_reproducible_from_its_seed_alone(sets, restart_every) -> None:
    """Also after the client was reset before every scene: history does not matter."""
    coco = load_coco(sets["a"])
    img = coco["images"][3]
    renderer = SceneRenderer(restart_every=restart_every)
    try:
        render_image(renderer, image_seed(7, 0, "heldout"), "heldout")  # some other scene first
        rgb, record, anns = render_image(renderer, img["seed"], "train")
    finally:
        renderer.close()
    disk = cv2.cvtColor(cv2.imread(str(sets["a"] / img["file_name"])), cv2.COLOR_BGR2RGB)
    assert np.array_equal(rgb, disk)
    assert record["tags"] == img["tags"]
    theirs = [a for a in coco["annotations"] if a["image_id"] == img["id"]]
    assert [a["segmentation"] for a in anns] == [a["segmentation"] for a in theirs]


@pytest.mark.parametrize("name", ["a", "heldout"])
def test_masks_bboxes_areas_and_ids(sets, name) -> None:
    coco = load_coco(sets[name])
    assert coco["categories"] == CATEGORIES
    ids = [(c["id"], c["name"]) for c in CATEGORIES]
    assert ids[:3] == [(1, "card"), (2, "box"), (3, "coin")]  # older sets keep their ids
    assert len(ids) == 11 and ids[-1] == (11, "pushpin")
    assert [im["id"] for im in coco["images"]] == list(range(1, N + 1))
    assert [a["id"] for a in coco["annotations"]] == list(range(1, len(coco["annotations"]) + 1))
    assert coco["annotations"], "no instances at all"
    sizes = {im["id"]: (im["height"], im["width"]) for im in coco["images"]}
    for im in coco["images"]:
        assert (sets[name] / im["file_name"]).is_file()
        assert {"position", "quaternion_xyzw"} <= im["camera"].keys()
    for ann in coco["annotations"]:
        assert ann["category_id"] in (1, 2, 3)
        mask = decode_mask(ann)
        assert mask.shape == sizes[ann["image_id"]]
        assert ann["area"] == int(mask.sum()) == ann["visible_pixels"] > 0
        x, y, w, h = ann["bbox"]
        ys, xs = np.nonzero(mask)
        assert (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1) == (x, y, x + w, y + h)
        assert 0 < ann["visible_fraction"] <= 1.0
        barely = ann["visible_pixels"] < 15 or ann["visible_fraction"] < 0.15
        assert ann["iscrowd"] == int(barely)


def test_pycocotools_loads_and_scores_perfect_detections_as_perfect(sets) -> None:
    path = sets["heldout"] / "annotations.json"
    gt = COCO(str(path))
    assert sorted(gt.getCatIds()) == list(range(1, 12))
    ann = gt.loadAnns(gt.getAnnIds())[0]
    assert np.array_equal(gt.annToMask(ann).astype(bool), decode_mask(ann))
    keys = ("image_id", "category_id", "segmentation")
    positives = [a for a in gt.loadAnns(gt.getAnnIds()) if not a["iscrowd"]]
    dets = [{**{k: a[k] for k in keys}, "score": 1.0} for a in positives]
    ev = COCOeval(gt, gt.loadRes(dets), "segm")
    ev.evaluate()
    ev.accumulate()
    ev.summarize()
    assert ev.stats[0] == pytest.approx(1.0)


def test_heldout_images_carry_their_hard_cases(sets) -> None:
    coco = load_coco(sets["heldout"])
    by_image = image_annotations(coco)
    occluded = 0
    for im in coco["images"]:
        assert set(im["tags"]) & set(HARD_CASES), im["tags"]
        pos = [a for a in by_image[im["id"]] if not a["iscrowd"]]
        assert ("coin" in im["tags"]) == any(a["category_id"] == 3 for a in pos)
        assert ("stacked" in im["tags"]) == any(a["stacked"] for a in pos)
        assert ("far" in im["tags"]) == any(a["distance_m"] > 1.0 for a in pos)
        assert ("tilted" in im["tags"]) == (abs(im["table"]["tilt_deg"]) > 1.0)
        occluded += any(0.15 <= a["visible_fraction"] <= 0.7 and a["occluded_by"] for a in pos)
    assert occluded >= 1
    assert sum("coin" in im["tags"] for im in coco["images"]) >= N // 2


def _scene(split: str = "train", index: int = 0) -> tuple[SceneSpec, Layout, np.ndarray]:
    """A sampled table, room, light and camera with no bodies, and the look-at point's xy."""
    spec = sample_scene(np.random.default_rng(index), split, 640, 480)
    lay = Layout(spec.table, spec.camera)
    look = lay.rot.inv().apply(np.asarray(spec.camera.look_at) - lay.origin)[:2]
    return spec, lay, look


def _label(spec: SceneSpec, lay: Layout, renderer: SceneRenderer):
    spec.bodies = lay.bodies
    rendered = renderer.render(spec)
    instances, _ = annotate.label(spec, rendered, renderer)
    return instances, annotate.tags(spec, instances, rendered), rendered


def test_stacked_card_lies_inside_the_box_region(renderer) -> None:
    spec, lay, look = _scene()
    box = lay.add(lay.make("box", "target", look, 0.3))
    lay.stack(np.random.default_rng(1), "card", box, side="back")
    instances, tags, rendered = _label(spec, lay, renderer)
    box_i, card_i = instances
    assert card_i.kind == "card" and card_i.extra["stacked"] and not card_i.ignore
    assert box_i.extra["occluded_by"] == ["card"] and box_i.extra["covered_only_by_stack"]
    whole = (0, 0, spec.camera.width, spec.camera.height)
    ys, xs = np.nonzero(renderer.solo_mask(rendered.ids[box], lay.bodies[box], spec.camera, whole))
    x0, y0, x1, y1 = xs.min() - 3, ys.min() - 3, xs.max() + 4, ys.max() + 4
    cy, cx = np.nonzero(card_i.mask)
    inside = (cx >= x0) & (cx < x1) & (cy >= y0) & (cy < y1)
    assert inside.mean() > 0.97
    assert "stacked" in tags and "occlusion" not in tags


@pytest.mark.parametrize("want", [0.05, 0.45])
def test_occluded_targets_are_measured_and_barely_visible_ones_ignored(renderer, want) -> None:
    rng = np.random.default_rng(3)
    for index in range(20):  # a pose where a 16 cm wall fits in front of the card
        spec, lay, look = _scene(index=index)
        card = lay.add(lay.make("card", "target", look, 0.2, side="front"))
        wall = ("prim", "box", (0.14, 0.04, 0.16), (0.2, 0.3, 0.8, 1.0))
        if lay.occlude(rng, card, [wall], want) is not None:
            break
    else:
        pytest.fail("no pose took an occluder")
    (inst,), tags, _ = _label(spec, lay, renderer)
    fraction = inst.extra["visible_fraction"]
    assert fraction == pytest.approx(want, abs=0.2)
    assert inst.extra["occluded_by"] == ["prim"]
    assert inst.ignore == (fraction < 0.15 or inst.extra["visible_pixels"] < 15)
    assert inst.ignore == (want < 0.15)  # 5 % visible: ignored; 45 %: a positive
    assert ("occlusion" in tags) == (not inst.ignore and fraction <= 0.7)


def test_coin_with_few_pixels_is_ignored(renderer) -> None:
    spec, lay, look = _scene()
    lay.add(lay.make("coin", "target", look, 0.0, surface="smooth"))
    spec.camera = dataclasses.replace(spec.camera, fx=200.0, fy=200.0)  # a coin of a few pixels
    (inst,), tags, _ = _label(spec, lay, renderer)
    assert 0 < inst.extra["visible_pixels"] < 15
    assert inst.extra["visible_fraction"] > 0.9 and inst.ignore
    assert inst.extra["ignore_reason"] == "tiny"
    assert "coin" not in tags


def test_load_coco_accepts_the_folder_or_the_file(sets) -> None:
    d = sets["a"]
    assert (
        load_coco(d)
        == load_coco(d / "annotations.json")
        == json.loads((d / "annotations.json").read_text())
    )
