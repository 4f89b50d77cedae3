"""Training TinyTOP from scratch on a rendered COCO dataset, on the CPU, seeded.

Images are held in memory; each step takes random crops (biased towards instances, so the
small coins are seen often) and learns the heatmap with the CenterNet focal loss, the size and
offset with L1 at instance centres, and the semantic mask with cross-entropy.
"""

from __future__ import annotations

import copy
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
import torch
from pycocotools import mask as mask_utils
from torch.nn import functional as F

from top_app.perception.detector import onnx_model
from top_app.perception.detector.evaluate import image_path
from top_app.perception.detector.infer import CONFIG, WEIGHTS
from top_app.perception.detector.model import CLASSES, STRIDE, TinyTOP, fold_batch_norms
from top_app.perception.detector.targets import IGNORE, Instance, Targets, make_targets


@dataclass(frozen=True)
class TrainConfig:
    epochs: int = 14
    batch: int = 16
    crop: tuple[int, int] = (256, 320)  # height, width; multiples of 32
    lr: float = 3e-3
    weight_decay: float = 1e-4
    width: int = 32
    seed: int = 0
    threads: int = 2


@dataclass
class Sample:
    image: np.ndarray  # HxWx3 uint8
    targets: Targets
    centres_px: np.ndarray  # (N, 2) instance centres, for crop sampling


def data_classes(data: Path | Sequence[Path]) -> tuple[str, ...]:
    """The classes a model trained on ``data`` learns: its data sets' categories in id order
    (TOP's table and pile sets: the detector's eleven; a work-table set: bolt, bolt_head).
    Sets that name different classes cannot be trained together: ValueError."""
    folders = [data] if isinstance(data, Path) else list(data)
    found: tuple[str, ...] | None = None
    for folder in folders:
        coco = json.loads((Path(folder) / "annotations.json").read_text(encoding="utf-8"))
        names = tuple(c["name"] for c in sorted(coco["categories"], key=lambda c: c["id"]))
        if found is not None and names != found:
            raise ValueError(f"{folder}: classes {list(names)} differ from {list(found)}")
        found = names
    if not found:
        raise ValueError("no data set, or one without categories")
    return found


def load_samples(data: Path, classes: tuple[str, ...] = CLASSES) -> list[Sample]:
    coco = json.loads((data / "annotations.json").read_text(encoding="utf-8"))
    unknown = [c["name"] for c in coco["categories"] if c["name"] not in classes]
    if unknown:
        raise ValueError(f"{data}: classes {unknown} are not among {list(classes)}")
    cat_index = {c["id"]: classes.index(c["name"]) for c in coco["categories"]}
    by_image: dict[int, list[dict]] = {}
    for ann in coco["annotations"]:
        by_image.setdefault(ann["image_id"], []).append(ann)
    samples = []
    for info in coco["images"]:
        bgr = cv2.imread(str(image_path(data, info["file_name"])), cv2.IMREAD_COLOR)
        if bgr is None:
            raise FileNotFoundError(f"{data / 'images' / info['file_name']}: unreadable image")
        image = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        h, w = image.shape[:2]
        instances = []
        for ann in by_image.get(info["id"], []):
            x, y, bw, bh = ann["bbox"]
            rle = ann["segmentation"]
            rle = (
                {"size": rle["size"], "counts": rle["counts"].encode()}
                if isinstance(rle["counts"], str)
                else rle
            )
            instances.append(
                Instance(
                    cat_index[ann["category_id"]],
                    np.array([x, y, x + bw, y + bh], np.float64),
                    mask_utils.decode(rle).astype(bool),
                    bool(ann["iscrowd"]),
                )
            )
        targets = make_targets(instances, h, w, len(classes))
        centres = np.array(
            [
                ((i.box[0] + i.box[2]) / 2, (i.box[1] + i.box[3]) / 2)
                for i in instances
                if not i.ignore
            ]
        ).reshape(-1, 2)
        samples.append(Sample(image, targets, centres))
    return samples


def _crop(sample: Sample, rng: np.random.Generator, crop: tuple[int, int]):
    ch, cw = crop
    h, w = sample.image.shape[:2]
    if len(sample.centres_px) and rng.random() < 0.8:
        cx, cy = sample.centres_px[rng.integers(len(sample.centres_px))]
        x0 = int(np.clip(cx - rng.uniform(0.15, 0.85) * cw, 0, w - cw))
        y0 = int(np.clip(cy - rng.uniform(0.15, 0.85) * ch, 0, h - ch))
    else:
        x0, y0 = int(rng.integers(0, w - cw + 1)), int(rng.integers(0, h - ch + 1))
    x0, y0 = x0 - x0 % STRIDE, y0 - y0 % STRIDE
    gx, gy, gw, gh = x0 // STRIDE, y0 // STRIDE, cw // STRIDE, ch // STRIDE
    t = sample.targets
    inside = (
        (t.centres[:, 0] >= gx)
        & (t.centres[:, 0] < gx + gw)
        & (t.centres[:, 1] >= gy)
        & (t.centres[:, 1] < gy + gh)
    )
    return (
        sample.image[y0 : y0 + ch, x0 : x0 + cw],
        t.heatmap[:, gy : gy + gh, gx : gx + gw],
        t.heat_weight[gy : gy + gh, gx : gx + gw],
        t.semantic[gy : gy + gh, gx : gx + gw],
        t.centres[inside] - [gx, gy],
        t.sizes[inside],
        t.offsets[inside],
    )


def _batch(samples: list[Sample], rng: np.random.Generator, cfg: TrainConfig):
    picks = [_crop(samples[i], rng, cfg.crop) for i in rng.integers(0, len(samples), cfg.batch)]
    # contiguous: a channels-last batch (the permuted view) made the convolutions' backward
    # segfault in torch 2.13.0's CPU build on an AVX-512 EPYC (2026-12-21)
    images = torch.from_numpy(np.stack([p[0] for p in picks])).permute(0, 3, 1, 2)
    images = images.contiguous().float() / 255
    # photometric jitter on top of the renderer's own randomisation
    gain = torch.from_numpy(rng.uniform(0.8, 1.2, (cfg.batch, 1, 1, 1))).float()
    bias = torch.from_numpy(rng.uniform(-0.06, 0.06, (cfg.batch, 3, 1, 1))).float()
    images = (images * gain + bias).clamp(0, 1)
    heat = torch.from_numpy(np.stack([p[1] for p in picks]))
    weight = torch.from_numpy(np.stack([p[2] for p in picks]))
    semantic = torch.from_numpy(np.stack([p[3] for p in picks]).astype(np.int64))
    centres = [(k, p[4], p[5], p[6]) for k, p in enumerate(picks)]
    return images, heat, weight, semantic, centres


def losses(
    out: dict[str, torch.Tensor], heat, weight, semantic, centres
) -> dict[str, torch.Tensor]:
    pred = torch.sigmoid(out["heatmap"]).clamp(1e-4, 1 - 1e-4)
    pos = heat.eq(1).float()
    w = weight[:, None]
    pos_loss = -(torch.log(pred) * (1 - pred) ** 2 * pos * w).sum()
    neg_loss = -(torch.log(1 - pred) * pred**2 * (1 - heat) ** 4 * (1 - pos) * w).sum()
    n_pos = pos.sum().clamp(min=1.0)
    size_terms, offset_terms = [], []
    for k, cells, sizes, offsets in centres:
        if len(cells) == 0:
            continue
        xs, ys = torch.from_numpy(cells[:, 0]), torch.from_numpy(cells[:, 1])
        size_terms.append(
            F.l1_loss(out["size"][k, :, ys, xs].T, torch.from_numpy(sizes), reduction="sum")
        )
        offset_terms.append(
            F.l1_loss(out["offset"][k, :, ys, xs].T, torch.from_numpy(offsets), reduction="sum")
        )
    zero = out["size"].sum() * 0.0
    mask_weight = torch.tensor([0.5] + [2.0] * (out["mask"].shape[1] - 1))
    return {
        "heatmap": (pos_loss + neg_loss) / n_pos,
        "size": (sum(size_terms) if size_terms else zero) / n_pos,
        "offset": (sum(offset_terms) if offset_terms else zero) / n_pos,
        "mask": F.cross_entropy(out["mask"], semantic, weight=mask_weight, ignore_index=IGNORE),
    }


def load_all(data: Path | Sequence[Path], classes: tuple[str, ...] = CLASSES) -> list[Sample]:
    """The samples of one data set folder or of several (tables and piles), in order."""
    folders = [data] if isinstance(data, Path) else list(data)
    return [s for folder in folders for s in load_samples(Path(folder), classes)]


def train(
    data: Path | Sequence[Path],
    out_dir: Path,
    cfg: TrainConfig,
    progress: Callable[[int, int, dict[str, float]], None] | None = None,
    good_enough: Callable[[Path], bool] | None = None,
    check_every: int = 10,
    classes: Sequence[str] | None = None,
) -> dict:
    """Train from scratch; weights and ``config.json`` into ``out_dir``; the config returned.

    Reproducible: the seed fixes the initial weights and every crop, torch runs its
    deterministic algorithms on ``cfg.threads`` threads (fixed, whatever the machine has: a
    thread count changes how sums are split, and with it the last bits of the weights), so
    the same seed gives the same weights on a machine's 1 or 2 cores. Floating point still
    differs between CPU models. So a bar that must hold on any CPU is better a criterion:
    with ``good_enough``, the weights are saved every ``check_every`` epochs and the folder
    handed to it; training stops at the first check it passes (``stopped_at_epoch``), and
    ``cfg.epochs`` is the cap. ``classes``: what the model learns, in its output order,
    saved in ``config.json`` (which the detector reads back); by default the data sets'
    categories (:func:`data_classes`)."""
    threads_before = torch.get_num_threads()
    deterministic_before = torch.are_deterministic_algorithms_enabled()
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.threads)
    torch.use_deterministic_algorithms(True)
    try:
        names = tuple(classes) if classes is not None else data_classes(data)
        return _train(data, out_dir, cfg, progress, good_enough, max(1, check_every), names)
    finally:
        torch.use_deterministic_algorithms(deterministic_before)
        torch.set_num_threads(threads_before)


def _train(
    data, out_dir, cfg: TrainConfig, progress, good_enough, check_every: int,
    classes: tuple[str, ...],
) -> dict:  # fmt: skip
    rng = np.random.default_rng(cfg.seed)
    samples = load_all(data, classes)
    model = TinyTOP(cfg.width, len(classes))
    opt = torch.optim.AdamW(model.parameters(), cfg.lr, weight_decay=cfg.weight_decay)
    steps_per_epoch = max(1, math.ceil(len(samples) / cfg.batch))
    total = cfg.epochs * steps_per_epoch
    schedule = torch.optim.lr_scheduler.OneCycleLR(opt, cfg.lr, total_steps=total, pct_start=0.1)
    started = time.perf_counter()
    running: dict[str, float] = {}
    stopped_at = None
    model.train()
    for step in range(total):
        images, heat, weight, semantic, centres = _batch(samples, rng, cfg)
        parts = losses(model(images), heat, weight, semantic, centres)
        loss = parts["heatmap"] + parts["size"] + parts["offset"] + parts["mask"]
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()
        schedule.step()
        for k, v in parts.items():
            value = float(v.detach())
            running[k] = 0.95 * running.get(k, value) + 0.05 * value
        if progress is not None:
            progress(step + 1, total, running)
        epoch, end_of_epoch = divmod(step + 1, steps_per_epoch)
        if good_enough is not None and end_of_epoch == 0 and epoch % check_every == 0:
            _save(model, out_dir, cfg, len(samples), step + 1, started, running, data, None,
                  classes)  # fmt: skip
            if good_enough(out_dir):
                stopped_at = epoch
                break
            model.train()
    return _save(model, out_dir, cfg, len(samples), step + 1, started, running, data, stopped_at,
                 classes)  # fmt: skip


def _save(model, out_dir: Path, cfg: TrainConfig, images: int, steps: int, started: float,
          running: dict[str, float], data, stopped_at: int | None,
          classes: tuple[str, ...] = CLASSES) -> dict:  # fmt: skip
    out_dir.mkdir(parents=True, exist_ok=True)
    torch.save(model.state_dict(), out_dir / WEIGHTS)
    inference = copy.deepcopy(model).eval()
    fold_batch_norms(inference)
    onnx_model.export(inference, out_dir / WEIGHTS, out_dir / onnx_model.ONNX)
    summary = {
        "classes": list(classes),
        "width": cfg.width,
        "stride": STRIDE,
        "train": {
            **asdict(cfg),
            "images": images,
            "steps": steps,
            "stopped_at_epoch": stopped_at,
            "minutes": round((time.perf_counter() - started) / 60, 1),
            "final_losses": {k: round(v, 4) for k, v in running.items()},
            "data": str(data) if isinstance(data, Path) else [str(d) for d in data],
        },
    }
    (out_dir / CONFIG).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return summary
