"""The bin experiments: run only when named, their piles valid missions the same for every
twin, and their tries scored per object into report.md's bin section."""

from __future__ import annotations

import yaml

from top_app.experiments.bin_report import bin_section, is_bin
from top_app.experiments.catalog import EXPERIMENTS, build_tries
from top_app.missions.loader import load_mission


def test_the_default_set_leaves_the_bin_experiments_out():
    names = {t.experiment for t in build_tries(None, trials=1, random=0)}
    assert not any(n.startswith("bin_") for n in names)


def test_bin_tries_are_valid_missions_and_twins_share_their_piles(tmp_path):
    tries = build_tries(["bin_c", "bin_c_random", "bin_c_straight"], trials=1, random=4)
    assert {t.series for t in tries} == {"random"} and len(tries) == 12
    by = {(t.experiment, t.index): t for t in tries}
    for k in range(4):
        base = by["bin_c", k]
        path = tmp_path / f"{k}.yaml"
        path.write_text(yaml.safe_dump(base.mission, sort_keys=False))
        spec = load_mission(path).spec
        fill = spec.world.bins[0].fill
        assert spec.tasks[0].pick_from == "bin_a" and 2 <= sum(f.count for f in fill) <= 5
        assert {f.type for f in fill} <= {"cracker_saltine", "cracker_cheese", "cracker_wheat"}
        for twin in ("bin_c_random", "bin_c_straight"):
            other = by[twin, k]
            assert other.seed == base.seed and other.mission["world"] == base.mission["world"]
    assert by["bin_c_random", 0].mission["settings"]["bin_order"] == "random"
    assert by["bin_c_straight", 0].mission["settings"]["bin_tilts"] is False
    assert EXPERIMENTS["bin_c_random"].twin == "bin_c"


def _result(experiment: str, index: int, placed: int, objects: int = 4) -> dict:
    score = {"objects": objects, "wanted": None, "picked": placed, "placed": placed,
             "within_5_deg": placed, "within_15_deg": placed, "face_up": placed,
             "classified": placed - 1,
             "collision": 1, "left_in_bin": objects - placed}  # fmt: skip
    key = f"{experiment}/random/{index + 1}"
    failure = None if placed == objects else "x"
    return {"experiment": experiment, "index": index, "key": key, "score": score,
            "sim_time_s": 360.0, "failure": failure}  # fmt: skip


def test_the_bin_section_scores_per_object_and_pairs_the_twins():
    results = [_result("bin_c", 0, 4), _result("bin_c", 1, 3), _result("bin_c_random", 0, 2),
               _result("bin_c_random", 1, 3)]  # fmt: skip
    assert all(is_bin(r) for r in results)
    text = "\n".join(bin_section(results, {"bin_c_random": "bin_c"}))
    assert "| bin_c | 2 | 8 | 7/8 (87.5 %)" in text and "| 5/7 (71.4 %)" in text
    assert "placed per robot hour" in text and "| 35 |" in text  # 7 in 720 s
    assert (
        "bin_c_random against bin_c on the same 2 piles: more objects placed on 0, fewer on 1"
        in text
    )
    assert "pick-and-place 93.3 / 96.3 / 93.3 %" in text


def test_every_bin_experiment_draws_valid_piles_of_its_objects(tmp_path):
    want = {"bin_a": "sauce_", "bin_b": "pushpin", "bin_d": "workpiece", "bin_box": "box"}
    tries = build_tries(list(want), trials=1, random=3)
    for t in tries:
        path = tmp_path / f"{t.experiment}_{t.index}.yaml"
        path.write_text(yaml.safe_dump(t.mission, sort_keys=False))
        spec = load_mission(path).spec
        assert all(f.type.startswith(want[t.experiment]) for f in spec.world.bins[0].fill)
        free = t.experiment in ("bin_a", "bin_b")
        assert spec.tasks[0].place_at.orientation == ("free" if free else "required")


def test_mixed_piles_are_scored_per_type_as_the_seed_counts_each_sauce():
    from top_app.experiments.bin_report import type_lines

    fill = [{"type": "sauce_egg", "count": 2}, {"type": "sauce_pepper", "count": 1}]
    placements = [
        {"type": "sauce_egg", "class": "sauce_egg", "where": "on_table", "error_m": 0.004},
        {"type": "sauce_egg", "class": "sauce_pepper", "where": "on_table", "error_m": 0.01},
        {"type": "sauce_pepper", "class": "sauce_pepper", "where": "on_table", "error_m": 0.05},
    ]
    result = {"mission": {"world": {"bins": [{"fill": fill}]}},
              "tasks": [{"truth": {"placements": placements}}]}  # fmt: skip
    (line,) = type_lines("bin_a", [result])
    assert "sauce_egg placed 2/2 (100.0 %)" in line and "class right 1/2 (50.0 %)" in line
    assert "sauce_pepper placed 0/1 (0.0 %)" in line  # 5 cm off its cell
    assert type_lines("bin_d", [{"mission": {"world": {"bins": [{"fill": fill[:1]}]}}}]) == []
