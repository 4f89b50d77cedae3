"""Variants: the same tries under other settings, paired with the run's own try by try; a bad
variant is refused naming its file, key and value; the report's exact McNemar test."""

from __future__ import annotations

import dataclasses
import json

import pytest

from top_app.cli import main
from top_app.experiments.catalog import build_tries, realise
from top_app.experiments.runner import run_tries
from top_app.experiments.variant_report import mcnemar_p, variant_rows, variant_section
from top_app.experiments.variants import BadVariant, parse_variant, parse_variants, with_variants
from top_app.missions.errors import MissionError


def _file(tmp_path, text: str, name: str = "v.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_variant_repeats_every_try_with_its_settings_over_theirs(tmp_path):
    look = parse_variant(f"near={_file(tmp_path, 'settings: {close_look_below_m: 0.12}')}")
    assert look.settings == {"close_look_below_m": 0.12}
    two = build_tries(["exp1_card"], trials=1)[:2] + build_tries(["wild"], trials=0, random=1)
    base = [dataclasses.replace(t, id=i) for i, t in enumerate(two)]
    tries = with_variants(base, [look])
    assert [t.id for t in tries] == list(range(6))
    for b, v in zip(tries[:3], tries[3:], strict=True):
        assert (v.variant, v.seed, v.experiment, v.index) == ("near", b.seed, b.experiment, b.index)
        assert v.key == f"{b.key}@near"
    drawn = [realise(t) for t in tries]  # the wild try's room is drawn where it runs
    for b, v in zip(drawn[:3], drawn[3:], strict=True):
        assert v.mission["world"] == b.mission["world"]  # the same layout
        assert v.mission["settings"] == {**b.mission["settings"], "close_look_below_m": 0.12}
        assert v.mission["name"] == f"{b.mission['name']}-near"


def test_a_bad_variant_is_refused_naming_the_file_the_key_and_the_value(tmp_path, capsys):
    with pytest.raises(MissionError, match=r"v\.yaml: settings\.close_look: unknown key"):
        parse_variant(f"a={_file(tmp_path, 'settings: {close_look: 0.1}')}")
    bad = _file(tmp_path, "settings: {planning_time_s: -1}", "neg.yaml")
    with pytest.raises(MissionError, match=r"neg\.yaml: settings\.planning_time_s: .*-1"):
        parse_variant(f"a={bad}")
    with pytest.raises(MissionError, match="at least one setting"):
        parse_variant(f"a={_file(tmp_path, 'settings: {}', 'empty.yaml')}")
    with pytest.raises(BadVariant, match=r"NAME=FILE\.yaml"):
        parse_variant("just_a_name")
    good = _file(tmp_path, "settings: {bin_tilts: false}", "good.yaml")
    with pytest.raises(BadVariant, match="more than once"):
        parse_variants([f"a={good}", f"a={good}"])
    assert main(["experiments", "--only", "exp1_card", "--variant", f"a={bad}"]) == 2
    assert "neg.yaml" in capsys.readouterr().err
    assert main(["experiments", "--variant", f"a={tmp_path / 'none.yaml'}"]) == 2
    assert "none.yaml" in capsys.readouterr().err


def _by_setting(t) -> dict:
    """A try's stand-in: the base fails its odd tries, the variant none but its first."""
    fail = (t.index == 0) if t.variant else (t.index % 2 == 1)
    return {"id": t.id, "key": t.key, "experiment": t.experiment, "series": t.series,
            "index": t.index, "variant": t.variant, "failure": "x" if fail else None,
            "sim_time_s": 10.0 + (2.0 if t.variant else 0.0)}  # fmt: skip


def test_a_variant_run_pairs_its_tries_with_the_base_and_tests_the_difference(tmp_path):
    v = parse_variant(f"fast={_file(tmp_path, 'settings: {planning_time_s: 0.5}')}")
    tries = with_variants(build_tries(["exp1_card"], trials=4), [v])  # 20 tries and 20 again
    results = run_tries(tries, progress=False, runner=_by_setting)
    (row,) = variant_rows(results)
    # base: 10 of 20 fail (odd indices); variant: 1 fails (index 0, which the base passed)
    assert row[:8] == ["exp1_card", "fast", "20", row[3], row[4], "10", "1", row[7]]
    assert row[3].startswith("19/20") and row[4].startswith("10/20")
    assert float(row[7]) == pytest.approx(mcnemar_p(10, 1), rel=1e-2) and float(row[7]) < 0.05
    assert row[8].startswith("better") and row[9] == "+2.0 s"
    assert "## Variants" in "\n".join(variant_section(results, {"fast": "f.yaml"}))
    assert mcnemar_p(0, 0) == 1.0 and mcnemar_p(3, 3) == 1.0
    assert mcnemar_p(10, 0) == pytest.approx(2 * 0.5**10)
    json.dumps(results)  # results.json holds them
