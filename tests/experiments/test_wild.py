"""The wild layouts: drawn from a seed, valid missions with maps of their own, varied, and
each checked for feasibility before it counts (the check itself on hand-made layouts)."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from top_app.experiments import feasibility, wild
from top_app.experiments.catalog import build_tries, realise
from top_app.missions.checks import check_mission
from top_app.missions.loader import validate
from top_app.missions.schema import MissionSpec

PATH = Path("wild.yaml")


def spec_of(mission: dict) -> MissionSpec:
    spec = validate(mission, MissionSpec, PATH)
    check_mission(spec, PATH)
    return spec


@pytest.fixture(scope="module")
def drawn():
    """Two wild tries, drawn where they would run (lazily), once for the module."""
    tries = build_tries(["wild"], random=2, base_seed=1)
    assert all(t.mission is None for t in tries)  # the pool's workers draw them
    return [realise(t) for t in tries]


def test_wild_tries_are_valid_feasible_missions_with_their_own_maps(drawn):
    for t in drawn:
        spec = spec_of(t.mission)
        assert spec.seed == t.seed and spec.map.viewpoints
        assert 1 <= len(spec.tasks) <= 3
        verdict = t.notes["feasibility"]
        assert verdict["feasible"] and all(v == "ok" for v in verdict["objects"].values())
        for thrown in verdict["rejected"]:  # the draws it threw away: a code, and why
            assert feasibility.Rejection(thrown["code"]) and thrown["detail"]
        (table,) = spec.world.tables
        assert 0.4 <= table.size[0] <= 0.9 and 0.5 <= table.size[1] <= 1.6
        assert 0.45 <= table.size[2] <= 1.0


def test_a_try_draws_the_same_layout_wherever_it_runs(drawn):
    again = realise(build_tries(["wild"], random=2, base_seed=1)[1])
    assert again.mission == drawn[1].mission and again.notes == drawn[1].notes
    assert drawn[0].mission["world"] != drawn[1].mission["world"]  # and the tries differ


def test_the_generator_varies_what_users_vary():
    """Over many draws (no feasibility check: only the drawing), every dimension varies."""
    rooms = []
    for k in range(40):
        try:
            rooms.append(wild.draw_room(np.random.default_rng([k, 3])))
        except wild.NoRoom:
            continue
    tables = [r.world["tables"][0] for r in rooms]
    assert any(t.get("tilt_deg") for t in tables) and any(not t.get("tilt_deg") for t in tables)
    assert max(t["size"][2] for t in tables) > 0.85 and min(t["size"][2] for t in tables) < 0.6
    assert {r.target for r in rooms} == {"card", "box", "coin"}
    counts = {sum(o["type"] == r.target for o in r.world["objects"]) for r in rooms}
    assert counts >= {1, 2}
    assert {len(r.extra["map"]["viewpoints"]) for r in rooms} >= {1, 2}
    thens = {t["then"] for r in rooms for t in r.extra["tasks"]}
    assert thens == {"lay_down", "handover", "hold"}
    assert any(r.extra.get("faults") for r in rooms)


def _one_card(at: tuple[float, float], objects: list[dict] | None = None) -> dict:
    """A 0.8 m deep table 1.2 m in front of the start, one viewpoint at its front edge."""
    return {
        "name": "check",
        "map": {
            "waypoints": {
                "start": {"x": 0.0, "y": 0.0},
                "view": {"x": 0.35, "y": 0.0, "gaze": [0.6, 0.0, 0.72]},
            },
            "start": "start",
            "viewpoints": ["view"],
        },
        "world": {
            "tables": [{"name": "table", "x": 1.2, "y": 0.0, "size": [0.8, 1.0, 0.72]}],
            "objects": [{"type": "card", "on": "table", "at": list(at)}, *(objects or [])],
        },
        "tasks": [{"pick": "card"}],
    }


def test_the_feasibility_check_tells_reachable_from_out_of_reach_and_hidden():
    near = feasibility.check(spec_of(_one_card((-0.25, 0.0))))
    assert near.feasible and near.objects == {"card": "ok"}
    middle = spec_of(_one_card((0.05, 0.0)))  # 35 cm from the back edge: from behind
    assert feasibility.check(middle).objects == {"card": "ok"}
    wide = _one_card((0.0, 0.0))
    wide["world"]["tables"][0]["size"] = [1.0, 1.2, 0.72]  # 50 cm in from every edge
    assert feasibility.check(spec_of(wide)).objects["card"] == "unreachable"
    counter = _one_card((0.0, 0.0))
    counter["world"]["tables"][0]["size"] = [0.6, 0.6, 1.0]  # 30 cm in, on a kitchen counter
    assert feasibility.check(spec_of(counter)).objects["card"] == "unreachable"
    hidden = _one_card((0.3, 0.0), [{"type": "mustard", "on": "table", "at": [0.12, 0.0]}])
    verdict = feasibility.check(spec_of(hidden))
    assert verdict.objects["card"] == "unseen" and "card unseen" in verdict.reason
    # the same card with the bottle moved aside is seen (and then judged on its reach)
    aside = copy.deepcopy(hidden)
    aside["world"]["objects"][1]["at"] = [0.12, 0.3]
    assert feasibility.check(spec_of(aside)).objects["card"] != "unseen"


def test_a_hold_whose_fold_failed_is_not_done_and_is_put_after_the_pick():
    """The card is on the cup (stable 1) but the arm never folded: the task failed."""
    from top_app.experiments.wild_report import wild_section

    score = {"found": 1, "planned": 1, "picked": 1, "stable": 1, "collision": 1}
    held = {"then": "hold", "score": score, "outcome": "succeeded", "failure": None}
    stuck = {**held, "outcome": "failed", "failure": "go to neutral: collision (obstacle)"}
    tries = [{"experiment": "wild", "key": "wild/random/1", "tasks": [held, stuck], "notes": {}}]
    text = "\n".join(wild_section(tries))
    assert "1/2 done" in text
    assert "| after the pick (fold, drive) | 1 | wild/random/1 task 2: go to neutral" in text
