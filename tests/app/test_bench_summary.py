"""The bench's headline: figures beside their targets, the machine, and the previous run made
at another commit (never this run's own folder, never one at the same commit)."""

from __future__ import annotations

import json
import os

from top_app.bench import summary


def _results(commit: str, steps: float, render_ms: float) -> dict:
    return {
        "quick": True,
        "commit": commit,
        "machine": {"python": "3.11", "processor": "x86_64", "cpu": "Test CPU", "cores": 2},
        "sim": {"steps_per_s": steps, "render_ms_640x480": render_ms},
    }


def _write(folder, results, mtime):
    folder.mkdir(parents=True)
    path = folder / "bench.json"
    path.write_text(json.dumps(results), encoding="utf-8")
    os.utime(path, (mtime, mtime))


def test_the_previous_run_is_the_newest_at_another_commit(tmp_path):
    _write(tmp_path / "bench-1", _results("aaa", 8000, 120), 1_000)
    _write(tmp_path / "bench-2", _results("bbb", 9000, 110), 2_000)
    _write(tmp_path / "bench-3", _results("ccc", 1, 1), 3_000)  # this commit's: skipped
    (tmp_path / "bench-4").mkdir()
    (tmp_path / "bench-4" / "bench.json").write_text("{not json", encoding="utf-8")
    out = tmp_path / "bench-5"
    out.mkdir()
    before = summary.previous(tmp_path, out, "ccc")
    assert before is not None and before["commit"] == "bbb"
    assert before["figures"]["physics steps/s, robot + 10 objects"] == 9000
    assert before["figures"]["detector per 640x480 frame"] is None  # not in that run
    assert summary.previous(tmp_path / "none", out, "ccc") is None


def test_the_headline_gives_each_figure_its_target_verdict_and_previous_value(tmp_path):
    results = _results("ccc", 10_500, 75.0)
    results["previous"] = {
        "path": "runs/bench-2/bench.json",
        "commit": "bbb",
        "quick": True,
        "cpu": "Test CPU",
        "figures": {"physics steps/s, robot + 10 objects": 9000.0},
    }
    text = "\n".join(summary.markdown(results))
    assert "Test CPU, 2 logical cores" in text and "commit ccc" in text
    assert "| physics steps/s, robot + 10 objects | 10,500 | >= 10,000 | meets | 9,000 |" in text
    assert "| head render 640x480 | 75 ms | <= 60 ms | MISSES | - |" in text
    assert "| planning: success within budget | - | >= 100 % | - | - |" in text
    results["previous"] = None
    assert "No earlier bench run" in "\n".join(summary.markdown(results))


def test_the_machine_names_its_cores_and_the_commit_its_changes():
    facts = summary.machine()
    assert facts["cores"] == os.cpu_count() and facts["python"]
    head = summary.commit()
    assert head is None or head.split("+")[0].isalnum()
