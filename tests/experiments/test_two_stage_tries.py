"""The two-stage experiments: run only when named, their piles valid missions (the release
height twin differs in nothing else), and their tries scored as seed 000 scores them."""

from __future__ import annotations

import numpy as np
import yaml

from top_app.experiments.catalog import EXPERIMENTS, build_tries
from top_app.experiments.series import group
from top_app.experiments.two_stage_report import is_two_stage, two_stage_section
from top_app.missions.loader import load_mission


def test_two_stage_tries_are_valid_missions_and_the_high_release_twin_shares_its_piles(tmp_path):
    assert not any(n.startswith("two_stage") for n in
                   {t.experiment for t in build_tries(None, trials=1)})  # fmt: skip
    tries = build_tries(["two_stage_nuts", "two_stage_nuts_high", "two_stage_bolts"], random=3)
    by = {(t.experiment, t.index): t for t in tries}
    for t in tries:
        path = tmp_path / f"{t.experiment}_{t.index}.yaml"
        path.write_text(yaml.safe_dump(t.mission, sort_keys=False))
        spec = load_mission(path).spec  # validated as a user's mission is
        assert spec.tool == "magnet" and spec.tasks[0].count == 4
        (fill,) = spec.world.bins[0].fill
        assert fill.type == ("bolt" if t.experiment == "two_stage_bolts" else "nut")
    for k in range(3):
        base, high = by["two_stage_nuts", k], by["two_stage_nuts_high", k]
        assert high.seed == base.seed and high.mission["world"] == base.mission["world"]
        heights = [m.mission["tasks"][0]["two_stage"]["release_height_m"] for m in (base, high)]
        assert heights == [0.1, 0.2]
    assert EXPERIMENTS["two_stage_nuts_high"].twin == "two_stage_nuts"


def _result(experiment: str, index: int, in_box: int, regions: list[list[int]]) -> dict:
    score = {"objects": 50, "wanted": 4, "in_box": in_box, "exact": int(in_box == 4),
             "counts": [[sum(e for e, _ in regions), sum(t for _, t in regions)]],
             "regions": regions, "unseen": 1, "collision": 1}  # fmt: skip
    return {"id": index, "experiment": experiment, "series": "random", "index": index,
            "key": f"{experiment}/random/{index + 1}", "score": score, "sim_time_s": 90.0,
            "failure": None if in_box == 4 else "x"}  # fmt: skip


def test_the_two_stage_section_scores_counts_region_by_region_and_pairs_the_twin():
    results = [
        _result("two_stage_nuts", 0, 4, [[1, 1], [2, 2], [1, 1]]),
        _result("two_stage_nuts", 1, 5, [[1, 1], [2, 3]]),
        _result("two_stage_nuts_high", 0, 3, [[1, 1], [1, 1]]),
        _result("two_stage_nuts_high", 1, 4, [[3, 3]]),
    ]
    assert all(is_two_stage(r) for r in results) and not group(results)
    text = "\n".join(two_stage_section(results, {"two_stage_nuts_high": "two_stage_nuts"}))
    # nuts: exact 1/2, scans right 1/2, regions right 4/5, 8 parts in 5 regions, 3 alone,
    # 9 in the box in 180 s of robot time
    assert "| two_stage_nuts | 2 | 1/2 (50.0 %)" in text
    assert "| 4/5 (80.0 %) [38, 96] | 1.60 | 3/8 (37.5 %) [14, 69] | 2 | 180 | 0 |" in text
    paired = (
        "two_stage_nuts_high against two_stage_nuts on the same 2 piles: the exact number "
        "in the box on 1 piles where two_stage_nuts missed it, missed on 1"
    )
    assert paired in text
    assert "number estimation 25/25 for the simple nut" in text
    assert "- two_stage_nuts/random/2: 5 in the box; x" in text


def test_the_fixture_tries_get_seed_002_s_rates_grasped_and_placed_of_the_picks():
    def fixture(index: int, filled: int, picks: int, grasped: int) -> dict:
        score = {"objects": 70, "wanted": 16, "in_box": filled, "exact": int(filled == 16),
                 "fixture": True, "holes": list(range(filled)), "picks": picks,
                 "grasped": grasped, "counts": [], "regions": [], "unseen": 0,
                 "collision": 1}  # fmt: skip
        return {"id": index, "experiment": "two_stage_fixture", "series": "random",
                "index": index, "key": f"two_stage_fixture/random/{index + 1}", "score": score,
                "sim_time_s": 1800.0, "failure": None}  # fmt: skip

    lines = two_stage_section([fixture(0, 16, 18, 17), fixture(1, 12, 20, 16)], {})
    text = "\n".join(lines)
    assert "Seed 002's fixture" in text
    row = next(line for line in lines if line.startswith("| two_stage_fixture"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    # 28 of 32 holes, one fixture full, 38 picks, 33 grasped, 28 placed, 28 bolts in an hour
    assert cells[1] == "2" and cells[2].startswith("28/32 (87.5 %)") and cells[3] == "1"
    assert cells[4] == "38" and cells[7] == "28"
    assert cells[5].startswith("33/38 (86.8 %)") and cells[6].startswith("28/38 (73.7 %)")


def test_the_fixture_tries_are_valid_missions_each_to_fill_every_hole_of_its_fixture(tmp_path):
    grids, yaws = set(), []
    for t in build_tries(["two_stage_fixture"], random=8):
        path = tmp_path / f"{t.index}.yaml"
        path.write_text(yaml.safe_dump(t.mission, sort_keys=False))
        spec = load_mission(path).spec
        fixture = spec.world.fixtures[0]
        rows, cols = fixture.holes
        assert spec.tasks[0].count == rows * cols and spec.tasks[0].two_stage.fixture == "fixture"
        assert 3 <= rows <= 4 and 3 <= cols <= 4 and len(spec.world.bins) == 1
        assert abs(fixture.yaw_deg) <= 20
        grids.add((rows, cols))
        yaws.append(fixture.yaw_deg)
    assert len(grids) >= 2 and np.ptp(yaws) > 10  # the layouts do vary
