"""The model card shipped beside the weights: what the model is, how it was made, how good."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from top_app.perception.dataset.spec import TARGET_KINDS

CLASSES_TEXT = (
    "card (ID-1 card, either side), box (gelatin box), coin (embossed or smooth); seed 001's "
    "bin objects: sauce_ketchup, sauce_egg, sauce_pepper (printed sauce packets), "
    "cracker_saltine, cracker_cheese, cracker_wheat (small printed cracker boxes), workpiece "
    "(a texture-less aluminium plate with a boss, either side up), pushpin (texture-less)"
)


def _table(metrics: dict[str, Any], baseline: dict[str, Any] | None) -> list[str]:
    """One row per class the set has labels of; the baseline's column where it was run."""
    head = (
        "| class | mAP@0.5 | mAP@0.5:0.95 | mask mAP@0.5 | recall | precision | centre error (mm) |"
    )
    if baseline:
        head += " baseline mAP@0.5 |"
    rows = [head, "|---|" + "---:|" * (7 if baseline else 6)]
    for cls in (c for c in TARGET_KINDS if c in metrics):
        m = metrics[cls]
        if m.get("recall") is None and m.get("precision") is None:
            continue  # the set has no labels of it (the tables hold no bin objects)
        row = (
            f"| {cls} | {m.get('map50')} | {m.get('map50_95')} | {m.get('mask_map50')} | "
            f"{m.get('recall')} | {m.get('precision')} | {m.get('center_error_mm')} |"
        )
        if baseline:
            row += f" {baseline.get(cls, {}).get('map50')} |"
        rows.append(row)
    return rows


TABLES_TEXT = (
    "domain-randomised tables (size, height, texture, tilt), lighting, head-camera poses as "
    "the HSR sees a table, card sides, coin surfaces, distractors (spam, mustard, look-alike "
    "shapes), deliberate occlusion, cards stacked on the box, sensor noise"
)
PILES_TEXT = (
    "bins of random size, colour and turn on a bench or the floor, filled by physics with "
    "one family (sauce packets, cracker boxes, workpieces, pushpins, TOP's card, box and "
    "coin) or a mix, three head-camera views of each pile from where the robot would stand, "
    "random light, sensor noise; a mostly hidden object is an ignore region"
)


def _sets(train: dict[str, Any]) -> list[dict[str, Any]]:
    return train.get("sets") or [
        {"scenes": "tables", "images": train["images"], "seed": train.get("data_seed", 0)}
    ]


def _names(train: dict[str, Any]) -> list[str]:
    return [s["scenes"].upper() for s in _sets(train)]


def _recipe(train: dict[str, Any]) -> list[str]:
    """One line per training set: the command that makes it and what it holds."""
    lines = []
    for s in _sets(train):
        flag = " --scenes piles" if s["scenes"] == "piles" else ""
        what = PILES_TEXT if s["scenes"] == "piles" else TABLES_TEXT
        lines.append(
            f"- Training set: `top dataset --out {s['scenes'].upper()}{flag} --images "
            f"{s['images']} --seed {s['seed']}` — {what}."
        )
    return lines


def write_model_card(
    path: Path,
    config: dict[str, Any],
    metrics: dict[str, Any],
    baseline: dict[str, Any],
    heldout: dict[str, Any],
    piles: dict[str, Any] | None = None,
    pile_set: dict[str, Any] | None = None,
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
        *_recipe(train),
        f"- Held-out set: `top dataset --split heldout --images {heldout['images']} --seed "
        f"{heldout['seed']}` — other seeds, over-representing occlusion of 30 % and more, "
        "stacking, box-versus-card look-alikes, far objects, tilted tables and coins.",
        *(
            [
                f"- Held-out piles: `top dataset --split heldout --scenes piles --images "
                f"{pile_set['images']} --seed {pile_set['seed']}` — other piles, every class.",
            ]
            if pile_set
            else []
        ),
        "",
        "## Training",
        "",
        f"`top train-detector --data {' '.join(_names(train))} --out models/detector/ "
        f"--epochs {train['epochs']} "
        f"--seed {train['seed']}`: {train['steps']} steps of batch {train['batch']} random "
        f"{train['crop'][1]}x{train['crop'][0]} crops, AdamW, one-cycle learning rate "
        f"{train['lr']}, {train['threads']} CPU threads; took {train['minutes']} minutes.",
        "",
        "## Held-out metrics (pycocotools), against the OpenCV colour-and-contour baseline",
        "",
        *_table(metrics, baseline),
        "",
        *(
            [
                "### Held-out piles (no baseline: it knows no bin objects)",
                "",
                *_table(piles, None),
                "",
            ]
            if piles
            else []
        ),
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
