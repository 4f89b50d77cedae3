"""The thesis's category totals (reduced maxima) and the Wilson intervals, on hand-made scores,
and the thesis's own tables read back as the thesis reports them."""

from __future__ import annotations

import math

import pytest

from top_app.experiments.series import thesis_figure_totals, thesis_totals
from top_app.experiments.tally import (
    Total,
    categories_for,
    merge,
    no_deduction,
    tally,
)
from top_app.experiments.thesis_results import EXP5_REPEAT, THESIS

CATS = ("found", "planned", "picked", "stable", "collision")


def score(*values: int | None) -> dict[str, int | None]:
    return dict(zip(CATS, values, strict=False))


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The textbook formula, to check the library call against."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def test_a_failure_reduces_the_maxima_of_the_later_categories():
    scores = [
        score(1, 1, 1, 1, 1),
        score(1, 1, 0, None, None),  # a missed pick: stable and collision not reached
        score(0, None, None, None, None),  # not found: nothing after it counts
        score(1, 1, 1, 1, 0),  # touched an obstacle
    ]
    t = tally(scores, CATS)
    assert {c: t[c].fraction() for c in CATS} == {
        "found": "3/4",
        "planned": "3/3",
        "picked": "2/3",
        "stable": "2/2",
        "collision": "1/2",
    }
    assert t["picked"].rate == pytest.approx(2 / 3)
    assert no_deduction(scores, CATS) == Total(1, 4)


def test_none_counts_towards_neither_score_nor_maximum_and_bad_values_are_refused():
    t = tally([score(None, None, None, None, None)], CATS)
    assert all(v == Total(0, 0) for v in t.values())
    assert t["found"].rate is None and t["found"].interval() is None
    with pytest.raises(ValueError, match="found must be 1, 0 or None"):
        tally([score(2)], CATS)


def test_categories_follow_the_experiment():
    """TOP rates Collision everywhere; the thesis's tables without obstacles did not."""
    assert categories_for(False) == CATS
    assert categories_for(True) == (*CATS, "placed")
    assert categories_for(False, collision=False) == ("found", "planned", "picked", "stable")
    # a category the experiment does not rate is not counted even when scored
    assert "collision" not in tally([score(1, 1, 1, 1, 0)], categories_for(False, False))


@pytest.mark.parametrize(("k", "n"), [(23, 25), (3, 5), (1, 5), (5, 5), (0, 5), (41, 45)])
def test_wilson_interval(k, n):
    lo, hi = Total(k, n).interval()
    want = wilson(k, n)
    assert lo == pytest.approx(max(0.0, want[0]), abs=1e-9)
    assert hi == pytest.approx(min(1.0, want[1]), abs=1e-9)
    assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_wilson_interval_at_the_edges_and_its_known_value():
    assert Total(5, 5).interval()[1] == pytest.approx(1.0)
    assert Total(0, 5).interval()[0] == pytest.approx(0.0, abs=1e-12)
    lo = Total(5, 5).interval()[0]
    assert lo == pytest.approx(0.5655, abs=1e-4)  # 5/5 says no more than "at least 57 %"


def test_merge_sums_per_category():
    a = {"found": Total(5, 5), "picked": Total(3, 5)}
    b = {"found": Total(2, 5), "picked": Total(2, 2)}
    assert merge([a, b]) == {"found": Total(7, 10), "picked": Total(5, 7)}


def test_the_thesis_tables_give_the_thesis_totals():
    t1 = thesis_totals(THESIS["exp1_card"])
    assert (t1["found"].fraction(), t1["picked"].fraction(), t1["stable"].fraction()) == (
        "25/25",
        "23/25",
        "23/23",
    )
    t2 = thesis_totals(THESIS["exp2_obstacles"])
    assert t2["picked"].fraction() == "3/5" and t2["collision"].fraction() == "2/3"
    assert thesis_totals(THESIS["exp3_spam_front"])["found"].fraction() == "2/5"
    assert thesis_totals(THESIS["exp4_box"])["found"].fraction() == "4/5"
    assert thesis_totals(THESIS["exp5_tilted"])["picked"].fraction() == "1/5"
    t6 = thesis_totals(EXP5_REPEAT)
    assert (t6["picked"].fraction(), t6["stable"].fraction()) == ("4/5", "3/4")
    # "without any point deduction": 2/5 in experiment 2, 1/5 in 3, 2/5 in 4
    for name, full in (("exp2_obstacles", 2), ("exp3_spam_front", 1), ("exp4_box", 2)):
        table = THESIS[name]
        assert no_deduction(table.per_try(), CATS) == Total(full, 5), name
    # Figure 5.5: 45 tests, 15 with the collision rating; planning always succeeded
    fig = thesis_figure_totals()
    assert fig["found"] == Total(41, 45)
    assert fig["planned"] == Total(41, 41)
    assert fig["collision"].maximum == 8  # of the 15, those that got as far as a pick
