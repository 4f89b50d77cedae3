"""Randomised bin tries (seed 001's experiments, here its experiment C: small printed boxes,
orientation required): a bench of random height, a shallow bin near its front edge at a
random place and yaw, a random number of gelatin boxes dropped into it, the grid beside it.

Every draw lies inside what the HSR reaches (docs/bin-picking.md: the forearm comes in over
the near wall, so the walls are 8 to 12 cm and the bin's near wall within 3 cm of the bench's
front edge; the bench 0.40 to 0.55 m high), so a try's failure is the robot's, not the
layout's: the feasibility of a bin try follows from these ranges, which the shipped bin
mission and the measurements of the reach bound, rather than from a check per draw.
"""

from __future__ import annotations

import math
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
BOXES = (2, 5)
FRONT_EDGE_X = 0.45  # the bench's front edge, map frame (the robot stands at x = 0)
GRID_SPACING_M = 0.15
BIN_WALL_M = 0.01  # the bins' default wall thickness


def random_bin_boxes(rng: np.random.Generator) -> Layout:
    """One try of experiment C: boxes, orientation required."""
    height = float(rng.uniform(*HEIGHT_M))
    wall = float(rng.uniform(*WALL_M))
    lx, ly = float(rng.uniform(*INNER_X_M)), float(rng.uniform(*INNER_Y_M))
    gap = float(rng.uniform(*NEAR_GAP_M))
    yaw = float(rng.uniform(*YAW_DEG))
    count = int(rng.integers(BOXES[0], BOXES[1] + 1))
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
             "fill": [{"type": "box", "count": count}]},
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
            "grid": {"origin": [0.56, -0.4], "yaw_deg": 0, "columns": 2, "rows": 3,
                     "spacing_m": GRID_SPACING_M},
            "orientation": "required",
        },
    }  # fmt: skip
    label = f"{count} boxes, bench {height:.2f} m, walls {100 * wall:.0f} cm, yaw {yaw:+.0f} deg"
    extra = {
        "map": {"waypoints": waypoints, "start": "at_bin", "viewpoints": ["at_bin"]},
        "tasks": [task],
    }
    return Layout(label, world, "pile", extra)
