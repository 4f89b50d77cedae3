"""``top experiments`` for real: one try per pattern position of experiment 1, the files it
writes, and the same results from two worker processes, and from Ray tasks on a local Ray
instance the test starts, as from one; a Ray task whose worker dies is run again."""

from __future__ import annotations

import functools
import json
import os
import re
import socket
import sys
from pathlib import Path

import pytest

from top_app.cli import main
from top_app.experiments.catalog import build_tries
from top_app.experiments.ray_backend import start_local
from top_app.experiments.runner import run_tries
from top_app.experiments.store import DIGITS
from top_app.mission_run.compare import first_difference
from top_app.output_files import plain


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("experiments")
    assert main(["experiments", "--only", "exp1_card", "--trials", "1", "--out", str(out)]) == 0
    return out


def test_the_run_writes_a_consistent_report_chart_and_results(run_dir):
    data = json.loads((run_dir / "results.json").read_text())
    assert data["complete"] and data["finished_tries"] == data["planned_tries"] == 5
    tries = data["tries"]
    assert [t["id"] for t in tries] == list(range(5))
    assert [t["label"] for t in tries] == [f"pos {i}, front" for i in range(1, 6)]
    assert [t["notes"]["position"] for t in tries] == [1, 2, 3, 4, 5]
    for t in tries:
        assert set(t["score"]) >= {"found", "planned", "picked", "stable", "collision"}
        assert t["wall_time_s"] > 0 and t["sim_time_s"] > 0
        assert t["mission"]["seed"] == t["seed"]
        failed = any(t["score"][c] == 0 for c in ("found", "planned", "picked", "stable"))
        assert (t["failure"] is not None) or not failed
    report = (run_dir / "report.md").read_text()
    # the totals row agrees with the tries
    for c in ("found", "planned", "picked", "stable"):
        values = [t["score"][c] for t in tries if t["score"][c] is not None]
        assert f"{sum(values)}/{len(values)}" in report
    total = re.search(r"\| \*\*total\*\* \|  \|  \| (.*) \|", report)
    assert total is not None
    found = sum(t["score"]["found"] or 0 for t in tries)
    assert total.group(1).startswith(f"**{found}/5**")
    assert "thesis, Table 5.1" in report and "categories.png" in report
    for i, t in enumerate(tries, start=1):  # Table 5.1: each position's row holds its try
        row = next(line for line in report.splitlines() if line.startswith(f"| {i} ("))
        assert f"{t['score']['found']}/1 (" in row.split("|")[2], row
    assert (run_dir / "categories.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_two_workers_give_the_results_of_one(run_dir):
    """Each try has its own seed and runs alone: the first two tries again, in two spawned
    processes, must score as they did in the single-process run above."""
    one = json.loads((run_dir / "results.json").read_text())["tries"][:2]
    tries = build_tries(["exp1_card"], trials=1)[:2]
    two = run_tries(tries, workers=2, progress=False)
    assert [r["seed"] for r in two] == [r["seed"] for r in one]
    assert [(r["score"], r["failure"]) for r in two] == [(r["score"], r["failure"]) for r in one]
    for a, b in zip(one, two, strict=True):  # everything but the wall clock, as written
        assert first_difference(a, plain(b, DIGITS)) is None


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray instance of two CPUs, as the 2-core machines have, started as
    ``--backend ray`` starts one; shut down after."""
    import ray

    start_local(2)
    assert ray.get(ray.remote(lambda: os.nice(0)).remote()) == 0  # not Ray's nice 15
    # the dying runner below is this module's: shipped by value, not imported by the workers
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield ray
    ray.shutdown()


def test_ray_tasks_give_the_results_of_one_process(run_dir, local_ray):
    one = json.loads((run_dir / "results.json").read_text())["tries"][:2]
    tries = build_tries(["exp1_card"], trials=1)[:2]  # two at once, on the two CPUs
    on_ray = run_tries(tries, workers=2, progress=False, backend="ray")
    assert [r["seed"] for r in on_ray] == [r["seed"] for r in one]
    for a, b in zip(one, on_ray, strict=True):
        assert first_difference(a, plain(b, DIGITS)) is None


def _dies_once(marks: Path, t) -> dict:
    """A try's stand-in that kills its worker process the first time it runs (as an
    out-of-memory kill would), and gives a result the second."""
    mark = marks / f"{t.id}.ran"
    if not mark.exists():
        mark.write_text("1")
        os._exit(1)
    mark.write_text("2")
    return {"id": t.id, "key": t.key, "failure": None}


def test_a_try_whose_ray_worker_died_is_run_again(tmp_path, local_ray):
    tries = build_tries(["exp1_card"], trials=1)[:2]
    seen: list[list[dict]] = []
    results = run_tries(tries, workers=2, progress=False, backend="ray",
                        runner=functools.partial(_dies_once, tmp_path),
                        on_result=seen.append)  # fmt: skip
    assert [r["id"] for r in results] == [t.id for t in tries]
    assert all(r["failure"] is None for r in results)
    assert [(tmp_path / f"{t.id}.ran").read_text() for t in tries] == ["2"] * 2  # each twice
    assert [len(s) for s in seen] == [1, 2]  # handed on as they came


def test_an_unreachable_ray_address_is_exit_2_and_said_at_once(tmp_path, capsys):
    """Ray itself retries a dead address for minutes; the run asks the port first."""
    with socket.socket() as s:  # a port nothing listens on: bound, never listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        address = f"127.0.0.1:{port}"
        args = ["experiments", "--only", "exp1_card", "--trials", "1", "--backend", "ray"]
        assert main([*args, "--address", address, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert f"no Ray head answers at '{address}'" in err and "ray start --head" in err
    assert main([*args, "--address", "nowhere", "--out", str(tmp_path / "y")]) == 2
    assert "is not auto or HOST:PORT" in capsys.readouterr().err
