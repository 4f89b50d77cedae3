"""`top eval-detector --json`: the contract outside checks read, on a small rendered set."""

from __future__ import annotations

import json

from top_app.cli import main
from top_app.perception.dataset import generate


def test_eval_detector_writes_the_json_contract(tmp_path, capsys):
    """Per class map50, map50_95 and center_error_mm, and latency, for both detectors."""
    data = tmp_path / "heldout"
    generate(data, 4, seed=77, split="heldout", workers=1, progress=False)
    out = tmp_path / "eval.json"
    assert main(["eval-detector", "--data", str(data), "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    for who in ("detector", "baseline"):
        for cls in ("card", "box", "coin"):
            assert {"map50", "map50_95", "center_error_mm"} <= set(report[who][cls])
            assert 0.0 <= report[who][cls]["map50"] <= 1.0
        assert report[who]["latency_ms"] > 0
    assert "mAP@0.5" in capsys.readouterr().out


def test_eval_detector_names_a_bad_data_folder(tmp_path, capsys):
    """A folder without annotations.json is bad input: exit code 2 and the path named."""
    assert main(["eval-detector", "--data", str(tmp_path)]) == 2
    assert str(tmp_path) in capsys.readouterr().err
