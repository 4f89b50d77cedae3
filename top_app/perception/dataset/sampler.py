"""One scene from one seeded generator: targets, hard cases, distractors and decoys.

Why these cases: the thesis's detector missed the card behind a spam can, took the gelatin box
for a card, missed a card lying on the box and found coins only sometimes. Each image draws a
plan (occlusion, stacking, box-next-to-card, far, tilted table, coin, decoys) and builds it;
the heldout split aims for the hard cases far more often and never has none of them.
"""

from __future__ import annotations

import numpy as np

from top_app.perception.dataset.layout import (
    HELDOUT,
    TRAIN,
    random_rgba,
    sample_camera,
    sample_lighting,
    sample_plan,
    sample_room,
    sample_table,
)
from top_app.perception.dataset.placement import Layout, catalog_size
from top_app.perception.dataset.spec import RGBA, SceneSpec

POOL = {"card": 5, "box": 3, "coin": 4, "spam": 2, "mustard": 2}  # bodies per client
COIN_COLOURS = np.array([[184, 134, 62], [196, 160, 96]]) / 255.0
TARGET_RADIUS, CLUTTER_RADIUS = 0.18, 0.38


def _variant(rng: np.random.Generator, kind: str) -> dict[str, str]:
    if kind == "card":
        return {"side": str(rng.choice(["front", "back"]))}
    if kind == "coin":
        return {"surface": str(rng.choice(["embossed", "smooth"]))}
    return {}


def _count(lay: Layout, kind: str) -> int:
    return sum(b.kind == kind for b in lay.bodies)


def _target(rng: np.random.Generator, lay: Layout, kind: str, centre, radius: float) -> int | None:
    if _count(lay, kind) >= POOL[kind]:
        return None
    return lay.try_place(rng, kind, "target", centre, radius, **_variant(rng, kind))


def _targets(rng: np.random.Generator, lay: Layout, area: np.ndarray, plan: list[str]) -> None:
    """The planned cases first (far spot, card on box, card next to box, a coin), then fill."""
    if "far" in plan:
        _target(rng, lay, str(rng.choice(["card", "coin", "box"])), area, 0.03)
    if "stacked" in plan:
        box = _target(rng, lay, "box", area, TARGET_RADIUS)
        if box is not None:
            lay.stack(rng, "card", box, **_variant(rng, "card"))
    if "lookalike" in plan:
        box = _target(rng, lay, "box", area, TARGET_RADIUS)
        if box is not None:
            _target(rng, lay, "card", np.array(lay.bodies[box].local_xy), 0.16)
    if "coin" in plan:
        _target(rng, lay, "coin", area, TARGET_RADIUS)
    wanted = max(int(rng.integers(1, 5)), 1)
    kinds = ["card", "box", "coin"]
    weights = [0.4, 0.25, 0.35] if "coin" in plan else [0.5, 0.35, 0.15]
    for _ in range(wanted - sum(b.is_target for b in lay.bodies)):
        _target(rng, lay, str(rng.choice(kinds, p=weights)), area, TARGET_RADIUS)
    if not any(b.is_target for b in lay.bodies):  # tiny tables can refuse: one card anywhere
        _target(rng, lay, "card", area, 0.3)


def _prim_size(rng: np.random.Generator, shape: str, tall: bool) -> tuple[float, float, float]:
    h = float(rng.uniform(0.06, 0.2) if tall else rng.uniform(0.02, 0.15))
    if shape == "box":
        return float(rng.uniform(0.04, 0.14)), float(rng.uniform(0.03, 0.09)), h
    d = float(rng.uniform(0.03, 0.09))
    return d, d, (d if shape == "sphere" else h)


def _occluder(rng: np.random.Generator, lay: Layout, want: float) -> None:
    """Hide part of a target (a card where there is one, as in the thesis) behind something."""
    targets = [i for i, b in enumerate(lay.bodies) if b.is_target]
    cards = [i for i in targets if lay.bodies[i].kind == "card"]
    pick = cards if cards and rng.random() < 0.6 else targets
    target = int(rng.choice(pick))
    options: list[tuple[str, str, tuple[float, float, float], RGBA]] = []
    for kind in rng.permutation(["spam", "mustard", "box", "cylinder"]):
        if kind in POOL:
            if _count(lay, str(kind)) < POOL[str(kind)]:
                options.append((str(kind), "box", catalog_size(str(kind)), (1, 1, 1, 1)))
        else:
            size = _prim_size(rng, str(kind), tall=True)
            options.append(("prim", str(kind), size, random_rgba(rng)))
    lay.occlude(rng, target, options, want)


def _decoy_rgba(rng: np.random.Generator) -> RGBA:
    """A colour well away from the coin's brass, so a disc never looks like a coin."""
    while True:
        rgba = random_rgba(rng)
        if np.linalg.norm(COIN_COLOURS - np.array(rgba[:3]), axis=1).min() > 0.25:
            return rgba


def _clutter(rng: np.random.Generator, lay: Layout, area: np.ndarray, plan: list[str]) -> None:
    """YCB distractors and primitives anywhere near; decoys where the camera sees them."""
    clutter = {"visible": False, "spare_targets": True}
    for kind in ("spam", "mustard"):
        for _ in range(int(rng.choice([0, 1, 2], p=[0.5, 0.35, 0.15]))):
            if _count(lay, kind) < POOL[kind]:
                lay.try_place(rng, kind, "distractor", area, CLUTTER_RADIUS, **clutter)
    for _ in range(int(rng.integers(0, 6))):
        shape = str(rng.choice(["box", "cylinder", "sphere"]))
        size = _prim_size(rng, shape, tall=False)
        rgba = random_rgba(rng)
        lay.try_place(
            rng, "prim", "distractor", area, CLUTTER_RADIUS, size, shape=shape, rgba=rgba, **clutter
        )
    if "decoy" not in plan:
        return
    for _ in range(int(rng.integers(1, 4))):
        what = str(rng.choice(["flat", "disc", "block"]))
        if what == "flat":  # card-sized but plain
            shape = "box"
            size = (rng.uniform(0.05, 0.11), rng.uniform(0.03, 0.075), rng.uniform(0.0005, 0.003))
            rgba = random_rgba(rng) if rng.random() < 0.8 else (0.97, 0.97, 0.95, 1.0)
        elif what == "disc":
            d = rng.uniform(0.012, 0.035)
            shape, size, rgba = "cylinder", (d, d, rng.uniform(0.001, 0.004)), _decoy_rgba(rng)
        else:  # gelatin-box-sized block without its print
            shape = "box"
            size = (rng.uniform(0.06, 0.1), rng.uniform(0.05, 0.08), rng.uniform(0.02, 0.04))
            rgba = random_rgba(rng)
        size = tuple(float(s) for s in size)
        radius = TARGET_RADIUS + 0.05
        lay.try_place(
            rng, "prim", "decoy", area, radius, size, spare_targets=True, shape=shape, rgba=rgba
        )


def sample_scene(rng: np.random.Generator, split: str, width: int, height: int) -> SceneSpec:
    """Everything about one image, drawn from ``rng`` alone."""
    rates = HELDOUT if split == "heldout" else TRAIN
    plan = sample_plan(rng, rates, at_least_one=split == "heldout")
    got = None
    for attempt in range(40):
        if attempt == 20 and "far" in plan:
            plan.remove("far")  # a table that cannot be seen from 1 m away: drop the case
        table = sample_table(rng, plan)
        got = sample_camera(rng, table, "far" in plan, width, height)
        if got is not None:
            break
    if got is None:
        raise RuntimeError("no camera pose fits the sampled tables")
    camera, area = got
    lay = Layout(table, camera)
    _targets(rng, lay, area, plan)
    if "occlusion" in plan:
        _occluder(rng, lay, float(rng.uniform(*rates.want_visible)))
    _clutter(rng, lay, area, plan)
    room = sample_room(rng)
    lighting = sample_lighting(rng, rates.shadow)
    return SceneSpec(table, room, lighting, camera, lay.bodies, plan)
