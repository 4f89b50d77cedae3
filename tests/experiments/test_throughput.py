"""Mean picks per hour per experiment from the tries' robot time, thinking included, beside
the thesis's 16 s pick and Dex-Net 4.0's rate (hand-made results, no simulator)."""

from __future__ import annotations

from top_app.experiments.outcome import robot_time
from top_app.experiments.report_md import render
from top_app.experiments.series import group
from top_app.experiments.throughput import per_hour, throughput_row

PICKED = {"found": 1, "planned": 1, "picked": 1, "stable": 1}
MISSED = {"found": 1, "planned": 1, "picked": 0}


def _report(score: dict, total_s: float, thinking_s: float, pick_s: float) -> dict:
    pick = {"visits": 1, "motion_s": pick_s - 1.0, "thinking_s": 1.0, "total_s": pick_s}
    task = {"score": score, "time": {"by_state": {"PICK_OBJECT": pick}}}
    time = {"motion_s": total_s - thinking_s, "thinking_s": thinking_s, "total_s": total_s}
    return {"sim_time_s": total_s, "time": time, "tasks": [task]}


def _result(index: int, report: dict) -> dict:
    return {"id": f"exp4_box/fixed/{index}", "experiment": "exp4_box", "series": "fixed",
            "index": index, "label": "", "seed": index, "score": report["tasks"][0]["score"],
            "failure": None, "outcome": "succeeded", "sim_time_s": report["sim_time_s"],
            "wall_time_s": 1.0, "planning_wall_s": 0.1, "detection_wall_s": 0.1, "tasks": [],
            **robot_time(report)}  # fmt: skip


def test_picks_per_hour_count_successful_picks_over_all_robot_time():
    results = [
        _result(0, _report(PICKED, 30.0, 6.0, 12.0)),
        _result(1, _report(PICKED, 30.0, 6.0, 12.0)),
        _result(2, _report(MISSED, 60.0, 12.0, 20.0)),
    ]
    assert results[2]["picks"] == 0 and results[0]["picks"] == 1
    (series,) = group(results)
    row = throughput_row(series)
    assert row[3] == "2"  # picks
    assert row[4] == "32.0 + 8.0 = 40.0"  # per try: motion + thinking
    assert row[5] == "20 %"
    assert row[-1] == f"{per_hour(2, 120.0):.0f}" == "60"
    assert row[-2] == f"{per_hour(2, 44.0):.0f}"  # the pick states alone
    text = render(results, {"options": {}})
    assert "## Picks per hour" in text
    assert "16 s pick included about 10 s of planning" in text
    assert "over 300 mean picks per hour" in text
    assert "5,000 collision checks" in text and "detection 36 ms" in text


def test_a_try_without_time_counts_no_picks_per_hour():
    assert per_hour(0, 0.0) is None
    assert robot_time(None) == {"thinking_s": 0.0, "motion_s": 0.0, "picks": 0,
                                "pick_state_s": 0.0, "pick_state_thinking_s": 0.0}  # fmt: skip
