"""Randomised bin tries, seed 001's four experiments (its Table 1) and TOP's gelatin boxes:
a bench of random height, a shallow bin near its front edge at a random place and yaw, a
random number of the experiment's objects dropped into it, the grid beside it.

- A: sauce packets of three kinds, textured, orientation free;
- B: pushpins, texture-less, orientation free;
- C: cracker boxes of three kinds, textured, orientation required;
- D: flat metal workpieces, texture-less, front and back alike, orientation required;
- box: TOP's gelatin boxes, orientation required (the pile the bin work was developed on).

Every draw lies inside what the HSR reaches (docs/bin-picking.md: the forearm comes in over
the near wall, so the walls are 8 to 12 cm and the bin's near wall within 3 cm of the bench's
front edge; the bench 0.40 to 0.55 m high), so a try's failure is the robot's, not the
layout's: the feasibility of a bin try follows from these ranges, which the shipped bin
mission and the measurements of the reach bound, rather than from a check per draw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from top_app.experiments.layouts import Layout

BENCH_DEPTH_M = 0.5
BENCH_WIDTH_M = 1.4
HEIGHT_M = (0.40, 0.55)
WALL_M = (0.08, 0.12)
INNER_X_M = (0.26, 0.32)  # along the robot's view (the bench's depth)
INNER_Y_M = (0.30, 0.40)
NEAR_GAP_M = (0.0, 0.03)  # the bin's near wall from the bench's front edge
YAW_DEG = (-8.0, 8.0)
FRONT_EDGE_X = 0.45  # the bench's front edge, map frame (the robot stands at x = 0)
BIN_WALL_M = 0.01  # the bins' default wall thickness


@dataclass(frozen=True)
class PileKind:
    """What one experiment drops into the bin, and the grid it empties the bin into."""

    what: str  # the label's noun
    types: tuple[str, ...]  # catalog types, drawn with equal chances per object
    count: tuple[int, int]
    orientation: str  # required | free
    columns: int = 2
    rows: int = 3
    spacing_m: float = 0.15
    tool: str = "suction"  # the hand's tool (seed 001 built a small nozzle for its pushpins)


PILES = {
    "a": PileKind("packets", ("sauce_ketchup", "sauce_egg", "sauce_pepper"), (3, 6), "free",
                  3, 3, 0.11),
    "b": PileKind("pushpins", ("pushpin",), (4, 9), "free", 3, 3, 0.08, "nozzle"),
    "c": PileKind("cracker boxes", ("cracker_saltine", "cracker_cheese", "cracker_wheat"),
                  (2, 5), "required", 2, 3, 0.16),
    "d": PileKind("workpieces", ("workpiece",), (2, 6), "required", 2, 3, 0.13),
    "box": PileKind("boxes", ("box",), (2, 5), "required"),
}  # fmt: skip


def _fill(rng: np.random.Generator, kind: PileKind, count: int) -> list[dict[str, Any]]:
    """The fill list: ``count`` objects of the kind's types, runs of one type as one entry."""
    fill: list[dict[str, Any]] = []
    for name in (str(kind.types[int(rng.integers(len(kind.types)))]) for _ in range(count)):
        if fill and fill[-1]["type"] == name:
            fill[-1]["count"] += 1
        else:
            fill.append({"type": name, "count": 1})
    return fill


def random_bin_pile(rng: np.random.Generator, pile: str = "box") -> Layout:
    """One try of a bin experiment (``PILES``)."""
    kind = PILES[pile]
    height = float(rng.uniform(*HEIGHT_M))
    wall = float(rng.uniform(*WALL_M))
    lx, ly = float(rng.uniform(*INNER_X_M)), float(rng.uniform(*INNER_Y_M))
    gap = float(rng.uniform(*NEAR_GAP_M))
    yaw = float(rng.uniform(*YAW_DEG))
    count = int(rng.integers(kind.count[0], kind.count[1] + 1))
    bench_x = FRONT_EDGE_X + BENCH_DEPTH_M / 2
    # the bin's centre in the bench's top frame: its nearest corner ``gap`` behind the front
    # edge (the turned footprint's half extent along the bench's depth)
    ox, oy = lx + 2 * BIN_WALL_M, ly + 2 * BIN_WALL_M
    t = math.radians(yaw)
    half_x = ox / 2 * math.cos(t) + oy / 2 * abs(math.sin(t))
    bin_x = -BENCH_DEPTH_M / 2 + gap + half_x + 0.005
    # rounded like every drawn number: results.json keeps 4 digits, and its mission must be
    # the one that ran
    bin_y = round(0.35 + float(rng.uniform(-0.03, 0.03)), 3)
    world: dict[str, Any] = {
        "tables": [
            {"name": "bench", "x": bench_x, "y": 0.0,
             "size": [BENCH_DEPTH_M, BENCH_WIDTH_M, round(height, 3)]},
        ],
        "bins": [
            {"name": "bin_a", "on": "bench", "at": [round(bin_x, 3), round(bin_y, 3)],
             "yaw_deg": round(yaw, 1), "inner_size": [round(lx, 3), round(ly, 3), round(wall, 3)],
             "fill": _fill(rng, kind, count)},
        ],
    }  # fmt: skip
    # the gaze is in each stand's own frame: the bin and the grid straight ahead
    look_in = [round(bench_x + bin_x, 3), 0.0, round(height + 0.05, 3)]
    waypoints = {
        "at_bin": {"x": 0.0, "y": bin_y, "gaze": look_in},
        "at_grid": {"x": 0.0, "y": -0.28, "gaze": [0.6, 0.0, round(height, 3)]},
    }
    task = {
        "pick_from": "bin_a",
        "stand_at": "at_bin",
        "count": "all",
        "place_at": {
            "table": "bench",
            "stand_at": "at_grid",
            "grid": {"origin": [0.56, -0.4], "yaw_deg": 0, "columns": kind.columns,
                     "rows": kind.rows, "spacing_m": kind.spacing_m},
            "orientation": kind.orientation,
        },
    }  # fmt: skip
    label = (
        f"{count} {kind.what}, bench {height:.2f} m, walls {100 * wall:.0f} cm, yaw {yaw:+.0f} deg"
    )
    extra = {
        "map": {"waypoints": waypoints, "start": "at_bin", "viewpoints": ["at_bin"]},
        "tasks": [task],
    }
    if kind.tool != "suction":
        extra["tool"] = kind.tool
    return Layout(label, world, "pile", extra)


random_bin_boxes = partial(random_bin_pile, pile="box")
random_bin_a = partial(random_bin_pile, pile="a")
random_bin_b = partial(random_bin_pile, pile="b")
random_bin_c = partial(random_bin_pile, pile="c")
random_bin_d = partial(random_bin_pile, pile="d")
