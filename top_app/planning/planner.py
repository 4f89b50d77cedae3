"""Joint-space motion planning with OMPL over the base and the arm, the whole robot checked.

The state is the 8 moving joints (base x, y, yaw and the 5 arm joints); the head stays where
it is. OMPL plans in a real vector space scaled by the joint weights of ``robot_model``, so
its Euclidean distance is the weighted joint-space length (about metres of motion at the hand)
and one validity-checking resolution bounds how far any point of the robot moves between
checks: a 1 cm step does not tunnel through a 1 cm padding. The base yaw is unwrapped towards
the start, so the short way round is a straight line in the space.

The default is RRT-Connect, then shortcutting: with collision checks in Python (about 5-10k
per second on two busy cores) single-tree RRT* often finds no path at all within a second in
8 dimensions, while RRT-Connect plus shortcuts finds one in about 0.1-0.3 s at 1.3-1.9 times
the straight-line length. RRT*, Informed RRT*, BIT* and AORRTC stay selectable; the optimising
ones stop at a "good enough" cost (a multiple of the straight-line length) instead of spending
their whole budget. ``planner="thesis"`` is the thesis's MoveIt setting (RRT*, 10 s, the whole
budget, best of 5 attempts), kept for comparisons. A straight move that is free is returned
without planning. Runs are seeded and deterministic whenever they end on a cost or a first
solution rather than on the clock. OMPL objects live only inside :func:`_solve`, which returns
plain lists (no "nanobind leaked" warnings, no reference cycles through the checker).
"""

from __future__ import annotations

import math
import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.robot_model import (
    CONTROLLED,
    MOVING,
    WEIGHTS,
    YAW,
    path_cost,
    weighted_distance,
    wrap_near,
)

N = len(MOVING)
PLANNERS = ("RRTstar", "RRTConnect", "InformedRRTstar", "BITstar", "AORRTC")
#: the thesis's MoveIt configuration: RRT*, 10 s each, 5 attempts, no early stop
THESIS = {"planner": "RRTstar", "time_s": 10.0, "attempts": 5, "cost_threshold": 0.0}
#: weighted joint distance between two checked states: the padding, at most 1 cm, at least 5 mm
MAX_RESOLUTION, MIN_RESOLUTION = 0.01, 0.005
GOOD_ENOUGH = 1.5  # optimising planners stop at this multiple of the straight-line length
BASE_MARGIN = 0.4  # m the base may stray outside the box around start and goal
YAW_MARGIN = math.pi / 2  # and rad the base may turn beyond the start and goal yaws
LIMIT_TOLERANCE = 1e-3  # start or goal this close beyond a joint limit is moved onto it
SIMPLIFY_ROUNDS = 3  # rounds of vertex reduction, partial shortcuts and collapsing
SHORTCUT_STEPS = (50, 10)  # partial shortcut attempts per round, and without improvement
LOG_LEVEL = ou.LOG_WARN
#: planner settings beyond OMPL's defaults (method name -> value)
PLANNER_PARAMS: dict[str, dict[str, float]] = {}


@dataclass(frozen=True)
class PlanResult:
    """A planned path of full configurations (CONTROLLED order), or why there is none."""

    ok: bool
    path: list[np.ndarray] = field(default_factory=list)
    reason: str = ""  # "" | no_ik | start_in_collision | goal_in_collision | timeout
    planning_time_s: float = 0.0
    cost: float = math.inf  # weighted joint-space length
    planner: str = ""
    details: tuple[str, ...] = ()  # what collides, for a start or goal in collision


def _resolve(
    planner: str, time_s: float, attempts: int, cost_threshold: float | None
) -> tuple[str, float, int, float | None]:
    if planner == "thesis":
        return (THESIS["planner"], THESIS["time_s"], THESIS["attempts"], THESIS["cost_threshold"])
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; choose from {(*PLANNERS, 'thesis')}")
    return planner, time_s, attempts, cost_threshold


def default_resolution(world: CollisionWorld) -> float:
    """The checking step for a world: its padding, clamped to 5 mm - 1 cm."""
    return float(np.clip(world.padding, MIN_RESOLUTION, MAX_RESOLUTION))


def motion_free(
    world: CollisionWorld,
    a: np.ndarray,
    b: np.ndarray,
    resolution: float = MIN_RESOLUTION,
    ignore: Collection[str] = (),
) -> bool:
    """Whether the straight joint-space move from ``a`` to ``b`` (full configurations) is
    collision-free at every ``resolution`` step of weighted distance, ends included."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = max(1, math.ceil(weighted_distance(a[:N], b[:N]) / resolution))
    return not any(world.in_collision(a + (b - a) * (k / n), ignore) for k in range(n + 1))


def _solve(
    world: CollisionWorld,
    start: np.ndarray,
    goal: np.ndarray,
    head: np.ndarray,
    planner: str,
    time_s: float,
    seed: int,
    threshold: float,
    simplify: bool,
    resolution: float,
    ignore: Collection[str],
) -> list[list[float]] | None:
    """One OMPL run in the scaled space; the path as plain lists of moving joints, or None."""
    ou.setLogLevel(ou.LOG_NONE)  # setSeed complains once any RNG exists; it still reseeds
    ou.RNG.setSeed(seed + 1)  # OMPL takes 0 as "no seed"
    ou.setLogLevel(LOG_LEVEL)
    lo = np.minimum(start, goal)
    hi = np.maximum(start, goal)
    lo[:2], hi[:2] = lo[:2] - BASE_MARGIN, hi[:2] + BASE_MARGIN
    lo[YAW], hi[YAW] = lo[YAW] - YAW_MARGIN, hi[YAW] + YAW_MARGIN
    lim = world.limits
    lo[3:], hi[3:] = lim.lower[3:N], lim.upper[3:N]
    space = ob.RealVectorStateSpace(N)
    bounds = ob.RealVectorBounds(N)
    for i in range(N):
        bounds.setLow(i, float(lo[i] * WEIGHTS[i]))
        bounds.setHigh(i, float(hi[i] * WEIGHTS[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    weights, ignored = WEIGHTS.copy(), tuple(ignore)

    def valid(state) -> bool:
        x = np.array(state[0:N]) / weights
        return not world.in_collision(np.concatenate([x, head]), ignored, check_limits=False)

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
    s, g = si.allocState(), si.allocState()
    s[0:N] = (start * WEIGHTS).tolist()
    g[0:N] = (goal * WEIGHTS).tolist()
    ss.setStartAndGoalStates(s, g)
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(threshold))
    ss.setOptimizationObjective(objective)
    algo = getattr(og, planner)(si)
    for key, value in PLANNER_PARAMS.get(planner, {}).items():
        getattr(algo, key)(value)
    ss.setPlanner(algo)
    ss.setup()
    ss.solve(ob.timedPlannerTerminationCondition(time_s))
    if not ss.haveExactSolutionPath():
        return None
    path = ss.getSolutionPath()
    if simplify:
        simplifier = og.PathSimplifier(si)
        for _ in range(SIMPLIFY_ROUNDS):  # deterministic for the seed: no time limit, no B-spline
            changed = simplifier.reduceVertices(path)
            changed = simplifier.partialShortcutPath(path, *SHORTCUT_STEPS) or changed
            changed = simplifier.collapseCloseVertices(path) or changed
            if not changed:
                break
    out = [
        [v / w for v, w in zip(path.getState(i)[0:N], WEIGHTS, strict=True)]
        for i in range(path.getStateCount())
    ]
    return out


def plan(
    world: CollisionWorld,
    q_start: Sequence[float] | np.ndarray,
    q_goal: Sequence[float] | np.ndarray,
    planner: str = "RRTConnect",
    time_s: float = 1.0,
    attempts: int = 1,
    seed: int = 0,
    cost_threshold: float | None = None,
    simplify: bool = True,
    *,
    resolution: float | None = None,
    ignore: Collection[str] = (),
    try_straight: bool = True,
) -> PlanResult:
    """A collision-free path from ``q_start`` to ``q_goal`` (full configurations, CONTROLLED
    order; the head is held at its start value, the goal yaw taken the short way round).

    ``planner``: RRTConnect (default), RRTstar, InformedRRTstar, BITstar, AORRTC, or "thesis"
    (which overrides time, attempts and threshold). ``cost_threshold``: None stops the optimising
    planners at ``GOOD_ENOUGH`` times the straight-line length, ``math.inf`` at the first
    solution, 0 never (the whole ``time_s``); otherwise an absolute weighted length. Of
    ``attempts`` runs (seeds ``seed``, ``seed + 1``, ...) the cheapest path wins. With
    ``try_straight`` a collision-free straight move is returned without planning.
    ``resolution`` is the checking step (weighted joint distance; default from the padding);
    ``ignore`` names obstacles left out of every check. A start or goal within 1 mm (1 mrad)
    beyond a joint limit is moved onto the limit, so ``path[0]`` may differ from ``q_start``
    by that much.
    """
    t0 = time.perf_counter()
    if resolution is None:
        resolution = default_resolution(world)
    name, time_s, attempts, cost_threshold = _resolve(planner, time_s, attempts, cost_threshold)
    q_start = np.asarray(q_start, dtype=float).copy()
    q_goal = np.asarray(q_goal, dtype=float).copy()
    for q in (q_start, q_goal):
        if q.shape != (len(CONTROLLED),):
            raise ValueError(f"configurations must have {len(CONTROLLED)} values")
    # joint states read back from a robot may sit a hair beyond a limit: plan from inside
    lim = world.limits
    for q in (q_start, q_goal):
        near = np.abs(lim.clip(q) - q) <= LIMIT_TOLERANCE
        q[near] = lim.clip(q)[near]
    head = q_start[N:].copy()
    q_goal[N:] = head
    q_goal[YAW] = wrap_near(float(q_goal[YAW]), float(q_start[YAW]))

    def result(ok: bool, path=(), reason: str = "", cost=math.inf, details=()) -> PlanResult:
        return PlanResult(
            ok, list(path), reason, time.perf_counter() - t0, cost, name, tuple(details)
        )

    bad = world.collisions(q_start, ignore)
    if bad:
        return result(False, reason="start_in_collision", details=bad)
    bad = world.collisions(q_goal, ignore)
    if bad:
        return result(False, reason="goal_in_collision", details=bad)
    straight = weighted_distance(q_start[:N], q_goal[:N])
    if try_straight and motion_free(world, q_start, q_goal, resolution, ignore):
        return result(True, [q_start.copy(), q_goal], cost=straight)
    if cost_threshold is None:
        threshold = GOOD_ENOUGH * straight
    else:
        threshold = cost_threshold if cost_threshold > 0 else 0.0
    if name == "RRTConnect":
        threshold = math.inf  # not an optimising planner: its first solution is the answer
    best: list[np.ndarray] | None = None
    best_cost = math.inf
    for k in range(attempts):
        raw = _solve(
            world,
            q_start[:N].copy(),
            q_goal[:N].copy(),
            head,
            name,
            time_s,
            seed + k,
            threshold,
            simplify,
            resolution,
            ignore,
        )
        if raw is None:
            continue
        path = [np.concatenate([np.array(x), head]) for x in raw]
        path[0], path[-1] = q_start.copy(), q_goal.copy()  # exact ends, not float-rounded
        cost = path_cost([q[:N] for q in path])
        if cost < best_cost:
            best, best_cost = path, cost
    if best is None:
        return result(False, reason="timeout")
    return result(True, best, cost=best_cost)


def plan_to_cup_pose(
    world: CollisionWorld,
    q_start: Sequence[float] | np.ndarray,
    position: Sequence[float],
    axis: Sequence[float],
    yaw_of_long_side: float,
    *,
    max_goals: int = 3,
    **plan_kwargs,
) -> PlanResult:
    """IK for a cup pose, then :func:`plan` to the nearest solutions in turn (``max_goals``);
    reason ``no_ik`` when no collision-free configuration reaches the pose."""
    t0 = time.perf_counter()
    goals = solve_cup_pose(world, position, axis, yaw_of_long_side, q_start)
    if not goals:
        return PlanResult(False, reason="no_ik", planning_time_s=time.perf_counter() - t0)
    last = None
    for goal in goals[:max_goals]:
        last = plan(world, q_start, goal, **plan_kwargs)
        if last.ok:
            break
    assert last is not None
    return PlanResult(
        last.ok,
        last.path,
        last.reason,
        time.perf_counter() - t0,
        last.cost,
        last.planner,
        last.details,
    )
