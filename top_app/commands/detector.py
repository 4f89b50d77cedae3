"""``top dataset``, ``top train-detector`` and ``top eval-detector``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from top_app.commands.common import BadInput, check_seed
from top_app.commands.paths import output_dir, output_file
from top_app.output_files import write_text_atomic
from top_app.perception.detector.heldout import (
    HELDOUT_IMAGES,
    HELDOUT_SEED,
    PILE_HELDOUT_IMAGES,
    PILE_HELDOUT_SEED,
    default_heldout,
    default_pile_heldout,
    evaluate_both,
)
from top_app.robot.object_classes import DETECTOR_CLASSES as TARGET_KINDS
from top_app.robot.object_classes import WORK_TABLE_CLASSES as WORK_TABLE_KINDS


def dataset(args: argparse.Namespace) -> int:
    from top_app.perception.dataset import generate

    if args.images < 1:
        raise BadInput(f"--images must be at least 1, got {args.images}")
    if args.workers < 1:
        raise BadInput(f"--workers must be at least 1, got {args.workers}")
    check_seed(args.seed)
    output_dir(args.out, "--out")
    path = generate(
        Path(args.out),
        args.images,
        args.seed,
        split=args.split,
        workers=args.workers,
        scenes=args.scenes,
    )
    print(f"wrote {args.images} images and {path}")
    return 0


def _check_data(path: str | None) -> Path | None:
    """The data set folder, its annotations checked whole before any work (None: none given)."""
    from top_app.perception.dataset.check import DataSetError, check_data_set

    if path is None:
        return None
    try:
        check_data_set(Path(path))
    except DataSetError as exc:
        raise BadInput(f"--data {exc}") from None
    return Path(path)


def _check_model(path: str | None) -> Path | None:
    """A weights folder holding what the detector loads (None: the shipped one)."""
    from top_app.perception.detector.infer import CONFIG, WEIGHTS

    if path is None:
        return None
    folder = Path(path)
    if not folder.is_dir():
        raise BadInput(f"--model {path}: no such folder")
    missing = [name for name in (WEIGHTS, CONFIG) if not (folder / name).is_file()]
    if missing:
        raise BadInput(f"--model {path}: no {' or '.join(missing)} there (train-detector --out)")
    return folder


def _classes(model_dir: Path) -> tuple[str, ...]:
    config = json.loads((model_dir / "config.json").read_text(encoding="utf-8"))
    return tuple(config.get("classes", TARGET_KINDS))


def eval_detector(args: argparse.Namespace) -> int:
    from top_app.perception.detector.evaluate import write_json

    if args.write_card and args.data is not None:
        raise BadInput("--write-card scores the shipped held-out set: leave out --data")
    if args.json:
        output_file(args.json, "--json")
    model_dir = _check_model(args.model)
    if model_dir is not None and args.write_card and _classes(model_dir) == WORK_TABLE_KINDS:
        return _bolts_card(model_dir)  # the bolt detector: its own held-out set and card
    data = _check_data(args.data) or default_heldout()
    ours, base = evaluate_both(data, model_dir)
    print(
        f"{'':8} {'mAP@0.5':>9} {'mAP@.5:.95':>11} {'recall':>7} {'precision':>9} "
        f"{'centre mm':>10}   baseline mAP@0.5"
    )
    for cls in (c for c in TARGET_KINDS if c in ours):
        o, b = ours[cls], base.get(cls, {"map50": 0.0})
        print(
            f"{cls:8} {o['map50']:>9.3f} {o['map50_95']:>11.3f} {_num(o['recall']):>7.3f} "
            f"{_num(o['precision']):>9.3f} {_num(o['center_error_mm']):>10.2f}   "
            f"{b['map50']:.3f}"
        )
    print(
        f"mAP over every detection scoring 0.05 or more (COCO); recall, precision and centre "
        f"error at the operating threshold {ours['operating_threshold']}"
    )
    print(
        f"latency: {ours['latency_ms']} ms per frame (baseline {base['latency_ms']} ms), "
        f"{ours['images']} images from {data}"
    )
    if args.json:
        write_json(Path(args.json), ours, base)
        print(f"wrote {args.json}")
    if args.write_card:
        piles, _ = evaluate_both(default_pile_heldout(), model_dir)
        folder = write_card(model_dir, ours, base, piles)
        print(f"wrote {folder / 'config.json'} and {folder / 'MODEL_CARD.md'}")
    return 0


def _set_of(folder: Path) -> dict:
    """What made a data set folder: its scenes, image count and seed (for the model card)."""
    info = json.loads((folder / "annotations.json").read_text(encoding="utf-8"))["info"]
    return {"scenes": info.get("scenes", "tables"), "images": info["images"], "seed": info["seed"]}


def _num(value: float | None) -> float:
    return float("nan") if value is None else value


def write_card(model_dir: Path | None, ours: dict, base: dict, piles: dict) -> Path:
    """Store held-out scores (the tables, TOP's detector and the baseline; the piles) in the
    weights' config.json and rewrite their model card."""
    from top_app.perception.detector.infer import MODEL_DIR
    from top_app.perception.detector.model_card import write_model_card

    folder = model_dir or MODEL_DIR
    config = json.loads((folder / "config.json").read_text(encoding="utf-8"))
    config["heldout"] = {"detector": ours, "baseline": base, "piles": piles}
    write_text_atomic(folder / "config.json", json.dumps(config, indent=2) + "\n")
    write_model_card(
        folder / "MODEL_CARD.md",
        config,
        ours,
        base,
        {"images": HELDOUT_IMAGES, "seed": HELDOUT_SEED},
        piles,
        {"images": PILE_HELDOUT_IMAGES, "seed": PILE_HELDOUT_SEED},
    )
    return folder


def _bolts_card(out: Path) -> int:
    """A work-table model: scored on the held-out work table, beside the classical method."""
    from top_app.bench.bolts_card import score_and_write

    score_and_write(out)
    print(f"wrote {out / 'config.json'} and {out / 'MODEL_CARD.md'}")
    return 0


def train_detector(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from top_app.perception.detector.train import TrainConfig, train

    for key in ("epochs", "batch"):
        if getattr(args, key) < 1:
            raise BadInput(f"--{key} must be at least 1, got {getattr(args, key)}")
    width, crop = getattr(args, "width", 32), tuple(getattr(args, "crop", (256, 320)))
    threads = getattr(args, "threads", 2)
    if threads < 1:
        raise BadInput(f"--threads must be at least 1, got {threads}")
    if width < 4 or width % 4:
        raise BadInput(f"--width must be a multiple of 4 of at least 4, got {width}")
    if any(c < 32 or c % 32 for c in crop):
        raise BadInput(f"--crop must be two multiples of 32, got {list(crop)}")
    check_seed(args.seed)
    data = [_check_data(d) for d in args.data]
    out = output_dir(args.out, "--out")
    cfg = TrainConfig(epochs=args.epochs, seed=args.seed, batch=args.batch, width=width,
                      crop=crop, threads=threads)  # fmt: skip
    bar = tqdm(total=None, unit="step", desc="training")

    def progress(step: int, total: int, losses: dict[str, float]) -> None:
        bar.total = total
        bar.update(1)
        bar.set_postfix({k: f"{v:.3f}" for k, v in losses.items()})

    config = train(data, out, cfg, progress)
    bar.close()
    config["weights_mb"] = round((out / "tinytop.pt").stat().st_size / 1e6, 2)
    config["train"]["sets"] = [_set_of(d) for d in data]
    write_text_atomic(out / "config.json", json.dumps(config, indent=2) + "\n")
    if tuple(config["classes"]) == WORK_TABLE_KINDS:
        return _bolts_card(out)
    piles, _ = evaluate_both(default_pile_heldout(), out)
    write_card(out, *evaluate_both(default_heldout(), out), piles)
    print(f"wrote {out / 'tinytop.pt'}, config.json and MODEL_CARD.md")
    return 0
