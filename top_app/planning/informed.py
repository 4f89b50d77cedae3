"""Informed restarts: the outer loop of the default planner (``planner.DEFAULT``).

A run of the scheme's OMPL planner samples only the bounding box of the informed set: the
ellipsoid with start and goal as foci that holds every path up to a given length (``BOX``
times the straight line at first, then the best cost so far). Each run stops at its first
solution, which is then shortcut; the next run, with the next seed, samples the box of the
best cost so far. The loop stops once the best path is within the threshold (``GOOD_ENOUGH``
times the straight line: a lower bound of the optimum, so the path is then provably within
5 % of optimal), after ``PATIENCE`` runs in a row gained under ``IMPROVEMENT``, or when the
budget (collision checks) is spent.

RRT* grows its tree from the goal: the pre-grasp sits among the obstacles and the start in
the open, and a single tree from the open end often misses the way in (on the bench's 20
blocked queries, 4 seeds each: 12 of 80 runs from the start found no path in the first box
within 800 checks, 1 of 80 from the goal, and none within 3,000). Only if ``first_tries``
RRT* runs find no first path in the first box does RRT-Connect look for one (there, then in
the full bounds); RRT* restarts from that path's box on.

Why the runs stop at their first solution: with collision checks in Python, shortcutting
improves a path far more per check than rewiring does. On the bench's 20 blocked queries,
RRT* in the first box left to rewire for 10,000 checks (2 s of budget) still had paths 1.77
times the straight line (median), while shortcutting a first path (about 2,000 checks)
brings it within a few percent. So RRT* rewires while it grows, and the restarts in ever
smaller informed boxes do the rest of the optimising. The thesis preset (RRT* rewiring for
10 s, five times) is the reference the bench compares the costs with.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from top_app.planning.budget import Budget
from top_app.planning.robot_model import path_cost

BOX = 1.3  # the first box holds every path up to this multiple of the straight line
GOOD_ENOUGH = 1.05  # the loop stops at this multiple of the straight-line length
PATIENCE, IMPROVEMENT = 2, 0.01  # it stops after 2 runs in a row that gained under 1 %


#: solve(algo, k, budget, box, params, reverse): one run of OMPL planner ``algo`` with seed
#: offset ``k`` in the informed box of ``box`` times the straight line (None: the full
#: bounds), from the goal if ``reverse``, stopping at its first solution, shortcut; the path
#: from start to goal, or None
Solve = Callable[
    [str, int, Budget, "float | None", "dict[str, float | bool]", bool], "list[np.ndarray] | None"
]


@dataclass(frozen=True)
class Scheme:
    """What an informed planner runs: ``algo`` (with ``params``) in every run; ``first_tries``
    runs of it in the first box before ``fallback`` (if any) looks for a first solution in
    that box, and then the full bounds; one run may spend ``share`` of the budget."""

    algo: str
    params: dict[str, float | bool] = field(default_factory=dict)
    share: float = 0.4
    first_tries: int = 1
    fallback: str | None = None
    reverse: bool = False  # ``algo`` grows its tree from the goal


#: RRT* tuned for few collision checks, measured on the bench's 20 blocked queries (4 seeds
#: each, first box, grown from the goal): a strong goal bias, as the other end is usually a
#: few steps away (median 250 checks to a first path, against 1,350 at OMPL's default of
#: 0.05); lazy checks of the candidate parents (``setDelayCC``, OMPL's default, kept
#: explicit) and OMPL's k-nearest rewiring. 79 of the 80 runs had a path within 800 checks,
#: so one run may spend 16 % of the budget and the first box gets three seeds.
RRTSTAR_PARAMS: dict[str, float | bool] = {"setGoalBias": 0.4, "setDelayCC": True}
SCHEMES: dict[str, Scheme] = {
    "informed-RRTstar": Scheme(
        "RRTstar", RRTSTAR_PARAMS, share=0.16, first_tries=3, fallback="RRTConnect", reverse=True
    ),
    "informed-RRTConnect": Scheme("RRTConnect"),
}


def ellipsoid_box(a: np.ndarray, b: np.ndarray, box: float) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box of the ellipsoid with foci ``a`` and ``b`` (``a != b``) and
    transverse diameter ``box`` times their distance: it holds every path up to that length."""
    d = float(np.linalg.norm(b - a))
    u = (b - a) / d
    major, minor = box * d / 2, math.sqrt(max(box * box - 1.0, 0.0)) * d / 2
    half = np.sqrt(major**2 * u**2 + minor**2 * (1.0 - u**2))
    mid = (a + b) / 2
    return mid - half, mid + half


def restarts(
    scheme: Scheme, solve: Solve, budget: Budget, threshold: float, straight: float, n: int
) -> list[list[np.ndarray]]:
    """Every path the runs found (``n`` moving joints first in each configuration); with a
    threshold of 0 the loop spends the whole budget."""
    total = budget.max_checks
    found: list[list[np.ndarray]] = []
    best = math.inf
    box: float | None = BOX
    k = idle = misses = 0
    while budget.used < total and not budget.capped:
        algo, params, reverse = scheme.algo, scheme.params, scheme.reverse
        if not found and misses >= scheme.first_tries and scheme.fallback is not None:
            algo, params, reverse = scheme.fallback, {}, False  # a first solution by other means
        budget.max_checks = min(total, budget.used + int(scheme.share * total))
        path = solve(algo, k, budget, box, params, reverse)
        budget.max_checks = total
        k += 1
        if path is None and not found and box is not None:
            misses += 1
            first_box_done = misses >= scheme.first_tries + (scheme.fallback is not None)
            if first_box_done:
                box = None  # nothing within the first box: widen to the full bounds
            continue
        cost = path_cost([q[:n] for q in path]) if path is not None else math.inf
        if path is not None:
            found.append(path)
        idle = 0 if cost < (1.0 - IMPROVEMENT) * best else idle + 1  # inf: no gain
        best = min(best, cost)
        if best <= threshold or (threshold > 0 and idle >= PATIENCE):
            break
        if found:
            box = best / straight if straight > 1e-9 else None
    return found
