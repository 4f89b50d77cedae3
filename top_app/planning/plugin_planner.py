"""A planner plug-in's turn: its query built from the planning scene, its budget counted like
every planner's, and its path checked before the robot may move it.

The plug-in sees the scene only through the query's ``is_free`` and ``motion_free``, each
configuration one collision check of the budget; a plug-in that goes on far past it is broken
off (``budget.Overrun``) and fails as ``timeout``. Its path must start at the start and end at
the goal (within 1e-6; the ends are then made exact) and be free at the checking resolution
along every segment, or the plan fails as ``plugin_path``.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from top_app.planning.budget import Budget, Overrun
from top_app.plugins.loading import PluginError, instance
from top_app.plugins.protocols import PlanningQuery
from top_app.robot.description import MOVING

Free = Callable[[np.ndarray], bool]


def plugin_path(
    ref: str,
    start: np.ndarray,
    goal: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
    weights: np.ndarray,
    resolution: float,
    seed: int,
    budget: Budget,
    free: Free,
) -> list[np.ndarray] | None:
    """The plug-in ``ref``'s path (moving joints only) from ``start`` to ``goal``, or None if
    it found none or ran past its budget; ``free`` tests a moving-joints configuration against
    the scene. Raises :class:`PluginError` for an answer that is not a path at all; whether a
    path is a good one is :func:`checked`'s to say."""
    n = len(MOVING)

    def is_free(q: np.ndarray) -> bool:
        budget.count()
        q = np.asarray(q, dtype=float)
        if q.shape != (n,) or not np.all(np.isfinite(q)):
            raise PluginError(f"planner {ref}: is_free got {q!r}, not {n} finite values")
        return free(q)

    def motion_free(a: np.ndarray, b: np.ndarray) -> bool:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        steps = max(1, int(np.ceil(np.linalg.norm((b - a) * weights) / resolution)))
        return all(is_free(a + (b - a) * (k / steps)) for k in range(steps + 1))

    query = PlanningQuery(
        MOVING, start.copy(), goal.copy(), bounds[0].copy(), bounds[1].copy(), weights.copy(),
        resolution, seed, int(budget.max_checks), is_free, motion_free, budget.spent,
    )  # fmt: skip
    budget.solving = True
    try:
        raw = instance("planner", ref).plan(query)
    except Overrun:
        return None
    finally:
        budget.solving = False
    if raw is None:
        return None
    try:
        path = [np.asarray(q, dtype=float).reshape(n) for q in raw]
    except (TypeError, ValueError) as exc:
        raise PluginError(f"planner {ref}: its path is not a list of {n}-value rows") from exc
    return path


def checked(path: list[np.ndarray], start: np.ndarray, goal: np.ndarray, free_segment) -> bool:
    """Whether ``path`` runs from ``start`` to ``goal`` and each segment is free (then its
    ends are made exact, in place)."""
    if len(path) < 2 or not all(np.all(np.isfinite(q)) for q in path):
        return False
    if not (np.allclose(path[0], start, atol=1e-6) and np.allclose(path[-1], goal, atol=1e-6)):
        return False
    path[0], path[-1] = start.copy(), goal.copy()
    return all(free_segment(a, b) for a, b in itertools.pairwise(path))
