"""``generate``: render a COCO data set of head-camera images, in parallel if asked.

Why per-image seeds: image ``i`` of split ``s`` with dataset seed ``k`` draws everything from
``image_seed(k, i, s)``, a 53-bit number derived by ``SeedSequence`` with the split in the
entropy (so train and heldout streams never coincide). An image is thus reproducible alone
(``render_image``) and a data set is the same for any number of workers.
"""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from tqdm import tqdm

from top_app.perception.dataset import annotate, coco, noise, piles, work_table
from top_app.perception.dataset.layout import HARD_CASES, TABLE_TEXTURE_SEEDS
from top_app.perception.dataset.renderer import SceneRenderer
from top_app.perception.dataset.sampler import sample_scene
from top_app.perception.dataset.spec import SceneSpec
from top_app.sim import textures

SPLITS = {"train": 0, "heldout": 1}
STREAM_SALT = 0x544F50  # "TOP"
MAX_ATTEMPTS = 4  # heldout: redraw a scene whose labels show no hard case
FORMAT_VERSION = 1
SCENES = ("tables", "piles", "work_table")


def image_seed(seed: int, index: int, split: str) -> int:
    """The seed of one image, below 2**53 so JSON readers keep it exact."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {list(SPLITS)}, not {split!r}")
    if seed < 0 or index < 0:
        raise ValueError("seed and index must be non-negative")
    a, b = np.random.SeedSequence([STREAM_SALT, SPLITS[split], seed, index]).generate_state(2)
    return ((int(a) << 32) | int(b)) >> 11


def _r(values: Any, nd: int = 6) -> list[float]:
    return [round(float(v), nd) for v in values]


def _scene_record(spec: SceneSpec) -> dict[str, Any]:
    cam, t, lt = spec.camera, spec.table, spec.lighting
    return {
        "camera": {
            "frame": "optical: x right, y down, z forward, in the world (z up)",
            "position": _r(cam.position),
            "quaternion_xyzw": _r(cam.quaternion, 8),
            "look_at": _r(cam.look_at),
            "fx": cam.fx,
            "fy": cam.fy,
            "cx": cam.cx,
            "cy": cam.cy,
        },
        "table": {
            "size": _r((t.length, t.width, t.height), 4),
            "yaw_deg": round(float(np.degrees(t.yaw)), 3),
            "tilt_axis": t.tilt_axis,
            "tilt_deg": round(t.tilt_deg, 3),
            "texture_seed": t.texture_seed,
        },
        "lighting": {
            k: (_r(v, 4) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(lt).items()
        },
        "plan": list(spec.plan),
    }


def render_image(
    renderer: SceneRenderer, seed_value: int, split: str, width: int = 640, height: int = 480
) -> tuple[np.ndarray, dict[str, Any], list[dict[str, Any]]]:
    """One image from its seed: noisy RGB, image record (no file name or id), annotations."""
    for attempt in range(MAX_ATTEMPTS):
        spec = sample_scene(np.random.default_rng([seed_value, attempt, 0]), split, width, height)
        rendered = renderer.render(spec)
        instances, hidden = annotate.label(spec, rendered, renderer)
        found = annotate.tags(spec, instances, rendered)
        if split != "heldout" or set(found) & set(HARD_CASES):
            break
    params = noise.sample_noise(np.random.default_rng([seed_value, 0, 1]))
    rgb = noise.apply_noise(rendered.rgb, params)
    record = {
        "width": width,
        "height": height,
        "seed": seed_value,
        "split": split,
        "tags": found,
        "attempt": attempt,
        "hidden_targets": hidden,
        **_scene_record(spec),
        "noise": params,
    }
    anns = [coco.mask_annotation(i.mask, i.kind, i.ignore, **i.extra) for i in instances]
    return rgb, record, anns


_WORKER: SceneRenderer | None = None


def _init_worker() -> None:
    global _WORKER
    _WORKER = SceneRenderer()


def _job(task: tuple) -> tuple[int, dict[str, Any], list[dict[str, Any]]]:
    assert _WORKER is not None
    return _write_one(_WORKER, *task)


def _write_one(
    renderer: SceneRenderer,
    index: int,
    seed: int,
    split: str,
    width: int,
    height: int,
    images_dir: str,
) -> tuple[int, dict[str, Any], list[dict[str, Any]]]:
    rgb, record, anns = render_image(renderer, image_seed(seed, index, split), split, width, height)
    name = f"{index:06d}.png"
    if not cv2.imwrite(str(Path(images_dir) / name), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {images_dir}/{name}")
    record = {"file_name": f"images/{name}", "dataset_seed": seed, "index": index, **record}
    return index, record, anns


def _job_pile(task: tuple) -> list[tuple[int, dict[str, Any], list[dict[str, Any]]]]:
    return _write_pile(*task)


def _write_pile(
    pile: int, seed: int, split: str, width: int, height: int, images_dir: str, images: int
) -> list[tuple[int, dict[str, Any], list[dict[str, Any]]]]:
    """The views of pile ``pile`` as images ``pile * VIEWS ...``, up to ``images`` in all."""
    out = []
    views = piles.render_pile(image_seed(seed, pile, split), width, height)
    for view, (rgb, record, anns) in enumerate(views):
        index = pile * piles.VIEWS + view
        if index >= images:
            break
        name = f"{index:06d}.png"
        if not cv2.imwrite(str(Path(images_dir) / name), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write {images_dir}/{name}")
        record = {"file_name": f"images/{name}", "dataset_seed": seed, "index": index,
                  "split": split, **record}  # fmt: skip
        out.append((index, record, anns))
    return out


def _job_work_table(task: tuple) -> tuple[int, dict[str, Any], list[dict[str, Any]]]:
    index, seed, split, width, height, out_dir = task
    seed_value = image_seed(seed, index, split)
    index, record, anns = work_table.write_work_table(
        index, seed_value, width, height, out_dir, bare=split == "heldout"
    )
    return index, {"dataset_seed": seed, "index": index, "split": split, **record}, anns


def _generate_work_table(
    results: list, seed: int, split: str, width: int, height: int, out_dir: Path,
    workers: int, bar: tqdm,
) -> None:  # fmt: skip
    """Fill ``results`` with work-table images (each in its own pybullet client)."""
    tasks = [(i, seed, split, width, height, str(out_dir)) for i in range(len(results))]
    for res in _each(_job_work_table, tasks, workers, chunksize=4):
        results[res[0]] = res
        bar.update()


def _each(job, tasks: list, workers: int, chunksize: int):
    """``job``'s result for each task, in any order: in a pool of spawned processes where
    more than one worker and one task, here otherwise."""
    many = workers > 1 and len(tasks) > 1
    pool = mp.get_context("spawn").Pool(min(workers, len(tasks))) if many else None
    try:
        if pool is None:
            yield from map(job, tasks)
        else:
            yield from pool.imap_unordered(job, tasks, chunksize=chunksize)
    finally:
        if pool is not None:
            pool.close()
            pool.join()


def _prepare_textures() -> None:
    """Write every texture once here, so parallel workers only read them."""
    textures.ensure_textures()
    for s in TABLE_TEXTURE_SEEDS:
        textures.table_texture_path(None, s)


def _generate_piles(
    results: list, seed: int, split: str, width: int, height: int, images_dir: Path,
    workers: int, bar: tqdm,
) -> None:  # fmt: skip
    """Fill ``results`` with the views of as many piles as the images need."""
    images = len(results)
    count = -(-images // piles.VIEWS)
    tasks = [(i, seed, split, width, height, str(images_dir), images) for i in range(count)]
    for views in _each(_job_pile, tasks, workers, chunksize=1):
        for res in views:
            results[res[0]] = res
            bar.update()


def generate(
    out_dir: Path,
    images: int,
    seed: int,
    split: str = "train",
    workers: int = 1,
    width: int | None = None,
    height: int | None = None,
    progress: bool = True,
    scenes: str = "tables",
) -> Path:
    """Write ``out_dir/images/NNNNNN.png`` and ``out_dir/annotations.json``; returns the JSON.

    ``workers > 1`` renders in spawned processes, each with its own pybullet client; the
    result does not depend on the worker count. Image ``file_name``s are relative to
    ``out_dir``; image ids are ``index + 1``. ``scenes="piles"`` renders bins filled by
    physics (``piles``), ``VIEWS`` images of each pile, instead of the table scenes;
    ``scenes="work_table"`` bolts dropped on a work table under the hand camera
    (``work_table``: classes bolt and bolt_head, 320x240 unless told; the held-out split
    keeps each image's bare table under ``bare/``). Tables and piles are 640x480 unless told.
    """
    if scenes not in SCENES:
        raise ValueError(f"scenes must be one of {', '.join(SCENES)}, not {scenes!r}")
    hand = scenes == "work_table"
    width = width or (work_table.HAND_CAMERA.width if hand else 640)
    height = height or (work_table.HAND_CAMERA.height if hand else 480)
    if images < 0 or workers < 1 or width < 16 or height < 16:
        raise ValueError("need images >= 0, workers >= 1 and an image of at least 16x16")
    image_seed(seed, 0, split)  # validates seed and split
    out_dir = Path(out_dir)
    images_dir = out_dir / "images"
    images_dir.mkdir(parents=True, exist_ok=True)
    _prepare_textures()
    tasks = [(i, seed, split, width, height, str(images_dir)) for i in range(images)]
    results: list[tuple[int, dict, list[dict]] | None] = [None] * images
    bar = tqdm(total=images, disable=not progress, desc=f"dataset {split}", unit="img")
    try:
        if scenes == "piles":
            _generate_piles(results, seed, split, width, height, images_dir, workers, bar)
        elif hand:
            _generate_work_table(results, seed, split, width, height, out_dir, workers, bar)
        elif workers == 1 or images <= 1:
            renderer = SceneRenderer()
            try:
                for task in tasks:
                    results[task[0]] = _write_one(renderer, *task)
                    bar.update()
            finally:
                renderer.close()
        else:
            ctx = mp.get_context("spawn")
            with ctx.Pool(min(workers, images), initializer=_init_worker) as pool:
                for res in pool.imap_unordered(_job, tasks, chunksize=1):
                    results[res[0]] = res
                    bar.update()
    finally:
        bar.close()
    records, annotations = [], []
    for res in results:
        assert res is not None
        if scenes == "piles":
            res[1]["tags"] = ["pile"]
        index, record, anns = res
        records.append({"id": index + 1, **record})
        annotations.extend({"image_id": index + 1, **a} for a in anns)
    info = {
        "description": f"TOP synthetic {'hand' if hand else 'head'}-camera images "
        "(pybullet TinyRenderer)",
        "version": FORMAT_VERSION,
        "split": split,
        "scenes": scenes,
        "seed": seed,
        "images": images,
        "width": width,
        "height": height,
        "min_visible_pixels": annotate.MIN_PIXELS,
        "min_visible_fraction": annotate.MIN_VISIBLE_FRACTION,
    }
    path = out_dir / "annotations.json"
    coco.write_coco(path, info, records, annotations, work_table.CATEGORIES if hand else None)
    return path
