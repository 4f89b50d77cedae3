"""The bolt detector's evaluation and model card (``models/detector_bolts/``): seed 002's two
classes, bolt and bolt head, on the held-out work table, beside the classical method.

Why its own card: the table and bin detectors' cards speak of cards, boxes and the head
camera; this model sees a work table through the hand camera and is judged by what the
robot makes of its boxes (the bolts found, their heads and angles), which the bench measures
(``top_app.bench.bolts``) beside the background-difference method it may replace.
"""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path
from typing import Any

from top_app.perception.dataset.work_table import NEAR_SHARE

#: evaluate.py's centre error takes a focal length at 640 px width; the hand camera's 210 px
#: at 320 px is 420 there
HAND_FX_AT_640 = 420.0


def evaluate_bolts(model_dir: Path, data: Path) -> dict[str, Any]:
    """pycocotools' scores per class (bolt, bolt_head) of the model on a work-table set."""
    from top_app.perception.detector.evaluate import (
        COCO_MAX_DETECTIONS,
        COCO_SCORE_THRESHOLD,
        OPERATING_THRESHOLD,
        evaluate,
    )
    from top_app.perception.detector.infer import Detector

    detector = Detector(model_dir)
    return evaluate(
        lambda rgb: detector.detect(rgb, COCO_SCORE_THRESHOLD, top_k=COCO_MAX_DETECTIONS),
        data,
        fx=HAND_FX_AT_640,
        timed=lambda rgb: detector.detect(rgb, OPERATING_THRESHOLD),
    )


def machine() -> str:
    """This machine in words, for the card: CPU model and core count."""
    from top_app.bench.summary import cpu_model

    name = cpu_model() or platform.processor() or platform.machine()
    return f"{name}, {os.cpu_count()} cores"


def recipe(config: dict[str, Any], folder: Path) -> list[str]:
    """The commands that made the model and its scores, from what its config recorded."""
    from top_app.perception.detector.heldout import BOLT_HELDOUT_IMAGES, BOLT_HELDOUT_SEED

    train = config["train"]
    names = [Path(d).name.upper() for d in _data(train)]
    sets = train.get("sets") or [{"images": train["images"], "seed": "?"}]
    return [
        *(f"top dataset --scenes work_table --out {n} --images {s['images']} --seed {s['seed']}"
          for n, s in zip(names, sets, strict=True)),
        f"top train-detector --data {' '.join(names)} --out {folder} --width {train['width']} "
        f"--crop {train['crop'][0]} {train['crop'][1]} --epochs {train['epochs']} "
        f"--batch {train['batch']} --seed {train['seed']} --threads {train['threads']}",
        f"top eval-detector --model {folder} --write-card   # the held-out set: "
        f"--scenes work_table --split heldout --images {BOLT_HELDOUT_IMAGES} "
        f"--seed {BOLT_HELDOUT_SEED}",
    ]  # fmt: skip


def _data(train: dict[str, Any]) -> list[str]:
    data = train.get("data", [])
    return [data] if isinstance(data, str) else list(data)


def score_and_write(folder: Path) -> None:
    """Score the model in ``folder`` on the held-out work table (pycocotools and the bench
    beside the classical method) and write its config.json and MODEL_CARD.md."""
    from top_app.bench.bolts import compare
    from top_app.perception.detector.heldout import (
        BOLT_HELDOUT_IMAGES,
        BOLT_HELDOUT_SEED,
        default_bolt_heldout,
    )

    heldout = default_bolt_heldout()
    config = json.loads((folder / "config.json").read_text(encoding="utf-8"))
    write_bolts_card(
        folder,
        evaluate_bolts(folder, heldout),
        compare(heldout, folder),
        {"images": BOLT_HELDOUT_IMAGES, "seed": BOLT_HELDOUT_SEED},
        recipe(config, folder),
    )


def _coco_rows(metrics: dict[str, Any]) -> list[str]:
    rows = [
        "| class | mAP@0.5 | mAP@0.5:0.95 | mask mAP@0.5 | recall | precision "
        "| centre error (mm) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for cls in ("bolt", "bolt_head"):
        m = metrics[cls]
        rows.append(
            f"| {cls} | {m['map50']} | {m['map50_95']} | {m['mask_map50']} | {m['recall']} | "
            f"{m['precision']} | {m['center_error_mm']} |"
        )
    return rows


def write_bolts_card(
    folder: Path,
    metrics: dict[str, Any],
    comparison: dict[str, Any],
    heldout: dict[str, Any],
    commands: list[str],
) -> None:
    """Store the scores in ``config.json`` and write ``MODEL_CARD.md`` beside the weights."""
    from top_app.bench.bolts import table_rows
    from top_app.perception.detector.infer import inference_threads

    config = json.loads((folder / "config.json").read_text(encoding="utf-8"))
    config["weights_mb"] = round((folder / "tinytop.pt").stat().st_size / 1e6, 2)
    config["heldout"] = {"detector": metrics, "comparison": comparison, "set": heldout}
    (folder / "config.json").write_text(json.dumps(config, indent=2) + "\n", encoding="utf-8")
    train = config["train"]
    data_seed = (train.get("sets") or [{}])[0].get("seed", "?")
    where = config.get("machine") or machine()
    lines = [
        "# TinyTOP bolt detector (seed 002) — model card",
        "",
        "Seed 002's CNN, TOP's way: TinyTOP (CenterNet-style heatmaps, size and offset heads, "
        "a semantic mask head at stride 4) trained from scratch on the CPU on work-table "
        "images TOP renders. No pretrained weights, no downloaded data.",
        "",
        f"- **Classes:** {', '.join(config['classes'])} (the whole bolt, and its head).",
        "- **Input:** the hand camera's RGB frame, 320x240, f = 210 px, looking down at the "
        "work table from 0.22 to 0.38 m (the scan is at 0.3 m).",
        "- **Output per instance:** class, score, box, mask; "
        "`top_app/perception/work_table/bolt_detections.py` turns a frame's boxes into bolts "
        "on the table: the head box's centre, and seed 002's angle from it to the bolt box's "
        "centre, or (the default) the axis of the bolt's silhouette in its box where it agrees "
        "with that direction within 35 degrees. The bolt's mask is its shank only (the head "
        "class takes the head's pixels in the semantic mask head), hence its low mask mAP; "
        "the robot uses the boxes.",
        f"- **Weights:** `tinytop.pt` ({config['weights_mb']} MB, width {config['width']}).",
        "",
        "## How it was made",
        "",
        *(f"    {c}" for c in commands),
        "",
        f"- Training set: {train['images']} work-table images (seed {data_seed}): a 1.2 x 0.8 m "
        "table top with one of the table textures (tinted) or a plain colour, 1 to 10 M5 x 20 "
        f"bolts dropped one after another from 1 to 6 cm, {round(100 * NEAR_SHARE)} % of them "
        "beside or across one already lying (pairs touch, cross, lie side by side), at times a "
        "nut and small blocks, random light, the data set's sensor noise; mostly hidden bolts "
        "are ignore regions.",
        f"- Training: {train['steps']} steps of batch {train['batch']} random "
        f"{train['crop'][1]}x{train['crop'][0]} crops, AdamW, one-cycle learning rate "
        f"{train['lr']}, {train['threads']} CPU threads, seed {train['seed']}; "
        f"{train['minutes']} minutes of wall time on {where}.",
        f"- Held-out set: {heldout['images']} images of seed {heldout['seed']} (other image "
        "seeds), each with its bare table from the same camera.",
        "",
        "## Held-out detection metrics (pycocotools)",
        "",
        *_coco_rows(metrics),
        "",
        "mAP over every detection scoring 0.05 or more (COCO); recall, precision and centre "
        f"error at the operating threshold {metrics['operating_threshold']}. Latency: "
        f"{metrics['latency_ms']} ms per 320x240 frame on {inference_threads()} torch "
        f"thread(s), {where}.",
        "",
        "## Bolts on the table, beside the classical method (`top bench`)",
        "",
        *table_rows(comparison),
        "",
        f"{comparison['images']} held-out images, detections at score "
        f"{comparison['threshold']}; the scoring is in `top_app/bench/bolts.py` (`top bench` "
        "runs it, `--quick` on the first 12 images). Milliseconds per frame: the method's own "
        f"work (the CNN's includes the detector), {inference_threads()} torch thread(s).",
        "",
        "## Limits",
        "",
        "- Renders only: real photos of shiny bolts would need fine-tuning.",
        "- A bolt 0.38 m below the camera is 14 px long and its head 6 px: boxes a pixel off "
        "turn the angle by several degrees (the head and bolt centres are 7 px apart at 0.3 m).",
    ]
    (folder / "MODEL_CARD.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
