"""The model card shipped beside the weights: what the model is, how it was made, how good."""

from __future__ import annotations

from pathlib import Path
from typing import Any

CLASSES_TEXT = "card (ID-1 card, either side), box (gelatin box), coin (embossed or smooth)"


def _table(metrics: dict[str, Any], baseline: dict[str, Any]) -> list[str]:
    rows = [
        "| class | mAP@0.5 | mAP@0.5:0.95 | mask mAP@0.5 | recall | precision "
        "| centre error (mm) | baseline mAP@0.5 |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for cls in ("card", "box", "coin"):
        m, b = metrics.get(cls, {}), baseline.get(cls, {})
        rows.append(
            f"| {cls} | {m.get('map50')} | {m.get('map50_95')} | {m.get('mask_map50')} | "
            f"{m.get('recall')} | {m.get('precision')} | {m.get('center_error_mm')} | "
            f"{b.get('map50')} |"
        )
    return rows


def write_model_card(
    path: Path,
    config: dict[str, Any],
    metrics: dict[str, Any],
    baseline: dict[str, Any],
    heldout: dict[str, Any],
) -> None:
    train = config["train"]
    lines = [
        "# TinyTOP detector — model card",
        "",
        "A small anchor-free detector with instance masks (CenterNet-style heatmaps, size and "
        "offset heads, a semantic mask head at stride 4), trained from scratch on the CPU on "
        "images rendered by TOP's own simulator. No pretrained weights, no downloaded data.",
        "",
        f"- **Classes:** {CLASSES_TEXT}.",
        "- **Input:** RGB head-camera frame, 640x480 (any size that is a multiple of 32).",
        "- **Output per instance:** class, score, box, mask.",
        f"- **Weights:** `tinytop.pt` ({config.get('weights_mb', '?')} MB, width "
        f"{config['width']}).",
        "",
        "## Data recipe",
        "",
        f"- Training set: `top dataset --out DATA --images {train['images']} --seed "
        f"{train.get('data_seed', 0)}` — domain-randomised tables (size, height, texture, "
        "tilt), lighting, head-camera poses as the HSR sees a table, card sides, coin "
        "surfaces, distractors (spam, mustard, look-alike shapes), deliberate occlusion, "
        "cards stacked on the box, sensor noise.",
        f"- Held-out set: `top dataset --split heldout --images {heldout['images']} --seed "
        f"{heldout['seed']}` — other seeds, over-representing occlusion of 30 % and more, "
        "stacking, box-versus-card look-alikes, far objects, tilted tables and coins.",
        "",
        "## Training",
        "",
        f"`top train-detector --data DATA --out models/detector/ --epochs {train['epochs']} "
        f"--seed {train['seed']}`: {train['steps']} steps of batch {train['batch']} random "
        f"{train['crop'][1]}x{train['crop'][0]} crops, AdamW, one-cycle learning rate "
        f"{train['lr']}, {train['threads']} CPU threads; took {train['minutes']} minutes.",
        "",
        "## Held-out metrics (pycocotools), against the OpenCV colour-and-contour baseline",
        "",
        *_table(metrics, baseline),
        "",
        "mAP follows the COCO protocol: every detection down to a score of 0.05, at most 100 "
        "per image. Recall, precision and the centre error are the operating point the robot "
        f"acts on: detections scoring at least {metrics.get('operating_threshold')} (the "
        "missions' default `detection_threshold`), matched one-to-one at IoU 0.5.",
        "",
        f"Latency per 640x480 frame, 2 CPU threads: {metrics.get('latency_ms')} ms "
        f"(baseline {baseline.get('latency_ms')} ms). Images evaluated: "
        f"{metrics.get('images')}.",
        "",
        "## Limits",
        "",
        "- Trained and tested on renders only: real photos would need fine-tuning.",
        "- Embossed coins are detected as coins; whether they can be held is the suction "
        "physics' business, not the detector's.",
    ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
