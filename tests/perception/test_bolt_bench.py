"""The bench comparing seed 002's two ways to the bolts on the work table (the classical
background difference and the CNN's boxes) runs on a tiny held-out set and scores both on the
same ground truth; a set without its bare tables is refused."""

from __future__ import annotations

import pytest

from top_app.bench.bolts import METHODS, compare, markdown
from top_app.perception.dataset import generate


@pytest.fixture(scope="module")
def heldout(tmp_path_factory):
    folder = tmp_path_factory.mktemp("work_table")
    generate(folder, 3, 11, split="heldout", scenes="work_table", progress=False)
    return folder


def test_both_methods_are_scored_on_the_same_bolts(heldout):
    results = compare(heldout)
    assert results["images"] == 3
    singles = {results[m]["single_bolts"] for m in METHODS}
    touching = {results[m]["touching_bolts"] for m in METHODS}
    assert len(singles) == 1 and len(touching) == 1 and singles.pop() > 0
    for m in METHODS:
        r = results[m]
        assert 0 <= r["single_bolts_found"] <= r["single_bolts"]
        assert (
            r["false_singles_on_touching"] + r["right_singles_on_touching"] <= (r["touching_bolts"])
        )
        assert r["ms_per_frame"] > 0
        if r["single_bolts_found"]:
            assert r["head_error_mm"]["median"] <= r["head_error_mm"]["p90"]
            assert 0 <= r["angle_error_deg"]["within_5"] <= 1
    assert results["cnn"]["single_bolts_found"] > 0
    text = "\n".join(markdown(results))
    assert "single bolts found" in text and "classical" in text


def test_a_set_without_bare_tables_is_refused(tmp_path):
    generate(tmp_path, 1, 11, scenes="work_table", progress=False)
    with pytest.raises(ValueError, match="no bare table"):
        compare(tmp_path)
