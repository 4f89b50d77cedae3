"""Planning bench: seeded pick queries on desks 0.4 to 0.8 m deep, every planner on the same ones.

A query is the thesis's experiment (``shared/notes/hsr-facts.md``, chapter 5) on deeper desks
too, as users write them: the robot at its start pose in the neutral configuration, the goal
the pre-grasp 10 cm above a card lying at a random place and yaw anywhere on the reachable top
of a desk 0.8 m long and 0.4, 0.6 or 0.8 m deep (its front edge 0.61 m in front of the base,
as the thesis's), with nothing, a spam can, or a spam can and a mustard bottle beside the
card; places the arm cannot reach are drawn again. Obstacles reach the planner as perception
gives them: the desk as a ``TablePlane`` collision box and the objects as 1.5 cm voxels of
their visible surfaces. The goal is solved once per query (the nearest whole-body IK
solution), so every planner sees exactly the same start, goal and scene; queries depend only
on their seed.

The straight move is not tried (``try_straight=False``): it would hide the planners behind a
shortcut that most queries need no planner for; how many queries it would have solved is
reported beside. Costs are weighted joint-space lengths (``robot_model.path_cost``); the
motion time is the ruckig-timed duration of the path at the robot's limits.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from top_app.perception.obstacles import VoxelMap
from top_app.perception.table_plane import UP, TablePlane, plane_frame
from top_app.planning import planner as planning
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.timing import time_segments
from top_app.robot.description import CONTROLLED, NEUTRAL
from top_app.sim.object_catalog import object_type

DESK_X, DESK_SIZE = 0.81, np.array([0.4, 0.8, 0.72])  # the thesis's desk
DESK_TOP = float(DESK_SIZE[2])
DESK_FRONT = DESK_X - DESK_SIZE[0] / 2
DEPTHS = (0.4, 0.6, 0.8)  # desk depths, in turn (seed // 3): each with every scene
START = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])  # the start pose, neutral
PRE_GRASP = 0.10  # m above the card
DOWN = np.array([0.0, 0.0, -1.0])
SCENES = ("desk", "spam", "spam+mustard")
EDGE_M = 0.05  # a card's centre at least this far inside the desk's edges
BESIDE = (0.10, 0.16)  # m from the card's centre to an obstacle's
VOXEL = 0.015
BUDGET_S = 1.0
MAX_DRAWS = 100  # card places drawn for one query before giving up
#: the speed issue's: every query within its budget, median 50 ms, p95 300 ms, cost within
#: 5 % of the thesis preset's on the queries both solve
TARGETS = {
    "success_rate": 1.0,
    "median_planning_s": 0.05,
    "p95_planning_s": 0.3,
    "cost_vs_thesis": 1.05,
}


@dataclass(frozen=True)
class Query:
    """One pick query: the card's place, the obstacles' boxes, and the IK goal."""

    seed: int
    scene: str
    depth: float  # the desk's, m
    card: tuple[float, float, float]  # x, y, yaw
    obstacles: tuple[tuple[str, tuple[float, float, float], float], ...]  # kind, centre, yaw
    goal: np.ndarray


def desk_size(depth: float = DESK_SIZE[0]) -> np.ndarray:
    return np.array([depth, DESK_SIZE[1], DESK_TOP])


def desk_plane(depth: float = DESK_SIZE[0]) -> TablePlane:
    """The desk top, ``depth`` deep from the thesis desk's front edge, as ``find_table``
    reports it."""
    size = desk_size(depth)
    centre = np.array([DESK_FRONT + depth / 2, 0.0, DESK_TOP])
    hx, hy = size[:2] / 2
    hull = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return TablePlane(UP, DESK_TOP, plane_frame(UP, centre), size[:2].copy(), hull, 1000, 0.0)


def desk_world(padding: float = 0.01) -> CollisionWorld:
    """Floor and the thesis's desk; each query puts its own desk and voxels in."""
    world = CollisionWorld(padding=padding)
    world.add_floor()
    world.add_table("table", desk_plane())
    return world


def _set_desk(world: CollisionWorld, depth: float) -> None:
    world.remove("table")
    world.add_table("table", desk_plane(depth))


def _box_points(centre: np.ndarray, half: np.ndarray, yaw: float, step: float) -> np.ndarray:
    """Points on the top and side faces of an upright box turned by ``yaw`` (what a depth
    camera could see of it; the bottom lies on the desk)."""
    axes = [np.arange(-h, h + 1e-9, step) for h in half]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    face = np.abs(np.abs(grid) - half) < step / 2
    grid = grid[face[:, 0] | face[:, 1] | (face[:, 2] & (grid[:, 2] > 0))]
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return grid @ rot.T + centre


def obstacle_voxels(query: Query) -> VoxelMap:
    """The query's spam and mustard as perception's voxel map."""
    points = [np.zeros((0, 3))]
    for kind, centre, yaw in query.obstacles:
        half = np.array(object_type(kind).size_m) / 2
        points.append(_box_points(np.array(centre), half, yaw, 0.005))
    return VoxelMap.from_points(np.vstack(points), VOXEL)


def _footprint_radius(kind: str) -> float:
    return float(np.hypot(*object_type(kind).size_m[:2])) / 2


def _place_obstacles(
    rng: np.random.Generator, scene: str, card: tuple[float, float, float], depth: float
) -> tuple[tuple[str, tuple[float, float, float], float], ...] | None:
    """Spam (and mustard) beside the card, on the desk, clear of the card and of each other."""
    centre_x = DESK_FRONT + depth / 2
    kinds = {"desk": (), "spam": ("spam",), "spam+mustard": ("spam", "mustard")}[scene]
    placed: list[tuple[str, tuple[float, float, float], float]] = []
    card_r = float(np.hypot(*object_type("card").size_m[:2])) / 2
    for kind in kinds:
        r = _footprint_radius(kind)
        for _ in range(50):
            angle = rng.uniform(-math.pi, math.pi)
            d = rng.uniform(*BESIDE) + (r - 0.05)
            x, y = card[0] + d * math.cos(angle), card[1] + d * math.sin(angle)
            on_desk = abs(x - centre_x) < depth / 2 - r and abs(y) < DESK_SIZE[1] / 2 - r
            clear = math.hypot(x - card[0], y - card[1]) > r + card_r * 0.7
            clear &= all(
                math.hypot(x - c[0], y - c[1]) > r + _footprint_radius(k) for k, c, _ in placed
            )
            if on_desk and clear:
                z = DESK_TOP + object_type(kind).size_m[2] / 2
                placed.append((kind, (x, y, z), float(rng.uniform(0.0, math.pi))))
                break
        else:
            return None
    return tuple(placed)


def make_query(world: CollisionWorld, seed: int) -> Query:
    """The query of ``seed``: scenes cycle desk, spam, spam+mustard, and each round of three
    takes the next desk depth; places anywhere on the top are drawn until the obstacles fit
    and IK reaches the pre-grasp (deterministic for the seed)."""
    rng = np.random.default_rng(1000 + seed)
    scene = SCENES[seed % len(SCENES)]
    depth = DEPTHS[(seed // len(SCENES)) % len(DEPTHS)]
    half_y = DESK_SIZE[1] / 2 - EDGE_M
    for _ in range(MAX_DRAWS):
        card = (
            float(rng.uniform(DESK_FRONT + EDGE_M, DESK_FRONT + depth - EDGE_M)),
            float(rng.uniform(-half_y, half_y)),
            float(rng.uniform(0.0, math.pi)),
        )
        obstacles = _place_obstacles(rng, scene, card, depth)
        if obstacles is None:
            continue
        query = Query(seed, scene, depth, card, obstacles, np.zeros(0))
        with _scene(world, query):
            top = DESK_TOP + object_type("card").size_m[2]
            goals = solve_cup_pose(
                world, (card[0], card[1], top + PRE_GRASP), DOWN, card[2], START, seed=seed
            )
        if goals:
            return Query(seed, scene, depth, card, obstacles, goals[0])
    raise RuntimeError(f"no reachable pick query for seed {seed} in {MAX_DRAWS} draws")


@contextmanager
def _scene(world: CollisionWorld, query: Query) -> Iterator[CollisionWorld]:
    """The query's desk and voxels in the world for a while (one world serves every query)."""
    _set_desk(world, query.depth)
    world.add_voxel_map("voxels", obstacle_voxels(query))
    try:
        yield world
    finally:
        world.remove("voxels")
        _set_desk(world, DESK_SIZE[0])


#: what each planner name stands for, for reports
DESCRIPTIONS = {
    planning.DEFAULT: "RRT* grown from the goal in the informed box, first solution, shortcut, "
    "restarted in the box of the best cost until within 5 % of the straight line, no longer "
    "improving, or out of budget (RRT-Connect only if RRT* finds no first path in 3 tries)",
    "informed-RRTConnect": "the same restarts with RRT-Connect (the previous default)",
    "RRTstar": "OMPL RRT*, stops at a good-enough cost, shortcut",
    "RRTConnect": "OMPL RRT-Connect, first solution, shortcut",
    "InformedRRTstar": "OMPL Informed RRT*, stops at a good-enough cost, shortcut",
    "BITstar": "OMPL BIT*, stops at a good-enough cost, shortcut",
    "AORRTC": "OMPL AORRTC (asymptotically optimal RRT-Connect), whole budget, shortcut",
    "thesis": "the thesis's MoveIt setting: RRT*, 10 s on the clock, whole budget, best of 5, "
    "shortcut",
}
#: the variants side by side: name -> plan() settings (the thesis preset runs on a subset)
VARIANTS: dict[str, dict[str, Any]] = {
    planning.DEFAULT: {"planner": planning.DEFAULT},
    "informed-RRTConnect": {"planner": "informed-RRTConnect"},
    "RRTConnect": {"planner": "RRTConnect"},
    "RRTstar": {"planner": "RRTstar"},
    "BITstar": {"planner": "BITstar"},
    "AORRTC": {"planner": "AORRTC"},
    "thesis": {"planner": "thesis"},
}
QUICK_VARIANTS = (planning.DEFAULT, "RRTConnect", "RRTstar", "thesis")
QUERIES = {True: 12, False: 100}
THESIS_QUERIES = {True: 1, False: 5}  # the first queries whose straight move is blocked
RUCKIG_SEGMENTS = {True: 200, False: 1000}


def _quantile(values: list[float], q: float) -> float | None:
    return float(np.quantile(values, q)) if values else None


def _round(value: float | None, digits: int = 3) -> float | None:
    return None if value is None else round(value, digits)


def _motion_s(world: CollisionWorld, path: list[np.ndarray]) -> float:
    """How long the robot takes for the path, ruckig-timed at its limits."""
    return float(sum(s.duration for s in time_segments(path, world.limits)))


def run_queries(
    world: CollisionWorld, queries: list[Query], settings: dict[str, Any], seed: int = 0
) -> list[dict[str, Any]]:
    """One plan per query (the straight move not tried), as plain rows."""
    rows = []
    for query in queries:
        with _scene(world, query):
            result = planning.plan(
                world, START, query.goal, seed=seed + query.seed, try_straight=False, **settings
            )
        rows.append(
            {
                "seed": query.seed,
                "ok": result.ok,
                "reason": result.reason,
                "planning_s": result.planning_wall_s,
                "checks": result.checks,
                "cost": result.cost if result.ok else None,
                "waypoints": len(result.path),
                "motion_s": _motion_s(world, result.path) if result.ok else None,
                "path": result.path,
            }
        )
    return rows


def summarise(
    rows: list[dict[str, Any]], budget_s: float | None, reference: dict[int, float]
) -> dict[str, Any]:
    """Success, times, costs and the cost relative to the thesis preset on shared queries;
    ``budget_s`` None for the thesis preset (a reference for costs, not held to a time)."""
    ok = [r for r in rows if r["ok"]]
    times = [r["planning_s"] for r in rows]
    ratios = [r["cost"] / reference[r["seed"]] for r in ok if r["seed"] in reference]
    return {
        "queries": len(rows),
        "success_rate": round(len(ok) / len(rows), 3) if rows else None,
        "success_within_budget": round(
            sum(budget_s is None or r["planning_s"] <= budget_s for r in ok) / len(rows), 3
        ),
        "budget_s": budget_s,
        "median_planning_s": _round(_quantile(times, 0.5)),
        "p95_planning_s": _round(_quantile(times, 0.95)),
        "max_planning_s": _round(max(times) if times else None),
        "median_checks": int(np.median([r["checks"] for r in rows])) if rows else None,
        "median_cost": _round(_quantile([r["cost"] for r in ok], 0.5)),
        "median_motion_s": _round(_quantile([r["motion_s"] for r in ok], 0.5), 2),
        "median_waypoints": _round(_quantile([r["waypoints"] for r in ok], 0.5), 1),
        "thesis_shared_queries": len(ratios),
        "cost_vs_thesis_median": _round(_quantile(ratios, 0.5)),
        "cost_vs_thesis_max": _round(max(ratios) if ratios else None),
        "failures": [r["seed"] for r in rows if not r["ok"]],
    }


def ruckig_per_segment_ms(world: CollisionWorld, paths: list[list[np.ndarray]], n: int) -> float:
    """Median time to ruckig-time one segment: the planned paths' segments, then random
    joint-space segments within the limits, up to ``n``."""
    segments = [(a, b) for path in paths for a, b in itertools.pairwise(path)][:n]
    rng = np.random.default_rng(0)
    lim = world.limits
    lo = np.where(np.isfinite(lim.lower), lim.lower, -np.pi)
    hi = np.where(np.isfinite(lim.upper), lim.upper, np.pi)
    while len(segments) < n:
        segments.append((rng.uniform(lo, hi), rng.uniform(lo, hi)))
    times = []
    for a, b in segments:
        started = time.perf_counter()
        time_segments([a, b], lim)
        times.append((time.perf_counter() - started) * 1000)
    return float(np.median(times))


def measure(quick: bool = False, progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Every variant on the same seeded queries; the thesis preset on the first blocked ones."""
    started = time.perf_counter()
    say = progress or (lambda _: None)
    world = desk_world()
    try:
        queries = [make_query(world, seed) for seed in range(QUERIES[quick])]
        blocked = []
        for query in queries:
            with _scene(world, query):
                if not planning.motion_free(world, START, query.goal, 0.01):
                    blocked.append(query)
        subset = blocked[: THESIS_QUERIES[quick]]
        names = QUICK_VARIANTS if quick else tuple(VARIANTS)
        rows: dict[str, list[dict[str, Any]]] = {}
        for name in ("thesis", *[n for n in names if n != "thesis"]):
            say(f"planning: {name}")
            rows[name] = run_queries(world, subset if name == "thesis" else queries, VARIANTS[name])
        reference = {r["seed"]: r["cost"] for r in rows["thesis"] if r["ok"]}
        variants = {
            name: {
                "description": DESCRIPTIONS[name],
                **summarise(rows[name], None if name == "thesis" else BUDGET_S, reference),
            }
            for name in names
        }
        every = [r for name in rows for r in rows[name]]
        rate = sum(r["checks"] for r in every) / max(sum(r["planning_s"] for r in every), 1e-9)
        paths = [r["path"] for r in rows[planning.DEFAULT] if r["ok"]]
        ruckig_ms = ruckig_per_segment_ms(world, paths, RUCKIG_SEGMENTS[quick])
    finally:
        world.close()
    default = variants[planning.DEFAULT]
    checks = {
        "success_rate": default["success_within_budget"] >= TARGETS["success_rate"],
        "median_planning_s": (default["median_planning_s"] or 0) <= TARGETS["median_planning_s"],
        "p95_planning_s": (default["p95_planning_s"] or 0) <= TARGETS["p95_planning_s"],
        "cost_vs_thesis": (default["cost_vs_thesis_max"] or 0) <= TARGETS["cost_vs_thesis"],
        "ruckig_ms_per_segment": ruckig_ms < 1.0,
    }
    return {
        "default": planning.DEFAULT,
        "queries": len(queries),
        "scenes": {s: sum(q.scene == s for q in queries) for s in SCENES},
        "desk_depths": {f"{d:g}": sum(q.depth == d for q in queries) for d in DEPTHS},
        "straight_move_free": len(queries) - len(blocked),
        "thesis_subset": [q.seed for q in subset],
        "checks_per_s_budget": planning.CHECKS_PER_S,
        # what this machine managed: the thesis preset's 10 s mean this rate's checks only
        # on a machine that checks CHECKS_PER_S times a second (budgets never use the rate)
        "checks_per_s_measured": round(rate),
        "variants": variants,
        "ruckig_ms_per_segment": round(ruckig_ms, 4),
        "targets": {**TARGETS, "ruckig_ms_per_segment": 1.0},
        "meets_targets": checks,
        "wall_s": round(time.perf_counter() - started, 1),
    }


def _cell(value: Any, fmt: str = "{}") -> str:
    return "-" if value is None else fmt.format(value)


def markdown(section: dict[str, Any]) -> list[str]:
    """The planning section of ``bench.md``: one row per variant, then the verdicts."""
    v = section["variants"]
    d = v[section["default"]]
    met = section["meets_targets"]
    scenes = ", ".join(f"{n} {s}" for s, n in section["scenes"].items())
    depths = ", ".join(f"{n} {d}" for d, n in section["desk_depths"].items())
    lines = [
        "## Planning: seeded pick queries on desks 0.4 to 0.8 m deep (neutral to pre-grasp)",
        "",
        f"{section['queries']} queries ({scenes}; desks {depths} m deep); the straight move, "
        f"not tried, would have been free in {section['straight_move_free']}. Budget "
        f"{BUDGET_S:g} s = "
        f"{section['checks_per_s_budget']:,} collision checks (budgets count checks; the "
        f"wall clock is only a safety net); this machine checked "
        f"{section['checks_per_s_measured']:,} times a second while planning; "
        f"the thesis preset on the first {len(section['thesis_subset'])} blocked queries "
        f"({', '.join(map(str, section['thesis_subset']))}).",
        "",
        "| planner | queries | success in budget | median s | p95 s | median checks "
        "| median cost | cost / thesis (median, max) | median motion s |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in v.items():
        label = f"**{name}** (default)" if name == section["default"] else name
        lines.append(
            f"| {label} | {r['queries']} | {_cell(r['success_within_budget'], '{:.0%}')} "
            f"| {_cell(r['median_planning_s'])} | {_cell(r['p95_planning_s'])} "
            f"| {_cell(r['median_checks'], '{:,}')} | {_cell(r['median_cost'])} "
            f"| {_cell(r['cost_vs_thesis_median'])}, {_cell(r['cost_vs_thesis_max'])} "
            f"| {_cell(r['median_motion_s'])} |"
        )
    t = section["targets"]

    def verdict(key: str) -> str:
        return "meets" if met[key] else "MISSES"

    lines += [
        "",
        *(f"- {name}: {r['description']}." for name, r in v.items()),
        "",
        f"Default ({section['default']}): success {d['success_within_budget']:.0%} within "
        f"{BUDGET_S:g} s (target {t['success_rate']:.0%}: {verdict('success_rate')}); median "
        f"{d['median_planning_s']} s (target <= {t['median_planning_s']}: "
        f"{verdict('median_planning_s')}); p95 {d['p95_planning_s']} s (target <= "
        f"{t['p95_planning_s']}: {verdict('p95_planning_s')}); cost at most "
        f"{_cell(d['cost_vs_thesis_max'])} of "
        f"the thesis preset's (target <= {t['cost_vs_thesis']}: {verdict('cost_vs_thesis')}). "
        f"ruckig: {section['ruckig_ms_per_segment']} ms per segment (target < "
        f"{t['ruckig_ms_per_segment']} ms: {verdict('ruckig_ms_per_segment')}). Section "
        f"wall time {section['wall_s']} s.",
        "",
    ]
    return lines
