"""The default planner (informed RRT*): RRT* does the work, seeded, within its budget,
collision-free; the restart logic on a scripted planner; the planning section of ``top bench``
on a tiny run. No wall-clock times are asserted: budgets are counted in collision checks."""

from __future__ import annotations

import itertools
import json
import math
import time

import numpy as np
import pytest
from planning_scenes import DOWN, NEUTRAL_Q, TARGET

from top_app.bench import planning as bench
from top_app.planning import budget as budget_module
from top_app.planning import informed
from top_app.planning import planner as planning
from top_app.planning.budget import Budget
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.planner import motion_free, plan
from top_app.planning.robot_model import path_cost, weighted_distance

LOW = TARGET[2] + 0.04  # 4 cm above the desk: the spam cans stand 5 cm tall


@pytest.fixture(scope="module")
def queries(world):
    """Moves the straight line cannot make: between low poses on either side of a spam can,
    and from neutral to pre-grasps beside the cans (where the straight move is tried too)."""
    beside = [solve_cup_pose(world, (0.75, y, LOW), DOWN, 0.0, NEUTRAL_Q)[0] for y in (0, 0.26)]
    out = [(beside[0], beside[1]), (beside[1], beside[0])]
    for x, y, yaw in ((0.75, 0.0, 0.0), (0.70, 0.06, 1.0), (0.80, -0.05, 2.0)):
        goal = solve_cup_pose(world, (x, y, TARGET[2] + 0.1), DOWN, yaw, NEUTRAL_Q)[0]
        out.append((NEUTRAL_Q.copy(), goal))
    return out


def test_the_default_is_informed_rrt_star():
    assert planning.DEFAULT == "informed-RRTstar" and planning.DEFAULT in planning.PLANNERS
    assert plan.__defaults__[0] == planning.DEFAULT
    assert informed.SCHEMES[planning.DEFAULT].algo == "RRTstar"
    assert "informed-RRTConnect" in planning.PLANNERS  # the previous default, for comparison
    assert set(bench.DESCRIPTIONS) == {*planning.PLANNERS, "thesis"}


def test_rrt_star_grown_from_the_goal_plans_every_desk_query(world, queries, monkeypatch):
    """No run falls back to RRT-Connect here: RRT* finds the paths and the restarts improve
    them (the fallback is for scenes where RRT* finds no first path)."""
    runs = []
    solve = planning._solve

    def recording(*args, **kwargs):
        runs.append((kwargs["planner"], kwargs["reverse"], kwargs["box"]))
        return solve(*args, **kwargs)

    monkeypatch.setattr(planning, "_solve", recording)
    for k, (a, b) in enumerate(queries):
        assert plan(world, a, b, seed=k, try_straight=False).ok, k
    assert runs and all(algo == "RRTstar" and reverse for algo, reverse, _ in runs)
    assert all(box is not None for *_, box in runs)  # every run in an informed box


def test_a_run_from_the_goal_returns_the_path_from_the_start(world, queries):
    a, b = queries[0]
    start, goal = a[:8].copy(), b[:8].copy()
    raw = planning._solve(
        world,
        start,
        goal,
        a[8:],
        "RRTstar",
        0,
        math.inf,
        Budget(5000, 5.0),
        True,
        0.01,
        (),
        box=informed.BOX,
        params=informed.RRTSTAR_PARAMS,
        reverse=True,
    )
    assert raw is not None
    assert np.allclose(raw[0], start, atol=1e-6) and np.allclose(raw[-1], goal, atol=1e-6)
    full = [np.concatenate([np.array(x), a[8:]]) for x in raw]
    assert all(motion_free(world, p, q, 0.01) for p, q in itertools.pairwise(full))


def _budget(checks: float) -> Budget:
    """A budget of collision checks, with no clock to run out of."""
    return Budget(checks, math.inf)


def _scripted(costs: dict[str, list[float | None]], calls: list):
    """A solve that spends 100 checks a run and returns, per planner in turn, a straight
    two-point path of the given cost (None: no path)."""

    def solve(algo, k, budget, box, params, reverse):
        calls.append((algo, k, box, reverse))
        budget.used += 100
        cost = costs[algo].pop(0) if costs[algo] else None
        return None if cost is None else [np.zeros(8), np.r_[cost, np.zeros(7)]]

    return solve


def test_the_restarts_fall_back_to_rrt_connect_only_for_a_first_path():
    scheme = informed.SCHEMES[planning.DEFAULT]
    calls: list = []
    solve = _scripted({"RRTstar": [None, None, None, 1.04], "RRTConnect": [1.2]}, calls)
    found = informed.restarts(scheme, solve, _budget(5000), 1.05, 1.0, 8)
    tries = scheme.first_tries
    assert [c[0] for c in calls] == ["RRTstar"] * tries + ["RRTConnect"] + ["RRTstar"]
    assert [c[1] for c in calls] == list(range(tries + 2))  # a new seed every run
    assert all(c[2] == informed.BOX for c in calls[: tries + 1])  # all in the first box
    assert calls[-1][2] == pytest.approx(1.2)  # then the box of the best cost
    assert [c[3] for c in calls] == [True] * tries + [False, True]
    assert [path_cost(p) for p in found] == pytest.approx([1.2, 1.04])  # stopped: good enough


def test_the_restarts_widen_to_the_full_bounds_and_stop_when_no_longer_improving():
    scheme = informed.SCHEMES[planning.DEFAULT]
    calls: list = []
    rrt_star = [None] * scheme.first_tries + [None, 1.3, 1.299, 1.298, 1.0]
    solve = _scripted({"RRTstar": rrt_star, "RRTConnect": [None, 1.5]}, calls)
    found = informed.restarts(scheme, solve, _budget(5000), 1.05, 1.0, 8)
    boxes = [c[2] for c in calls]
    assert boxes[: scheme.first_tries + 1] == [informed.BOX] * (scheme.first_tries + 1)
    assert boxes[scheme.first_tries + 1] is None  # RRT-Connect in the full bounds
    # 1.5 (RRT-Connect), a run without a path, 1.3, then two runs that gained under 1 %:
    # stopped before the 1.0
    assert [path_cost(p) for p in found] == pytest.approx([1.5, 1.3, 1.299, 1.298])


def test_a_threshold_of_zero_restarts_until_the_budget_is_spent():
    calls: list = []
    solve = _scripted({"RRTstar": [1.2] * 100, "RRTConnect": []}, calls)
    informed.restarts(informed.SCHEMES[planning.DEFAULT], solve, _budget(1000), 0.0, 1.0, 8)
    assert len(calls) == 10


def test_the_same_seed_gives_the_same_path_over_the_spam(world, queries):
    a, b = queries[0]
    assert not motion_free(world, a, b)
    first = plan(world, a, b, seed=3)
    second = plan(world, a, b, seed=3)
    assert first.ok and second.ok
    assert first.checks == second.checks  # the same work, not only the same answer
    assert len(first.path) == len(second.path)
    assert all(np.array_equal(x, y) for x, y in zip(first.path, second.path, strict=True))


def test_desk_queries_succeed_within_the_budget_and_are_free_in_the_bare_world(
    world, bare, queries
):
    budget = 1.0 * planning.CHECKS_PER_S
    for k, (a, b) in enumerate(queries):
        result = plan(world, a, b, time_s=1.0, seed=k, try_straight=False)
        assert result.ok, (k, result.reason)
        assert result.planner == planning.DEFAULT
        # the budget is in collision checks; one restart may end a round of shortcuts past it
        assert result.checks <= 1.5 * budget, k
        assert np.array_equal(result.path[0], a) and np.array_equal(result.path[-1], b)
        for p, q in itertools.pairwise(result.path):  # true geometry at 1 cm steps
            assert motion_free(bare, p, q, resolution=0.01), k
        straight = weighted_distance(a[:8], b[:8])
        assert result.cost == pytest.approx(path_cost([q[:8] for q in result.path]))
        assert straight - 1e-9 <= result.cost < 1.5 * straight


def test_a_cost_threshold_of_zero_spends_the_whole_budget(world, queries):
    a, b = queries[0]
    result = plan(world, a, b, seed=0, time_s=0.1, cost_threshold=0.0)
    assert result.ok
    assert result.checks >= 0.1 * planning.CHECKS_PER_S


def test_the_wall_clock_is_only_a_safety_net_with_its_own_reason(world, queries, monkeypatch):
    """Budgets are checks; the wall clock ends only a broken solve, far above any healthy one,
    and says so (``wall_cap``, never ``timeout``)."""
    assert budget_module.wall_cap_s(1.0) >= 20 * 1.0
    assert budget_module.wall_cap_s(0.1) >= 20 * 0.1
    a, b = queries[0]
    monkeypatch.setattr(budget_module, "wall_cap_s", lambda seconds: 0.0)
    for name in (planning.DEFAULT, "RRTConnect"):
        result = plan(world, a, b, planner=name, seed=0, try_straight=False)
        assert not result.ok and result.reason == "wall_cap", name


def test_a_starved_solve_spends_none_of_the_safety_net(monkeypatch):
    """The net is the planning thread's CPU time: a solve the machine's load holds off the
    cores (here: asleep) is not ended by it; one that computes past it is."""
    monkeypatch.setattr(budget_module, "wall_cap_s", lambda seconds: 0.02)
    budget = budget_module.Budget(checks=10, seconds=1.0)
    time.sleep(0.1)
    assert not budget.spent() and not budget.capped
    start = time.thread_time()
    while time.thread_time() - start < 0.05:
        sum(range(1000))
    assert budget.spent() and budget.capped


def test_the_thesis_preset_is_a_check_budget_too(world, queries, monkeypatch):
    """RRT* for 10 s, 5 attempts, the whole budget: 10 * CHECKS_PER_S checks an attempt (cut
    to 0.4 s here), the same path for a seed."""
    monkeypatch.setitem(planning.THESIS, "time_s", 0.4)
    monkeypatch.setitem(planning.THESIS, "attempts", 2)
    a, b = queries[2]
    first = plan(world, a, b, planner="thesis", seed=2, try_straight=False)
    second = plan(world, a, b, planner="thesis", seed=2, try_straight=False)
    assert first.ok and first.checks == second.checks
    assert first.checks >= 2 * 0.4 * planning.CHECKS_PER_S
    assert all(np.array_equal(x, y) for x, y in zip(first.path, second.path, strict=True))


def test_the_mission_settings_still_plan(world, queries):
    a, b = queries[2]
    for name in ("RRTstar", "thesis"):
        time_s = 0.2 if name == "RRTstar" else 1.0
        result = plan(world, a, b, planner=name, time_s=time_s, seed=1)
        assert result.ok and result.planner == "RRTstar", name


@pytest.fixture
def tiny_bench(monkeypatch):
    """The quick section on three queries, the thesis preset cut to a fraction of a second."""
    monkeypatch.setitem(bench.QUERIES, True, 3)
    monkeypatch.setitem(bench.RUCKIG_SEGMENTS, True, 10)
    monkeypatch.setattr(bench, "QUICK_VARIANTS", (planning.DEFAULT, "RRTConnect", "thesis"))
    monkeypatch.setitem(planning.THESIS, "time_s", 0.2)
    monkeypatch.setitem(planning.THESIS, "attempts", 1)


def test_the_bench_section_reports_every_variant_on_the_same_queries(tiny_bench):
    section = bench.measure(quick=True)
    json.dumps(section)  # plain data for bench.json
    assert section["queries"] == 3 and section["default"] == planning.DEFAULT
    assert set(section["variants"]) == {planning.DEFAULT, "RRTConnect", "thesis"}
    for name, row in section["variants"].items():
        for key in (
            "success_rate",
            "success_within_budget",
            "median_planning_s",
            "p95_planning_s",
            "median_cost",
            "median_motion_s",
            "cost_vs_thesis_median",
            "cost_vs_thesis_max",
            "description",
        ):
            assert key in row, (name, key)
        assert row["queries"] == (len(section["thesis_subset"]) if name == "thesis" else 3)
    assert section["variants"][planning.DEFAULT]["success_rate"] == 1.0
    assert section["checks_per_s_measured"] > 0 and section["checks_per_s_budget"] > 0
    assert 0 < section["ruckig_ms_per_segment"] < math.inf
    assert set(section["meets_targets"]) == {
        "success_rate",
        "median_planning_s",
        "p95_planning_s",
        "cost_vs_thesis",
        "ruckig_ms_per_segment",
    }
    text = "\n".join(bench.markdown(section))
    assert "## Planning" in text and f"**{planning.DEFAULT}** (default)" in text


def test_queries_depend_only_on_their_seed():
    world = bench.desk_world()
    try:
        a, b = bench.make_query(world, 4), bench.make_query(world, 4)
        assert a.scene == b.scene == bench.SCENES[4 % 3]
        assert a.card == b.card and a.obstacles == b.obstacles
        assert np.array_equal(a.goal, b.goal)
    finally:
        world.close()


def test_a_drive_is_planned_round_a_long_table_with_the_arm_held(world, bare):
    """From in front of the desk to behind it: the straight drive runs through the desk and
    the whole-body bounds (0.4 m round start and goal) leave no way round its 0.8 m length;
    a drive plans the base alone, the arm held folded, within 1.5 m, and goes round."""
    start = NEUTRAL_Q.copy()
    goal = NEUTRAL_Q.copy()
    goal[0], goal[2] = 1.45, math.pi  # behind the desk, facing it
    assert not motion_free(world, start, goal)
    whole_body = plan(world, start, goal, seed=0, time_s=1.0)
    drive = plan(world, start, goal, seed=0, time_s=3.0, base_only=True)
    assert not whole_body.ok or whole_body.cost > drive.cost
    assert drive.ok, drive.reason
    for q in drive.path:
        assert np.allclose(q[3:], start[3:])  # the arm and the head as they were
    ys = [abs(q[1]) for q in drive.path]
    assert max(ys) > 0.4  # round the end of the desk (0.4 m from its middle)
    for p, q in itertools.pairwise(drive.path):
        assert motion_free(bare, p, q, resolution=0.01)
