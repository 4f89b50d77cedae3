"""Joint-space motion planning with OMPL over the base and the arm, the whole robot checked.

The state is the 8 moving joints (base x, y, yaw and the 5 arm joints); the head stays where
it is. OMPL plans in a real vector space scaled by the joint weights of ``robot_model``, so
its Euclidean distance is the weighted joint-space length (about metres of motion at the hand)
and one validity-checking resolution bounds how far any point of the robot moves between
checks: a 1 cm step does not tunnel through a 1 cm padding. The base yaw is unwrapped towards
the start, so the short way round is a straight line in the space.

Budgets are counted in collision checks (``CHECKS_PER_S`` per second of ``time_s``), with the
planning thread's CPU time only as a safety net far above any healthy solve
(:mod:`top_app.planning.budget`; hitting it is the reason ``wall_cap``), so a seed gives the
same path on a busy or slow machine as on an idle one. Collision checks run in Python
(``top bench`` states the rate it measures; about 7,800 a second on an idle 2-core AMD EPYC,
3,600 on a 2-core 2.0 GHz Xeon), and that decides the default; ``top bench`` measures the
planners side by side on the thesis's pick queries:

* ``DEFAULT`` ("informed-RRTstar", see :mod:`top_app.planning.informed`): OMPL's RRT* grown
  from the goal inside the bounding box of the informed ellipsoid (``informed.BOX`` times the
  straight line at first), each run stopped at its first solution and shortcut, restarted with
  the next seed in the box of the best cost so far, until within ``informed.GOOD_ENOUGH`` of
  the straight line (provably within 5 % of optimal), no longer improving, or out of budget.
  RRT-Connect only looks for a first path if three RRT* runs in the first box found none
  (never on the bench's queries). On the bench: 100 of 100 within 1 s, median 0.03 s, cost at
  most 4.7 % above the thesis preset's. ``"informed-RRTConnect"``, the previous default, is
  the same loop with RRT-Connect (at most 2.4 % above it).
* Plain RRT* (``"RRTstar"``) rewires eagerly from the start over the whole bounds: within a
  1 s budget it found no path for 31 of the bench's 100 queries, and its first paths are
  long. BIT* (lazy checks) is fast but ended up to 9 % above the thesis preset's cost; AORRTC
  matches that cost but spends its whole budget on every blocked query. RRT*, Informed RRT*,
  BIT* and AORRTC stay selectable; the optimising ones stop at a "good enough" cost
  (``GOOD_ENOUGH_OPTIMISING`` times the straight line) instead of spending their budget.
  AORRTC's paths are checked before use: OMPL 2.0.1's AORRTC returns a zero-length path when
  the straight line is free (and can loop if solved again), so a free straight line is
  returned in its place.
* ``planner="thesis"`` is the thesis's MoveIt setting (RRT*, 10 s, the whole budget, best of
  5 attempts), kept as the reference the default's costs are compared with. Its 10 s are a
  check budget like every other (``10 * CHECKS_PER_S`` checks an attempt), so it too gives the
  same path for a seed on any machine.

A straight move that is free is returned without planning. OMPL objects live only inside
:func:`_solve`, which returns plain lists (no "nanobind leaked" warnings, no reference cycles
through the checker).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from top_app.planning import informed
from top_app.planning.budget import Budget, Overrun
from top_app.planning.collision import CollisionWorld, Contact
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.planners import CHOICES, DEFAULT, PLANNERS
from top_app.planning.planners import THESIS as THESIS_NAME
from top_app.planning.plugin_planner import checked, plugin_path
from top_app.planning.robot_model import WEIGHTS, YAW, path_cost, weighted_distance, wrap_near
from top_app.planning.work import CHECKS_PER_S  # the check budget per second of ``time_s``
from top_app.plugins.loading import is_plugin
from top_app.robot.description import CONTROLLED, MOVING

N = len(MOVING)
Keep = Callable[[np.ndarray], bool]  # a test of a full configuration beside the collisions
#: the thesis's MoveIt configuration: RRT*, 10 s each, 5 attempts, no early stop
THESIS = {"planner": "RRTstar", "time_s": 10.0, "attempts": 5, "cost_threshold": 0.0}
#: weighted joint distance between two checked states: the padding, at most 1 cm, at least 5 mm
MAX_RESOLUTION, MIN_RESOLUTION = 0.01, 0.005
GOOD_ENOUGH_OPTIMISING = 1.5  # optimising planners stop at this multiple of the straight line
BASE_MARGIN = 0.4  # m the base may stray outside the box around start and goal
DRIVE_MARGIN = 1.5  # and for a drive, which may have to go round a whole table
HELD_SLACK = 1e-6  # rad or m: the interval a held joint is sampled in
YAW_MARGIN = math.pi / 2  # and rad the base may turn beyond the start and goal yaws
LIMIT_TOLERANCE = 1e-3  # start or goal this close beyond a joint limit is moved onto it
SIMPLIFY_ROUNDS = 3  # rounds of vertex reduction, partial shortcuts and collapsing
SHORTCUT_STEPS = (50, 10)  # partial shortcut attempts per round, and without improvement
LOG_LEVEL = ou.LOG_WARN
#: planner settings beyond OMPL's defaults (method name -> value)
PLANNER_PARAMS: dict[str, dict[str, float]] = {}


class PlanFailure(StrEnum):
    """Why there is no plan, the code the workers decide on; ``NONE`` ("") when there is one."""

    NONE = ""
    NO_IK = "no_ik"  # no collision-free configuration reaches the cup pose
    #: configurations reach the cup pose, and the caller's test refused every one (a pick's:
    #: the descent from it is blocked, or the lift after it)
    GOAL_REJECTED = "goal_rejected"
    START_IN_COLLISION = "start_in_collision"
    GOAL_IN_COLLISION = "goal_in_collision"
    TIMEOUT = "timeout"  # the checks are spent
    PLUGIN_PATH = "plugin_path"  # a planner plug-in's path collides or misses its ends
    WALL_CAP = "wall_cap"  # the CPU-time safety net ended a broken solve


#: the cup pose is out of the robot's reach, as far as a worker deciding what to try next can
#: tell: no configuration at all, or none its own test kept
UNREACHABLE = frozenset({PlanFailure.NO_IK, PlanFailure.GOAL_REJECTED})


@dataclass(frozen=True)
class PlanResult:
    """A planned path of full configurations (CONTROLLED order), or why there is none."""

    ok: bool
    path: list[np.ndarray] = field(default_factory=list)
    reason: PlanFailure = PlanFailure.NONE
    planning_wall_s: float = 0.0
    cost: float = math.inf  # weighted joint-space length
    planner: str = ""
    checks: int = 0  # collision checks spent (the budget's unit)
    contacts: tuple[Contact, ...] = ()  # what collides, for a start or goal in collision

    @property
    def details(self) -> tuple[str, ...]:
        """The contacts as the sentences reports show."""
        return tuple(str(c) for c in self.contacts)


def _resolve(
    planner: str, time_s: float, attempts: int, cost_threshold: float | None
) -> tuple[str, float, int, float | None]:
    if planner == THESIS_NAME:
        return (THESIS["planner"], THESIS["time_s"], THESIS["attempts"], THESIS["cost_threshold"])
    if planner not in PLANNERS and not is_plugin(planner):
        raise ValueError(f"unknown planner {planner!r}; choose from {CHOICES} or module:Class")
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
    keep: Keep | None = None,
) -> bool:
    """Whether the straight joint-space move from ``a`` to ``b`` (full configurations) is
    collision-free at every ``resolution`` step of weighted distance, ends included (and
    passes ``keep`` there, where given)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = max(1, math.ceil(weighted_distance(a[:N], b[:N]) / resolution))
    steps = (a + (b - a) * (k / n) for k in range(n + 1))
    return not any(world.in_collision(q, ignore) or not _kept(keep, q) for q in steps)


def _kept(keep: Keep | None, q: np.ndarray) -> bool:
    return keep is None or bool(keep(q))


def _bounds(
    world: CollisionWorld,
    start: np.ndarray,
    goal: np.ndarray,
    box: float | None,
    base_margin: float = BASE_MARGIN,
    base_only: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Weighted-space bounds: around start and goal (base margins, the arm's limits, or the
    arm held where it is for a drive), cut to the box around the ellipsoid of paths up to
    ``box`` times the straight line (if given)."""
    lo, hi = np.minimum(start, goal), np.maximum(start, goal)
    lo[:2], hi[:2] = lo[:2] - base_margin, hi[:2] + base_margin
    lo[YAW], hi[YAW] = lo[YAW] - YAW_MARGIN, hi[YAW] + YAW_MARGIN
    if base_only:  # OMPL wants a non-empty interval: a hair round the held value
        lo[3:], hi[3:] = start[3:] - HELD_SLACK, start[3:] + HELD_SLACK
    else:
        lo[3:], hi[3:] = world.limits.lower[3:N], world.limits.upper[3:N]
    lo, hi = lo * WEIGHTS, hi * WEIGHTS
    a, b = start * WEIGHTS, goal * WEIGHTS
    if box is not None and float(np.linalg.norm(b - a)) > 1e-9:
        low, high = informed.ellipsoid_box(a, b, box)
        lo, hi = np.maximum(lo, low), np.minimum(hi, high)
    return lo, hi


def _solve(
    world: CollisionWorld,
    start: np.ndarray,
    goal: np.ndarray,
    head: np.ndarray,
    planner: str,
    seed: int,
    threshold: float,
    budget: Budget,
    simplify: bool,
    resolution: float,
    ignore: Collection[str],
    box: float | None = None,
    enough: float = 0.0,
    params: dict[str, float | bool] | None = None,
    reverse: bool = False,
    base_margin: float = BASE_MARGIN,
    base_only: bool = False,
    keep: Keep | None = None,
) -> list[list[float]] | None:
    """One OMPL run in the scaled space; the path as plain lists of moving joints, or None.
    Shortcutting stops early once the path is no longer than ``enough``. ``params`` replace
    ``PLANNER_PARAMS``; with ``reverse`` the planner grows from the goal (a path is as free
    and as long either way) and the path is turned round."""
    ou.setLogLevel(ou.LOG_NONE)  # setSeed complains once any RNG exists; it still reseeds
    ou.RNG.setSeed(seed + 1)  # OMPL takes 0 as "no seed"
    # AORRTC logs an error for its zero-length path, which is checked for below
    ou.setLogLevel(ou.LOG_NONE if planner == "AORRTC" else LOG_LEVEL)
    lo, hi = _bounds(world, start, goal, box, base_margin, base_only)
    space = ob.RealVectorStateSpace(N)
    bounds = ob.RealVectorBounds(N)
    for i in range(N):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    weights, ignored = WEIGHTS.copy(), tuple(ignore)

    def valid(state) -> bool:
        budget.count()
        q = np.concatenate([np.array(state[0:N]) / weights, head])
        return not world.in_collision(q, ignored, check_limits=False) and _kept(keep, q)

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
    s, g = si.allocState(), si.allocState()
    s[0:N] = (start * WEIGHTS).tolist()
    g[0:N] = (goal * WEIGHTS).tolist()
    if reverse:
        s, g = g, s
    ss.setStartAndGoalStates(s, g)
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(threshold))
    ss.setOptimizationObjective(objective)
    algo = getattr(og, planner)(si)
    for key, value in (PLANNER_PARAMS.get(planner, {}) if params is None else params).items():
        getattr(algo, key)(value)
    ss.setPlanner(algo)
    ss.setup()
    budget.solving = True
    try:
        ss.solve(ob.PlannerTerminationCondition(budget.spent))
    except Overrun:
        return None
    finally:
        budget.solving = False
    if not ss.haveExactSolutionPath():
        return None
    path = ss.getSolutionPath()
    ends = path.getState(0)[0:N], path.getState(path.getStateCount() - 1)[0:N]
    if not (np.allclose(ends[0], s[0:N], atol=1e-6) and np.allclose(ends[1], g[0:N], atol=1e-6)):
        return None  # AORRTC's zero-length path (OMPL 2.0.1) or another broken one
    if planner == "AORRTC" and not all(
        si.checkMotion(path.getState(i), path.getState(i + 1))
        for i in range(path.getStateCount() - 1)
    ):
        return None
    if simplify:
        simplifier = og.PathSimplifier(si)
        for _ in range(SIMPLIFY_ROUNDS):  # deterministic for the seed: no time limit, no B-spline
            changed = simplifier.reduceVertices(path)
            changed = simplifier.partialShortcutPath(path, *SHORTCUT_STEPS) or changed
            changed = simplifier.collapseCloseVertices(path) or changed
            if not changed or path.length() <= enough:
                break
    out = [
        [v / w for v, w in zip(path.getState(i)[0:N], WEIGHTS, strict=True)]
        for i in range(path.getStateCount())
    ]
    return out[::-1] if reverse else out


def _threshold(name: str, cost_threshold: float | None, straight: float) -> float:
    """The cost at which a run stops: first solution for RRT-Connect, else the setting."""
    if name == "RRTConnect" or cost_threshold == math.inf:
        return math.inf
    if cost_threshold is None:
        good = informed.GOOD_ENOUGH if name in informed.SCHEMES else GOOD_ENOUGH_OPTIMISING
        return good * straight
    return cost_threshold if cost_threshold > 0 else 0.0


def plan(
    world: CollisionWorld,
    q_start: Sequence[float] | np.ndarray,
    q_goal: Sequence[float] | np.ndarray,
    planner: str = DEFAULT,
    time_s: float = 1.0,
    attempts: int = 1,
    seed: int = 0,
    cost_threshold: float | None = None,
    simplify: bool = True,
    *,
    resolution: float | None = None,
    ignore: Collection[str] = (),
    try_straight: bool = True,
    base_only: bool = False,
    keep: Keep | None = None,
) -> PlanResult:
    """A collision-free path from ``q_start`` to ``q_goal`` (full configurations, CONTROLLED
    order; the head is held at its start value, the goal yaw taken the short way round).

    ``planner``: one of ``PLANNERS`` (``DEFAULT`` unless told) or "thesis" (which overrides
    time, attempts and threshold). ``time_s`` is the budget of one attempt, counted as
    ``CHECKS_PER_S`` collision checks per second (deterministic), with a CPU-time safety
    net far above it (reason ``wall_cap``). The informed planners (the default) restart
    within ``attempts * time_s``; the others run ``attempts`` times (seeds ``seed``,
    ``seed + 1``, ...) and the cheapest path wins. ``cost_threshold``: None stops at
    ``informed.GOOD_ENOUGH`` (the informed ones) or ``GOOD_ENOUGH_OPTIMISING`` (the
    optimising planners) times the straight-line length, ``math.inf`` at the first solution,
    0 never (the whole budget); otherwise an absolute weighted length. With ``try_straight`` a
    collision-free straight move is returned without planning. ``resolution`` is the
    checking step (weighted joint distance; default from the padding); ``ignore`` names
    obstacles left out of every check. A start or goal within 1 mm (1 mrad) beyond a joint
    limit is moved onto the limit. ``base_only`` plans a drive: the arm held as it starts (the
    goal's arm is taken to be the start's), the base free within ``DRIVE_MARGIN`` of the box
    round start and goal, so that it can go round a whole table. ``path[0]`` may differ from
    ``q_start`` by that much. ``keep``: a test every configuration of the path must pass
    besides the collision checks (a carry's load on the seal); the ends must pass it.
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
    if base_only:
        q_goal[3:N] = q_start[3:N]
    q_goal[YAW] = wrap_near(float(q_goal[YAW]), float(q_start[YAW]))
    used = [0]
    budgets: list[Budget] = []

    def budget_of(seconds: float) -> Budget:
        budgets.append(Budget(seconds * CHECKS_PER_S, seconds))
        return budgets[-1]

    def result(
        ok: bool,
        path=(),
        reason: PlanFailure = PlanFailure.NONE,
        cost=math.inf,
        contacts: Sequence[Contact] = (),
        checks: int | None = None,
    ) -> PlanResult:
        elapsed = time.perf_counter() - t0
        spent = used[0] if checks is None else checks
        return PlanResult(ok, list(path), reason, elapsed, cost, name, spent, tuple(contacts))

    bad = world.contacts(q_start, ignore)
    if bad:
        return result(False, reason=PlanFailure.START_IN_COLLISION, contacts=bad)
    bad = world.contacts(q_goal, ignore)
    if bad:
        return result(False, reason=PlanFailure.GOAL_IN_COLLISION, contacts=bad)
    straight = weighted_distance(q_start[:N], q_goal[:N])
    if try_straight and motion_free(world, q_start, q_goal, resolution, ignore, keep):
        return result(True, [q_start.copy(), q_goal], cost=straight)
    threshold = _threshold(name, cost_threshold, straight)
    start, goal = q_start[:N].copy(), q_goal[:N].copy()

    common = {"world": world, "start": start, "goal": goal, "head": head, "simplify": simplify}
    common |= {"resolution": resolution, "ignore": ignore, "base_only": base_only, "keep": keep}
    common["base_margin"] = DRIVE_MARGIN if base_only else BASE_MARGIN
    restarting = name in informed.SCHEMES  # its runs stop at their first solution
    common["enough"] = threshold if restarting else 0.0  # the others shortcut to the end

    def solve(
        algo: str,
        k: int,
        budget: Budget,
        box: float | None,
        params: dict[str, float | bool] | None = None,
        reverse: bool = False,
    ) -> list[np.ndarray] | None:
        before = budget.used
        stop = math.inf if restarting or algo == "RRTConnect" else threshold
        raw = _solve(
            planner=algo,
            seed=seed + k,
            threshold=stop,
            budget=budget,
            box=box,
            params=params,
            reverse=reverse,
            **common,
        )
        used[0] += budget.used - before
        if raw is None:
            return None
        path = [np.concatenate([np.array(x), head]) for x in raw]
        if base_only:  # sampled within a hair of the held arm: held exactly
            for q in path:
                q[3:N] = q_start[3:N]
        path[0], path[-1] = q_start.copy(), q_goal.copy()  # exact ends, not float-rounded
        return path

    if is_plugin(name):
        return _by_plugin(name, world, q_start, q_goal, budget_of(attempts * time_s), common,
                          seed, result)  # fmt: skip
    candidates: list[list[np.ndarray]] = []
    if restarting:
        budget = budget_of(attempts * time_s)
        scheme = informed.SCHEMES[name]
        candidates = informed.restarts(scheme, solve, budget, threshold, straight, N)
    else:
        for k in range(attempts):
            path = solve(name, k, budget_of(time_s), None)
            if path is not None:
                candidates.append(path)
        if (
            not candidates
            and name == "AORRTC"
            and motion_free(world, q_start, q_goal, resolution, ignore, keep)
        ):
            candidates.append([q_start.copy(), q_goal])  # what AORRTC's broken path stood for
    if any(b.capped for b in budgets):  # a broken solve: its outcome is the clock's, say so
        return result(False, reason=PlanFailure.WALL_CAP)
    if not candidates:
        return result(False, reason=PlanFailure.TIMEOUT)
    best = min(candidates, key=lambda p: path_cost([q[:N] for q in p]))
    return result(True, best, cost=path_cost([q[:N] for q in best]))


def _by_plugin(
    ref: str,
    world: CollisionWorld,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    budget: Budget,
    common: dict,
    seed: int,
    result: Callable[..., PlanResult],
) -> PlanResult:
    """:func:`plan` by the planner plug-in ``ref`` (:mod:`top_app.planning.plugin_planner`)."""
    start, goal, head = common["start"], common["goal"], common["head"]
    ignore, keep, base_only = common["ignore"], common["keep"], common["base_only"]
    lo, hi = _bounds(world, start, goal, None, common["base_margin"], base_only)

    def free(q: np.ndarray) -> bool:
        full = np.concatenate([q, head])
        return not world.in_collision(full, ignore) and _kept(keep, full)

    path = plugin_path(ref, start, goal, (lo / WEIGHTS, hi / WEIGHTS), WEIGHTS,
                       common["resolution"], seed, budget, free)  # fmt: skip
    used = budget.used
    if budget.capped:
        return result(False, reason=PlanFailure.WALL_CAP, checks=used)
    if path is None:
        return result(False, reason=PlanFailure.TIMEOUT, checks=used)
    full = [np.concatenate([q, head]) for q in path]
    if base_only:  # the arm held, as the built-in planners hold it
        for q in full:
            q[3:N] = q_start[3:N]
    res = common["resolution"]
    if not checked(full, q_start, q_goal, lambda a, b: motion_free(world, a, b, res, ignore, keep)):
        return result(False, reason=PlanFailure.PLUGIN_PATH, checks=used)
    return result(True, full, cost=path_cost([q[:N] for q in full]), checks=used)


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
        wall_s = time.perf_counter() - t0
        return PlanResult(False, reason=PlanFailure.NO_IK, planning_wall_s=wall_s)
    last = None
    checks = 0
    for goal in goals[:max_goals]:
        last = plan(world, q_start, goal, **plan_kwargs)
        checks += last.checks
        if last.ok or last.reason is PlanFailure.WALL_CAP:  # a broken solve ends it: say so
            break
    assert last is not None
    return PlanResult(
        last.ok,
        last.path,
        last.reason,
        time.perf_counter() - t0,
        last.cost,
        last.planner,
        checks,
        last.contacts,
    )
