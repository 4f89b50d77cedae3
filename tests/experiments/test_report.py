"""report.md, the chart and results.json from hand-made results (no simulator)."""

from __future__ import annotations

import json

from top_app.experiments import store as store_module
from top_app.experiments.catalog import build_tries, builtin_variants
from top_app.experiments.chart import draw_chart
from top_app.experiments.outcome import failure_reason, result_of
from top_app.experiments.report_md import render
from top_app.experiments.runner import categories, run_tries
from top_app.experiments.store import ResultsFile, read_results, read_streamed

PNG = b"\x89PNG\r\n\x1a\n"


def fake_report(score: dict, failure: str | None = None, touched=None) -> dict:
    full = dict.fromkeys(("found", "planned", "picked", "stable", "collision", "placed"))
    ok = failure is None
    task = {
        "outcome": "succeeded" if ok else "failed",
        "score": {**full, **score},
        "failure": failure,
        "truth": {"touched": touched or [], "moved": {}, "estimate_error_m": 0.002},
        "planning_wall_s": 0.5,
        "detection_wall_s": 0.1,
    }
    return {"sim_time_s": 12.0, "tasks": [task]}


ALL = {"found": 1, "planned": 1, "picked": 1, "stable": 1, "collision": 1}
MISSED = {"found": 1, "planned": 1, "picked": 0}
#: the hand on the spam can, as the report lists a rated contact
SPAM_TOUCH = {
    "robot": "hand_palm_link",
    "held": False,
    "other": "spam",
    "face": "side",
    "peak_n": 23.4,
    "time_s": 7.25,
    "state": "PICK_OBJECT",
}


def fake_runner(t):
    """A stand-in for a simulated try: the second try of each series misses the pick, the
    third touches the spam can, the fourth scores every category and then cannot fold."""
    if t.index == 1:
        report = fake_report(MISSED, "no_seal: the grasp did not hold after 3 picks")
    elif t.index == 2:
        report = fake_report({**ALL, "collision": 0}, touched=[SPAM_TOUCH])
    elif t.index == 3:
        report = fake_report(ALL, "go to neutral: no_plan (timeout)")
    else:
        report = fake_report(ALL)
    return result_of(t, report, categories(t.experiment), 1.5)


def test_failure_reasons_name_what_went_wrong():
    cats = categories("exp2_obstacles")
    assert failure_reason(fake_report(ALL)["tasks"][0], cats) is None
    missed = fake_report(MISSED, "no_seal: the grasp did not hold")["tasks"][0]
    assert failure_reason(missed, cats) == "no_seal: the grasp did not hold"
    touched = fake_report({**ALL, "collision": 0}, touched=[SPAM_TOUCH])["tasks"][0]
    why = "touched spam by hand_palm_link at 23 N (PICK_OBJECT, 7.2 s)"
    assert failure_reason(touched, cats) == why
    # TOP rates collisions without obstacles too (the thesis did not)
    assert failure_reason(touched, categories("exp1_card")) == why
    held = {**SPAM_TOUCH, "robot": "card", "held": True}
    task = fake_report({**ALL, "collision": 0}, touched=[held])["tasks"][0]
    assert "spam by card (held) at 23 N" in failure_reason(task, cats)


def test_report_tables_totals_and_the_thesis_beside_them(tmp_path):
    tries = build_tries(["exp2_obstacles", "lay_down"], trials=5, random=3)
    results = run_tries(tries, 1, progress=False, runner=fake_runner)
    assert [r["id"] for r in results] == list(range(len(tries)))
    text = render(results, {"options": {"seed": 0}, "planned_tries": len(tries), "complete": True})
    assert "## exp2_obstacles: 2. card with spam and mustard aside (Table 5.2)" in text
    head = (
        "| Try | Layout | Seed | Found | Planned | Picked | Stable | Collision | Failure | Task |"
    )
    assert head in text
    assert "| 2 | layout 2 | " in text and "| 1 | 1 | 0 | - | - | no_seal" in text
    total = "| **5/5** | **5/5** | **4/5** | **4/4** | **3/4** |  | **3/5 succeeded** |"
    assert total in text
    # a try that scored every category but failed its task afterwards shows as failed
    assert "| 1 | 1 | 1 | 1 | 1 | go to neutral: no_plan (timeout) | failed: go to neutral" in text
    summary = text.split("## Summary")[1].split("\n## ")[0]
    assert "| exp2_obstacles | fixed | 5 |" in summary
    assert "| 3/5 (60 %) | 3/5 (60 %) | 2 (1) |" in summary  # no deduction, succeeded, failed
    assert "| thesis, Table 5.2 | 5/5 (100 %) | 5/5 (100 %) | 3/5 (60 %) | 3/3 (100 %)" in text
    assert "| **thesis, Figure 5.5** | exp. 1-4, 5 repeated | 45 | 41/45 (91 %)" in text
    assert "touched spam by hand_palm_link at 23 N" in text
    assert "Placed" in text.split("## lay_down")[1]  # lay-down rates Placed...
    assert "Collision" in text.split("## lay_down")[1]  # ...and collisions, as every one
    assert "### randomised tries" in text
    # the chart, from the same results
    png = draw_chart(tmp_path / "c.png", results)
    assert png.read_bytes()[:8] == PNG


def test_the_close_look_is_a_variant_compared_try_by_try():
    """edge_card's built-in variant look loses try 2 and wins try 3 of its base, takes 1.2 s
    more on each try both finish, and puts the cup nearer the centre; the Variants section
    says so, and no twin table is left for it."""

    def runner(t):
        look = t.variant == "look"
        fails = t.index == (1 if look else 2)
        report = fake_report(MISSED if fails else ALL, "no_seal" if fails else None)
        report["sim_time_s"] = 13.2 if look else 12.0
        report["tasks"][0]["truth"]["cup_offset_m"] = 0.004 if look else 0.011
        return result_of(t, report, categories(t.experiment), 1.0)

    tries = build_tries(["edge_card"], trials=4)
    assert [t.variant for t in tries] == [""] * 4 + ["look"] * 4
    results = run_tries(tries, 1, progress=False, runner=runner)
    meta = {"options": {"seed": 0}, "planned_tries": len(tries), "complete": True,
            "variants": builtin_variants(tries)}  # fmt: skip
    text = render(results, meta)
    section = text.split("## Variants")[1].split("\n## ")[0]
    row = "| edge_card | look | 4 | 3/4 [30, 95] | 3/4 [30, 95] | 1 | 1 | 1 | no significant"
    assert row in section, section
    assert "| +1.2 s | 11.0 / 4.0 |" in section
    assert "look: built in: {'close_look_below_m': 0.12} over the tries of edge_card" in section
    assert "## Twin experiments" not in text


def test_results_file_keeps_every_finished_try(tmp_path):
    tries = build_tries(["exp1_card"], trials=1)
    store = ResultsFile(tmp_path / "results.json", {"trials": 1}, len(tries))
    seen: list[int] = []

    def on_result(results):
        store.write(results)
        seen.append(read_results(tmp_path / "results.json")["finished_tries"])

    results = run_tries(tries, 1, on_result=on_result, progress=False, runner=fake_runner)
    assert seen == [1, 2, 3, 4, 5]  # a small file: written after every try
    assert [t["key"] for t in read_streamed(tmp_path / "results.jsonl")] == [
        r["key"] for r in results
    ]
    store.write(results, complete=True)
    data = read_results(tmp_path / "results.json")
    assert data["complete"] and data["planned_tries"] == 5
    entry = data["tries"][1]
    assert entry["key"] == "exp1_card/fixed/2" and entry["seed"] == tries[1].seed
    assert entry["mission"] == tries[1].mission
    assert entry["failure"].startswith("no_seal")
    for key in ("sim_time_s", "wall_time_s", "planning_wall_s", "detection_wall_s", "score"):
        assert key in entry


def test_a_large_results_file_is_rewritten_less_often_and_the_stream_keeps_every_try(
    tmp_path, monkeypatch
):
    """A rewrite that costs 1 s waits 10 s of the run; every try is in results.jsonl at once,
    and the run's end writes results.json whatever the clock says."""
    clock = [100.0]
    monkeypatch.setattr(store_module.time, "monotonic", lambda: clock[0])
    real = store_module.write_json

    def slow(*args, **kwargs):  # one rewrite: 1 s on the clock
        real(*args, **kwargs)
        clock[0] += 1.0

    monkeypatch.setattr(store_module, "write_json", slow)
    store = ResultsFile(tmp_path / "results.json", {}, 30)
    results = [{"id": i, "key": f"k/{i}"} for i in range(30)]
    for n in range(1, 30):
        store.write(results[:n])
        clock[0] += 0.5  # a try every half second
    written = read_results(tmp_path / "results.json")["finished_tries"]
    assert 1 < written < 29
    assert len(read_streamed(tmp_path / "results.jsonl")) == 29
    store.write(results, complete=True)
    assert read_results(tmp_path / "results.json")["finished_tries"] == 30
    assert len(read_streamed(tmp_path / "results.jsonl")) == 30


def test_an_empty_run_still_renders(tmp_path):
    text = render([], {"options": {}, "planned_tries": 5, "complete": False})
    assert "INTERRUPTED" in text and "No try finished" in text
    assert draw_chart(tmp_path / "c.png", []).read_bytes()[:8] == PNG


def test_ctrl_c_keeps_the_finished_tries_and_still_writes_the_report(tmp_path, monkeypatch):
    from top_app.cli import main
    from top_app.experiments import runner

    def interrupted_at_the_third(t):
        if t.index == 2:
            raise KeyboardInterrupt
        return fake_runner(t)

    monkeypatch.setattr(runner, "run_try", interrupted_at_the_third)
    out = tmp_path / "run"
    assert main(["experiments", "--only", "exp1_card", "--trials", "1", "--out", str(out)]) == 130
    data = read_results(out / "results.json")
    assert not data["complete"] and [t["id"] for t in data["tries"]] == [0, 1]
    report = (out / "report.md").read_text()
    assert "2 of 5 tries finished (INTERRUPTED" in report
    assert (out / "categories.png").read_bytes()[:8] == PNG


def test_bad_options_exit_2_with_the_list_of_names(capsys):
    from top_app.cli import main

    assert main(["experiments", "--only", "exp9"]) == 2
    assert "known: exp1_card, exp2_obstacles" in capsys.readouterr().err
    assert main(["experiments", "--workers", "0"]) == 2
    assert main(["experiments", "--trials", "0"]) == 2  # and --random 0: nothing to run


def test_a_crashed_try_is_stored_with_its_message():
    """A try whose run raised is a result naming the error, which results.json can hold (a
    crash mid-series once ended the whole run writing it)."""
    t = build_tries(["exp2_obstacles"], trials=1)[0]
    result = result_of(t, None, categories(t.experiment), 1.0, KeyError("held_at"))
    assert result["error"] == "KeyError: 'held_at'"
    assert result["failure"] == "error: KeyError: 'held_at'"
    json.dumps(result)
