"""Randomised two-stage tries, seed 000's picking task (exactly four parts into a returnable
box) and seed 002's first stage: a bench of random height, a bin of shiny steel parts and the
returnable box on it at random places about ``missions/two_stage_nuts.yaml``'s, a random
number of parts dropped into the bin, the release point on the free middle of the bench.

- nuts: ISO 4032 M16 nuts (seed 000's simple nut, 34 g);
- bolts: ISO 4762 M5 x 20 bolts (seed 002's, and seed 000's bolt, 4.4 g).

The ranges keep every draw inside what the magnet reaches from the one stand with its base
near it (``docs/two-stage-picking.md``): a try's failure is the robot's, not the layout's.
The release height is the experiment's (its twins repeat the piles from other heights, the
seed's question of how crowded the parts land).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from top_app.experiments.layouts import Layout

BENCH_X = 0.7  # the bench's centre, map x; its front edge 0.25 m nearer the stand
BENCH_SIZE = (0.5, 1.4)
HEIGHT_M = (0.45, 0.55)
STAND_X = 0.15
BIN_INNER_M = (0.2, 0.24, 0.1)
BIN_AT_X = (-0.10, -0.06)  # the bin's centre in the bench's top frame
BIN_AT_Y = (0.25, 0.29)
BOX_AT_Y = (-0.34, -0.30)  # the returnable box's centre (x as the bin's)
BOX_INNER_M = (0.16, 0.16, 0.08)
RELEASE_X = (0.60, 0.64)  # map frame: the bench's middle, between the bin and the box
RELEASE_Y = (-0.05, -0.01)
WANTED = 4  # seed 000's picking task: exactly four into the box
RELEASE_HEIGHT_M = 0.10  # the shipped mission's (docs/two-stage-picking.md)
#: a fixture's grids (rows, holes a row) and turn: every hole to fill
FIXTURE_GRIDS = ((4, 4), (3, 4), (4, 3), (3, 3))
FIXTURE_YAW_DEG = 20.0


@dataclass(frozen=True)
class PartPile:
    what: str  # the label's noun
    type: str  # the catalog type
    count: tuple[int, int]  # parts in the bin
    #: the blind grab's force: the shipped mission's 25 N for nuts (a few a grab, the face
    #: holds one); 1.5 N for bolts, which at 25 N came up 13 to 18 at a time from a bin of
    #: 80 and at 1.5 N 3 to 5 (seed 002 grabbed 2 to 5)
    grab_force_n: float


PARTS = {
    "nuts": PartPile("nuts", "nut", (45, 70), 25.0),
    "bolts": PartPile("bolts", "bolt", (60, 100), 1.5),
}


def random_two_stage(
    rng: np.random.Generator,
    parts: str = "nuts",
    release_height_m: float = RELEASE_HEIGHT_M,
    fixture: bool = False,
) -> Layout:
    """One try of a two-stage experiment (``PARTS``), released from ``release_height_m``;
    ``fixture``: seed 002's, a fixture of 16 holes where the returnable box would stand, all
    of them to fill."""
    kind = PARTS[parts]
    height = round(float(rng.uniform(*HEIGHT_M)), 3)
    bin_x = round(float(rng.uniform(*BIN_AT_X)), 3)
    bin_y = round(float(rng.uniform(*BIN_AT_Y)), 3)
    box_y = round(float(rng.uniform(*BOX_AT_Y)), 3)
    release = [round(float(rng.uniform(*RELEASE_X)), 3), round(float(rng.uniform(*RELEASE_Y)), 3)]
    count = int(rng.integers(kind.count[0], kind.count[1] + 1))
    world: dict[str, Any] = {
        "tables": [{"name": "bench", "x": BENCH_X, "y": 0.0, "size": [*BENCH_SIZE, height]}],
        "bins": [
            {"name": "bin_a", "on": "bench", "at": [bin_x, bin_y],
             "inner_size": list(BIN_INNER_M), "marker_id": 3,
             "fill": [{"type": kind.type, "count": count}]},
            {"name": "returnable", "on": "bench", "at": [bin_x, box_y],
             "inner_size": list(BOX_INNER_M), "marker_id": 4},
        ],
    }  # fmt: skip
    target = {"into": "returnable"}
    wanted = WANTED
    if fixture:  # the block where the box stood, its marker's post towards the work area
        world["bins"].pop()
        grid = [int(v) for v in FIXTURE_GRIDS[int(rng.integers(len(FIXTURE_GRIDS)))]]
        yaw = round(float(rng.uniform(-FIXTURE_YAW_DEG, FIXTURE_YAW_DEG)), 1)
        world["fixtures"] = [{"name": "fixture", "on": "bench", "at": [bin_x, box_y],
                              "yaw_deg": yaw, "holes": grid, "marker_id": 5}]  # fmt: skip
        target = {"fixture": "fixture"}
        wanted = grid[0] * grid[1]
    gaze = [round(BENCH_X - BENCH_SIZE[0] / 2 + 0.02, 3), 0.0, height]
    waypoints = {"at_bench": {"x": STAND_X, "y": 0.0, "yaw_deg": 0, "gaze": gaze}}
    task = {
        "pick_from": "bin_a",
        "stand_at": "at_bench",
        "count": wanted,
        "two_stage": {
            "table": "bench", "stand_at": "at_bench", "release_at": release,
            "release_height_m": release_height_m, "sweep_m": 0.15,
            "grab_force_n": kind.grab_force_n, **target,
        },
    }  # fmt: skip
    drop = f"released from {100 * release_height_m:.0f} cm"
    label = f"{count} {kind.what}, bench {height:.2f} m, {drop}"
    if fixture:
        grid = world["fixtures"][0]["holes"]
        label += f", fixture {grid[0]}x{grid[1]} turned {world['fixtures'][0]['yaw_deg']} deg"
    extra = {
        "map": {"waypoints": waypoints, "start": "at_bench", "viewpoints": ["at_bench"]},
        "tasks": [task],
        "tool": "magnet",
    }
    return Layout(label, world, kind.type, extra)


random_nuts = partial(random_two_stage, parts="nuts")
random_bolts = partial(random_two_stage, parts="bolts")
#: seed 002's task on the same piles of bolts: the 16 holes of a fixture filled
random_fixture = partial(random_two_stage, parts="bolts", fixture=True)
#: the same piles released from higher: seed 000 chose its height by experiment
random_nuts_high = partial(random_two_stage, parts="nuts", release_height_m=0.2)
