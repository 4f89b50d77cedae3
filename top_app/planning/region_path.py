"""The magnet's path over the work table's regions (seed 000, section 3.4, "End-effector Path").

Nodes are the regions' centres (m, in the table's plane) with their part counts. Every two
nodes are joined by a straight edge costing its length, except that an edge passing within
the magnet's reach (``reach_m``, 0.05 m in the seed) of a third node's centre costs infinity:
the magnet would pull that node's parts along. A path visits a set of nodes whose counts sum
to exactly the number of parts wanted, picking each up in turn.

Optionally the path starts at ``start`` (where the hand comes from) and ends at ``end`` (above
the returnable box): the two legs then count in its cost and are blocked like any edge, by
every node but the one they reach. Leave them out (None) to plan between regions only, e.g.
when the hand descends onto the first region from above with the magnet still off.

Only centres are checked, as in the seed; widen ``reach_m`` by a part's radius to keep the
magnet off parts' edges. Two regions within reach of each other block every edge into either
but the one joining them, so a path takes both or neither (picking one would pull the other).

The search: with few candidate regions (``exact_max_regions``), an exact dynamic programme over
subsets (Held-Karp with the subsets' count sums as a bound) gives the cheapest path of all
subsets and orders; beyond, the seed's randomised search: a random set of nodes whose counts
sum to the number wanted, visited in a random order, ``iterations`` times, the cheapest kept.
Both are deterministic: the first needs no randomness, the second draws from ``seed``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

#: how far the seed's magnet reaches (m)
REACH_M = 0.05
#: up to this many candidate regions the search is exact (2^n subsets)
EXACT_MAX_REGIONS = 12
#: the exact search's table holds 2^n x n costs: no more than this many regions
EXACT_CAP = 20
#: the randomised search's draws, when not told
ITERATIONS = 5000


def _segment_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distances from points ``p`` (..., 2) to segments ``a``-``b`` (..., 2), broadcast."""
    d = b - a
    dd = np.sum(d * d, axis=-1)
    t = np.sum((p - a) * d, axis=-1) / np.where(dd > 0, dd, 1.0)
    t = np.clip(np.where(dd > 0, t, 0.0), 0.0, 1.0)
    return np.linalg.norm(a + t[..., None] * d - p, axis=-1)


def _legs(point: np.ndarray | None, centres: np.ndarray, reach_m: float) -> np.ndarray:
    """Cost of the straight leg from ``point`` to each centre (inf when blocked); zeros when
    there is no point."""
    n = len(centres)
    if point is None:
        return np.zeros(n)
    dist = _segment_distance(point[None, None, :], centres[:, None, :], centres[None, :, :])
    np.fill_diagonal(dist, np.inf)  # the node a leg reaches does not block it
    length = np.linalg.norm(centres - point, axis=1)
    return np.where((dist < reach_m).any(axis=1), np.inf, length)


@dataclass(frozen=True, eq=False)
class RegionGraph:
    """The complete graph over the regions, with the magnet's blocked edges at infinity.

    Given array-likes, it keeps read-only float arrays (``counts`` a tuple of ints).
    """

    centres: ArrayLike  # (n, 2), m, in the table's plane
    counts: Sequence[int]
    reach_m: float = REACH_M
    start: ArrayLike | None = None  # (2,), m
    end: ArrayLike | None = None  # (2,), m
    cost: np.ndarray = field(init=False, repr=False)  # (n, n) edge costs, inf on the diagonal
    start_cost: np.ndarray = field(init=False, repr=False)  # (n,), zeros without a start
    end_cost: np.ndarray = field(init=False, repr=False)  # (n,), zeros without an end

    def __post_init__(self) -> None:
        c = np.array(self.centres, dtype=float)
        if c.size == 0:
            c = np.zeros((0, 2))
        if c.ndim != 2 or c.shape[1] != 2:
            raise ValueError(f"centres must be n x 2, got shape {c.shape}")
        counts = tuple(int(k) for k in self.counts)
        if len(counts) != len(c):
            raise ValueError(f"{len(counts)} counts for {len(c)} centres")
        if any(k < 1 for k in counts):
            raise ValueError(f"every count must be >= 1, got {counts}")
        if not np.isfinite(c).all():
            raise ValueError("centres must be finite")
        if not (np.isfinite(self.reach_m) and self.reach_m >= 0):
            raise ValueError(f"reach_m must be finite and >= 0, got {self.reach_m}")
        start, end = (
            None if p is None else np.array(p, float).reshape(2) for p in (self.start, self.end)
        )
        a, b = c[:, None, None, :], c[None, :, None, :]
        dist = _segment_distance(a, b, c[None, None, :, :])  # (i, j, k)
        n = len(c)
        ends = np.eye(n, dtype=bool)
        dist[ends[:, None, :] | ends[None, :, :]] = np.inf  # i and j do not block their edge
        length = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=-1)
        cost = np.where((dist < self.reach_m).any(axis=2), np.inf, length)
        np.fill_diagonal(cost, np.inf)  # no edge from a region to itself
        for name, value in (
            ("centres", c),
            ("counts", counts),
            ("start", start),
            ("end", end),
            ("cost", cost),
            ("start_cost", _legs(start, c, self.reach_m)),
            ("end_cost", _legs(end, c, self.reach_m)),
        ):
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.counts)

    def path_cost(self, order: Sequence[int]) -> float:
        """The cost of visiting ``order``: start leg, edges, end leg (inf when one is blocked)."""
        if not order:
            raise ValueError("a path visits at least one region")
        idx = np.asarray(order, dtype=int)
        inner = float(self.cost[idx[:-1], idx[1:]].sum())
        return float(self.start_cost[idx[0]]) + inner + float(self.end_cost[idx[-1]])


@dataclass(frozen=True)
class RegionPath:
    """Regions to visit in order, their counts (summing to the number wanted) and the cost."""

    indices: tuple[int, ...]
    counts: tuple[int, ...]
    cost: float  # m, finite
    exact: bool  # found by the exact search: no cheaper path exists over the regions allowed
    singles_only: bool  # every region visited holds one part (``prefer_singles`` succeeded)

    def summary(self) -> dict[str, Any]:
        """Plain numbers for a report."""
        return {
            "indices": list(self.indices),
            "counts": list(self.counts),
            "cost_m": round(self.cost, 6),
            "exact": self.exact,
            "singles_only": self.singles_only,
        }


def _sums_reachable(counts: Sequence[int], required: int) -> bool:
    """Whether some subset of ``counts`` sums to exactly ``required`` (subset-sum, bitset)."""
    reach = 1
    for k in counts:
        reach |= reach << k
    return bool(reach >> required & 1)


def _exact(graph: RegionGraph, allowed: list[int], required: int) -> tuple[list[int], float]:
    """The cheapest path over subsets of ``allowed`` summing to ``required``: Held-Karp,
    ``best[mask, j]`` the cheapest path visiting ``mask`` and ending at ``j``; masks whose
    counts already reach ``required`` are not extended."""
    n = len(allowed)
    idx = np.asarray(allowed)
    counts = np.asarray([graph.counts[i] for i in allowed])
    cost = graph.cost[np.ix_(idx, idx)]
    full = 1 << n
    bits = (np.arange(full)[:, None] >> np.arange(n)) & 1
    sums = bits @ counts
    best = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, dtype=np.int16)
    best[1 << np.arange(n), np.arange(n)] = graph.start_cost[idx]
    for mask in range(1, full):
        if sums[mask] >= required or not np.isfinite(best[mask]).any():
            continue
        via = best[mask][:, None] + cost  # (from i, to j)
        frm = np.argmin(via, axis=0)
        to = np.flatnonzero((bits[mask] == 0) & (sums[mask] + counts <= required))
        new, val = mask | (1 << to), via[frm[to], to]
        better = val < best[new, to]
        best[new[better], to[better]] = val[better]
        parent[new[better], to[better]] = frm[to[better]]
    done = np.flatnonzero(sums == required)
    if done.size == 0:
        return [], np.inf
    total = best[done] + graph.end_cost[idx][None, :]
    flat = int(np.argmin(total))
    mask, j = int(done[flat // n]), flat % n
    if not np.isfinite(total.flat[flat]):
        return [], np.inf
    order: list[int] = []
    while j >= 0:
        order.append(int(idx[j]))
        mask, j = mask & ~(1 << j), int(parent[mask, j])
    return order[::-1], float(total.flat[flat])


def _randomised(
    graph: RegionGraph, allowed: list[int], required: int, rng: np.random.Generator, iterations: int
) -> tuple[list[int], float]:
    """The seed's search: each draw, a random order of the regions, taking each that still fits
    until the counts reach ``required`` (a random set in a random order); the cheapest kept."""
    best: list[int] = []
    best_cost = np.inf
    pool = np.asarray(allowed)
    for _ in range(iterations):
        chosen: list[int] = []
        total = 0
        for i in rng.permutation(pool):
            k = graph.counts[i]
            if total + k <= required:
                chosen.append(int(i))
                total += k
                if total == required:
                    break
        if total != required:
            continue
        c = graph.path_cost(chosen)
        if c < best_cost:
            best, best_cost = chosen, c
    return best, best_cost


def plan_path(
    graph: RegionGraph,
    required: int,
    *,
    seed: int | np.random.Generator = 0,
    iterations: int = ITERATIONS,
    exact_max_regions: int = EXACT_MAX_REGIONS,
    prefer_singles: bool = False,
) -> RegionPath | None:
    """The cheapest path found whose regions' counts sum to exactly ``required``.

    None when no set of regions sums to ``required`` or every path is blocked (with more than
    ``exact_max_regions`` candidates: none was found in ``iterations`` draws). Regions holding
    more than ``required`` parts are never candidates. ``prefer_singles`` (the seed's insight
    3: a several-part region's count is the unreliable one) first plans over single-part
    regions only, all regions still blocking edges, and over every region only when that
    finds nothing. ``seed`` feeds the randomised search alone; ``exact_max_regions=0`` forces it.
    """
    if required < 1:
        raise ValueError(f"required must be >= 1, got {required}")
    if iterations < 0 or not 0 <= exact_max_regions <= EXACT_CAP:
        raise ValueError(
            f"iterations ({iterations}) must be >= 0 and exact_max_regions "
            f"({exact_max_regions}) within 0..{EXACT_CAP}"
        )
    rng = np.random.default_rng(seed)
    tries = [True, False] if prefer_singles else [False]
    for singles in tries:
        limit = 1 if singles else required
        allowed = [i for i, k in enumerate(graph.counts) if k <= limit]
        if not _sums_reachable([graph.counts[i] for i in allowed], required):
            continue
        exact = len(allowed) <= exact_max_regions
        if exact:
            order, c = _exact(graph, allowed, required)
        else:
            order, c = _randomised(graph, allowed, required, rng, iterations)
        if order and np.isfinite(c):
            counts = tuple(graph.counts[i] for i in order)
            return RegionPath(tuple(order), counts, c, exact, all(k == 1 for k in counts))
    return None
