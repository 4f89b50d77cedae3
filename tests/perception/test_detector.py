"""The detector's pieces: training targets, decoding, the COCO evaluation, and a tiny training
run that must learn three synthetic shapes (so the whole training path is exercised)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from pycocotools import mask as mask_utils

from top_app.perception.detector import baseline
from top_app.perception.detector.evaluate import evaluate
from top_app.perception.detector.infer import Detection, decode
from top_app.perception.detector.model import CLASSES, STRIDE, TinyTOP
from top_app.perception.detector.targets import IGNORE, Instance, make_targets
from top_app.perception.detector.train import TrainConfig, train

H, W = 128, 192


def shapes_image(rng: np.random.Generator):
    """A grey table with a white card, a red box and a gold coin at random places."""
    image = np.full((H, W, 3), rng.integers(70, 130), np.uint8)
    image = np.clip(image + rng.normal(0, 6, image.shape), 0, 255).astype(np.uint8)
    objects = []
    for label, colour, size in (
        ("card", (245, 245, 240), (44, 28)),
        ("box", (200, 25, 55), (40, 34)),
        ("coin", (205, 160, 60), (12, 12)),
    ):
        for _ in range(50):
            x, y = int(rng.integers(4, W - size[0] - 4)), int(rng.integers(4, H - size[1] - 4))
            if all(abs(x - o[1]) > 50 or abs(y - o[2]) > 45 for o in objects):
                break
        m = np.zeros((H, W), np.uint8)
        if label == "coin":
            cv2.circle(m, (x + 6, y + 6), 6, 1, -1)
        else:
            m[y : y + size[1], x : x + size[0]] = 1
        image[m.astype(bool)] = colour
        objects.append((label, x, y, m.astype(bool)))
    return image, objects


def write_coco(root: Path, n: int, seed: int) -> Path:
    rng = np.random.default_rng(seed)
    (root / "images").mkdir(parents=True)
    cats = [{"id": 1, "name": "card"}, {"id": 2, "name": "box"}, {"id": 3, "name": "coin"}]
    ids = {c["name"]: c["id"] for c in cats}
    images, anns = [], []
    for i in range(n):
        image, objects = shapes_image(rng)
        name = f"{i:06d}.png"
        cv2.imwrite(str(root / "images" / name), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
        images.append({"id": i, "file_name": name, "width": W, "height": H})
        for label, _, _, m in objects:
            rle = mask_utils.encode(np.asfortranarray(m.astype(np.uint8)))
            bbox = [float(v) for v in mask_utils.toBbox(rle)]
            rle["counts"] = rle["counts"].decode()
            anns.append(
                {
                    "id": len(anns) + 1,
                    "image_id": i,
                    "category_id": ids[label],
                    "segmentation": rle,
                    "bbox": bbox,
                    "area": float(m.sum()),
                    "iscrowd": 0,
                    "distance_m": 1.0,
                }
            )
    (root / "annotations.json").write_text(
        json.dumps({"images": images, "annotations": anns, "categories": cats})
    )
    return root


def test_targets_put_a_peak_at_each_centre_and_ignore_crowds():
    """A card gets a 1.0 peak at its centre cell with its log size; an ignored one only
    zeroes the loss weight and marks its pixels as ignore."""
    card = np.zeros((H, W), bool)
    card[40:68, 100:144] = True
    faint = np.zeros((H, W), bool)
    faint[100:104, 20:24] = True
    t = make_targets(
        [
            Instance(0, np.array([100.0, 40, 144, 68]), card, False),
            Instance(2, np.array([20.0, 100, 24, 104]), faint, True),
        ],
        H,
        W,
        3,
    )
    cx, cy = 122 // STRIDE, 54 // STRIDE
    assert t.heatmap[0, cy, cx] == 1.0 and t.heatmap[0].max() == 1.0
    assert t.heatmap[2].max() == 0.0
    assert t.sizes[0].tolist() == pytest.approx([np.log(44), np.log(28)])
    assert t.heat_weight[25, 5] == 0.0 and t.heat_weight[cy, cx] == 1.0
    assert t.semantic[cy, cx] == 1 and t.semantic[25, 5] == IGNORE


def test_decode_turns_peaks_into_boxes_and_suppresses_duplicates():
    """Two neighbouring peaks of one object give one detection with the encoded box."""
    gh, gw = H // STRIDE, W // STRIDE
    out = {
        "heatmap": np.full((1, 3, gh, gw), -9.0, np.float32),
        "size": np.zeros((1, 2, gh, gw), np.float32),
        "offset": np.zeros((1, 2, gh, gw), np.float32),
        "mask": np.zeros((1, 4, gh, gw), np.float32),
    }
    out["heatmap"][0, 1, 20, 30] = 4.0
    out["heatmap"][0, 1, 20, 32] = 3.0  # same object, weaker duplicate
    out["size"][0, :, 20, 30] = np.log([40.0, 32.0])
    out["size"][0, :, 20, 32] = np.log([40.0, 32.0])
    out["offset"][0, :, 20, 30] = 0.5
    out["mask"][0, 2, 16:25, 25:36] = 5.0
    (det,) = decode(out, H, W, ("card", "box", "coin"), threshold=0.3)
    assert det.label == "box" and det.score == pytest.approx(1 / (1 + np.exp(-4.0)))
    assert det.box == pytest.approx((122 - 20, 82 - 16, 122 + 20, 82 + 16))
    assert det.mask.any() and not det.mask[0, 0]
    # the class's cells upsampled: row 16 starts near pixel 64, and row 15 is not the box's
    assert det.mask[66, 110] and not det.mask[60, 110]


def test_evaluation_scores_perfect_and_empty_detectors(tmp_path):
    """pycocotools gives 1.0 to the labels themselves and 0 to a detector that sees nothing."""
    data = write_coco(tmp_path / "set", 4, seed=1)
    coco = json.loads((data / "annotations.json").read_text())
    names = {c["id"]: c["name"] for c in coco["categories"]}

    def oracle(rgb: np.ndarray) -> list[Detection]:
        image = next(
            i
            for i in coco["images"]
            if np.array_equal(
                cv2.cvtColor(cv2.imread(str(data / "images" / i["file_name"])), cv2.COLOR_BGR2RGB),
                rgb,
            )
        )
        out = []
        for a in coco["annotations"]:
            if a["image_id"] == image["id"]:
                x, y, w, h = a["bbox"]
                rle = {
                    "size": a["segmentation"]["size"],
                    "counts": a["segmentation"]["counts"].encode(),
                }
                out.append(
                    Detection(
                        names[a["category_id"]],
                        1.0,
                        (x, y, x + w, y + h),
                        mask_utils.decode(rle).astype(bool),
                    )
                )
        return out

    perfect = evaluate(oracle, data)
    empty = evaluate(lambda rgb: [], data)
    for cls in ("card", "box", "coin"):
        assert perfect[cls]["map50"] == pytest.approx(1.0)
        assert perfect[cls]["center_error_mm"] == pytest.approx(0.0)
        assert perfect[cls]["recall"] == 1.0 and perfect[cls]["precision"] == 1.0
        assert empty[cls]["map50"] == 0.0
    assert perfect["images"] == 4

    # Right but unsure: the ranking is perfect (mAP 1), yet nothing reaches the robot's
    # threshold, so the operating point it acts on has no recall.
    unsure = evaluate(lambda rgb: [replace(d, score=0.2) for d in oracle(rgb)], data)
    for cls in ("card", "box", "coin"):
        assert unsure[cls]["map50"] == pytest.approx(1.0)
        assert unsure[cls]["recall"] == 0.0 and unsure[cls]["center_error_mm"] is None


def test_the_opencv_baseline_finds_clean_synthetic_shapes(tmp_path):
    """The baseline is weak on renders, but it must work where its assumptions hold."""
    data = write_coco(tmp_path / "set", 4, seed=2)
    scores = evaluate(baseline.detect, data)
    assert scores["card"]["map50"] > 0.5 and scores["box"]["map50"] > 0.5


def _learnt_the_shapes(folder: Path, test: Path) -> bool:
    from top_app.perception.detector.infer import Detector

    detector = Detector(folder)
    scores = evaluate(lambda rgb: detector.detect(rgb, threshold=0.2), test)
    return (
        scores["card"]["map50"] > 0.8
        and scores["box"]["map50"] > 0.8
        and (scores["coin"]["map50"] > 0.6)
    )


def test_a_short_training_run_learns_three_shapes(tmp_path):
    """Training end to end (data loading, targets, losses, saving) on synthetic shapes: the
    model learns to find each class where it is within the cap of 120 epochs (here it gets
    there by epoch 70). Any CPU rounds differently, and on six test images one missed box
    moved the box's mAP from 1.0 to 0.69 between epochs: so the bar is a criterion checked
    every 10 epochs on twelve images, and a CPU needs only reach it once within the cap."""
    data = write_coco(tmp_path / "train", 24, seed=3)
    test = write_coco(tmp_path / "test", 12, seed=5)
    out = tmp_path / "model"
    cfg = TrainConfig(epochs=120, batch=8, crop=(H, W), lr=4e-3, width=16, seed=0, threads=1)
    config = train(data, out, cfg, good_enough=lambda folder: _learnt_the_shapes(folder, test))
    assert (out / "tinytop.pt").is_file() and config["width"] == 16
    assert config["train"]["stopped_at_epoch"] is not None, "the bar was not reached in 120"
    assert _learnt_the_shapes(out, test)  # what was saved is what passed


def test_the_same_seed_trains_the_same_weights_whatever_the_thread_count_around(tmp_path):
    """Training fixes its own thread count and torch's deterministic algorithms, so a seed
    gives the same weights whether the process ran on 1 or 2 threads before (a machine's
    cores), and leaves the caller's setting as it was."""
    data = write_coco(tmp_path / "train", 6, seed=3)
    cfg = TrainConfig(epochs=2, batch=4, crop=(H, W), lr=4e-3, width=8, seed=1)
    before = torch.get_num_threads()
    weights = []
    try:
        for k, threads in enumerate((1, 2, 1)):
            torch.set_num_threads(threads)
            train(data, tmp_path / f"m{k}", cfg)
            assert torch.get_num_threads() == threads
            weights.append(torch.load(tmp_path / f"m{k}" / "tinytop.pt", weights_only=True))
    finally:
        torch.set_num_threads(before)
    for other in weights[1:]:
        assert all(torch.equal(weights[0][key], other[key]) for key in weights[0])
    other_seed = train(data, tmp_path / "seed2", replace(cfg, seed=2))
    assert other_seed["train"]["seed"] == 2
    changed = torch.load(tmp_path / "seed2" / "tinytop.pt", weights_only=True)
    assert not all(torch.equal(weights[0][key], changed[key]) for key in changed)


def test_folding_batch_norms_keeps_the_outputs():
    """Inference folds each batch norm into its convolution: same outputs, fewer layers."""
    from top_app.perception.detector.model import fold_batch_norms

    torch.manual_seed(0)
    model = TinyTOP(16)
    for m in model.modules():  # non-trivial running statistics, as after training
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5)
    model.eval()
    x = torch.rand(1, 3, 64, 96)
    with torch.inference_mode():
        before = model(x)
        fold_batch_norms(model)
        after = model(x)
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in model.modules())
    for key in before:
        assert torch.allclose(before[key], after[key], atol=1e-4)


def test_tinytop_output_shapes_and_size():
    """Stride-4 outputs for a 640x480 frame; the weights stay far below the 20 MB budget."""
    model = TinyTOP(32).eval()
    with torch.inference_mode():
        out = model(torch.zeros(1, 3, 480, 640))
    n = len(CLASSES)
    assert out["heatmap"].shape == (1, n, 120, 160) and out["mask"].shape == (1, n + 1, 120, 160)
    assert sum(p.numel() for p in model.parameters()) * 4 / 1e6 < 20


def test_inference_runs_on_two_threads_unless_the_user_set_openmp_s_count(monkeypatch):
    """Two threads whatever the machine (a seed's detections must not depend on its cores);
    a user's OMP_NUM_THREADS wins (the suite's two workers on two cores use one each)."""
    from top_app.perception.detector.infer import THREADS, inference_threads

    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    assert inference_threads() == THREADS == 2
    for value, threads in (("1", 1), ("3", 3), ("0", 2), ("many", 2), ("", 2)):
        monkeypatch.setenv("OMP_NUM_THREADS", value)
        assert inference_threads() == threads
