"""Seed 000's end-effector path over the work table's regions: exact sums, the magnet's reach,
impossibility, determinism, and the exact search against brute force and the seed's search."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from top_app.planning.region_path import RegionGraph, RegionPath, plan_path


def brute_force(graph: RegionGraph, required: int) -> float:
    """The cheapest cost over every subset summing to ``required`` and every order of it."""
    best = math.inf
    n = len(graph)
    for size in range(1, n + 1):
        for subset in itertools.combinations(range(n), size):
            if sum(graph.counts[i] for i in subset) == required:
                for order in itertools.permutations(subset):
                    best = min(best, graph.path_cost(order))
    return best


def scattered(n: int, seed: int) -> RegionGraph:
    """``n`` regions scattered over a 0.6 m table, counts 1 to 3, start and box off its edge."""
    rng = np.random.default_rng(seed)
    return RegionGraph(
        rng.uniform(0, 0.6, (n, 2)),
        rng.integers(1, 4, n),
        start=(-0.2, 0.3),
        end=(0.8, 0.3),
    )


def check(path: RegionPath | None, graph: RegionGraph, required: int) -> RegionPath:
    assert path is not None
    assert sum(path.counts) == required
    assert path.counts == tuple(graph.counts[i] for i in path.indices)
    assert len(set(path.indices)) == len(path.indices)
    assert path.cost == pytest.approx(graph.path_cost(path.indices))
    assert math.isfinite(path.cost)
    return path


@pytest.mark.parametrize("required", [1, 4, 5, 9])
def test_the_paths_counts_add_up_to_the_number_wanted(required):
    g = RegionGraph(
        [(0.0, 0.0), (0.2, 0.05), (0.4, 0.0), (0.1, 0.3), (0.35, 0.3), (0.6, 0.2), (0.5, 0.45)],
        [1, 2, 1, 3, 1, 2, 1],
    )
    check(plan_path(g, required), g, required)


def test_an_edge_within_a_third_regions_reach_is_infinite_and_avoided():
    # a and b lie 0.3 m apart with a four-nut region c 1 cm off the line between them
    a, b, c, d = (0.0, 0.0), (0.3, 0.0), (0.15, 0.01), (0.15, 0.2)
    g = RegionGraph([a, b, c, d], [1, 1, 4, 1])
    assert math.isinf(g.cost[0, 1]) and math.isinf(g.cost[1, 0])
    assert g.cost[0, 3] == pytest.approx(math.dist(a, d))
    assert g.cost[0, 2] == pytest.approx(math.dist(a, c))  # an edge's own ends never block it
    path = check(plan_path(g, 3), g, 3)
    assert path.indices in ((0, 3, 1), (1, 3, 0))  # round by d, never straight over c
    assert path.cost == pytest.approx(2 * math.dist(a, d))
    # just outside the reach the straight edge is open again
    far = RegionGraph([a, b, (0.15, 0.051), d], [1, 1, 4, 1])
    assert far.cost[0, 1] == pytest.approx(0.3)


def test_start_and_end_legs_count_and_are_blocked_like_edges():
    centres = [(0.0, 0.0), (0.2, 0.0), (0.4, 0.0)]
    g = RegionGraph(centres, [1, 1, 1], start=(-0.3, 0.0), end=(0.7, 0.0))
    path = check(plan_path(g, 3), g, 3)
    assert path.indices == (0, 1, 2)
    assert path.cost == pytest.approx(1.0)
    # the leg from the start to the far region passes over the near one
    assert math.isinf(g.start_cost[2]) and math.isinf(g.end_cost[0])
    # one part alone: every region's legs cross another region on the way in or out
    assert plan_path(g, 1) is None
    no_start = RegionGraph(centres, [1, 1, 1], end=(0.7, 0.0))
    assert check(plan_path(no_start, 1), no_start, 1).indices == (2,)


def test_none_when_no_set_sums_to_the_number_or_every_path_is_blocked():
    g = RegionGraph([(0.0, 0.0), (0.3, 0.0), (0.0, 0.3)], [2, 2, 2])
    assert plan_path(g, 3) is None
    assert plan_path(g, 7) is None
    assert plan_path(RegionGraph(np.zeros((0, 2)), []), 1) is None
    # the only set, {a, b}, must cross the five-nut region between them
    blocked = RegionGraph([(0.0, 0.0), (0.3, 0.0), (0.15, 0.0)], [1, 1, 5])
    assert plan_path(blocked, 2) is None
    assert plan_path(blocked, 2, exact_max_regions=0, iterations=200) is None


def test_the_randomised_search_is_deterministic_for_a_seed():
    g = scattered(16, seed=4)
    first = plan_path(g, 6, seed=11, iterations=3000)
    assert first is not None and not first.exact
    check(first, g, 6)
    assert plan_path(g, 6, seed=11, iterations=3000) == first
    assert plan_path(g, 6, seed=np.random.default_rng(11), iterations=3000) == first


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_exact_search_is_the_brute_force_optimum_and_the_seeds_search_finds_it(seed):
    g = scattered(7, seed)
    required = 5
    exact = check(plan_path(g, required), g, required)
    assert exact.exact
    assert exact.cost == pytest.approx(brute_force(g, required))
    randomised = check(plan_path(g, required, exact_max_regions=0, iterations=20000), g, required)
    assert not randomised.exact
    assert randomised.cost == pytest.approx(exact.cost)


def test_the_exact_search_honours_blocked_edges_against_brute_force():
    rng = np.random.default_rng(5)
    g = RegionGraph(rng.uniform(0, 0.25, (8, 2)), rng.integers(1, 3, 8), reach_m=0.03)
    assert np.isinf(g.cost[~np.eye(8, dtype=bool)]).any()
    for required in (2, 3, 4):
        path = plan_path(g, required)
        best = brute_force(g, required)
        if math.isinf(best):
            assert path is None
        else:
            assert check(path, g, required).cost == pytest.approx(best)


def test_prefer_singles_keeps_off_several_part_regions_while_it_can():
    # the two-nut region b lies on the way; the singles a, c, d make the number by a detour
    centres = [(0.0, 0.0), (0.1, 0.0), (0.2, 0.0), (0.1, 0.25)]
    g = RegionGraph(centres, [1, 2, 1, 1], reach_m=0.02)
    plain = check(plan_path(g, 3), g, 3)
    assert 1 in plain.indices and not plain.singles_only
    singles = check(plan_path(g, 3, prefer_singles=True), g, 3)
    assert set(singles.indices) == {0, 2, 3} and singles.singles_only
    # four parts cannot be made of the singles: it falls back to every region
    both = check(plan_path(g, 4, prefer_singles=True), g, 4)
    assert 1 in both.indices and not both.singles_only


def test_bad_graphs_and_requests_are_refused():
    with pytest.raises(ValueError, match="n x 2"):
        RegionGraph([(0.0, 0.0, 0.0)], [1])
    with pytest.raises(ValueError, match="counts for"):
        RegionGraph([(0.0, 0.0)], [1, 1])
    with pytest.raises(ValueError, match=">= 1"):
        RegionGraph([(0.0, 0.0)], [0])
    g = RegionGraph([(0.0, 0.0)], [1])
    with pytest.raises(ValueError, match="required"):
        plan_path(g, 0)
    with pytest.raises(ValueError, match="exact_max_regions"):
        plan_path(g, 1, exact_max_regions=40)
    assert plan_path(g, 1).summary() == {
        "indices": [0],
        "counts": [1],
        "cost_m": 0.0,
        "exact": True,
        "singles_only": True,
    }
