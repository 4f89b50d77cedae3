"""Stopped by a signal: Ctrl-C (SIGINT), SIGTERM (``timeout``, ``kill``, a container stop) and
SIGHUP (a closed terminal) stop the robot and leave a whole report, saying what the task had
done, and a recording that reads back; a second signal while it winds down changes nothing
but the wait. One end-to-end run per case, each in a process of its own."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rerun as rr

from top_app import telemetry

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "missions" / "demo.yaml"


def _start(*args: str, stdin=None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "top_app", *args],
        stdin=stdin,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        cwd=ROOT,
    )


def _signal_after(proc: subprocess.Popen, marker: str, signals: list[int]) -> str:
    """Send ``signals`` (50 ms apart) once ``marker`` is printed; the rest of the output."""
    try:
        deadline = time.monotonic() + 120
        assert proc.stdout is not None
        seen = []
        for line in proc.stdout:
            seen.append(line)
            if marker in line or time.monotonic() > deadline:
                break
        time.sleep(0.3)
        for sig in signals:
            proc.send_signal(sig)
            time.sleep(0.05)
        rest, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    return "".join(seen) + rest


@pytest.mark.parametrize(
    "signals",
    [[signal.SIGINT], [signal.SIGTERM], [signal.SIGHUP, signal.SIGTERM]],
    ids=["SIGINT", "SIGTERM", "SIGHUP then SIGTERM"],
)
def test_a_signal_stops_the_run_and_keeps_the_report_and_the_recording(tmp_path, signals):
    proc = _start("run", str(DEMO), "--out", str(tmp_path))
    out = _signal_after(proc, "FIND_OBJECT --found-->", signals)
    assert proc.returncode == 1, out  # the README's code for an interrupted run
    assert "Traceback" not in out and "Fatal" not in out, out
    first = signal.Signals(signals[0]).name
    assert f"interrupted by {first}" in out
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["error"] == "interrupted" and report["interrupted_by"] == first
    assert report["outcome"] == "failed" and report["transitions"]
    task = report["tasks"][0]
    if report["robot_stopped"]:  # the task filed what it knew
        assert task["failure"] == "interrupted"
        assert task["score"]["found"] == 1 and task["estimate"] is not None
        assert task["sim_time_s"] > 0
    schema = rr.chunk.RrdReader(tmp_path / "recording.rrd").store().schema()
    paths = {c.entity_path.lstrip("/") for c in schema.component_columns()}
    assert telemetry.LOG in paths


def test_sigterm_stops_the_menu_command_and_ends_the_menu():
    proc = _start("menu", stdin=subprocess.PIPE)
    assert proc.stdin is not None
    proc.stdin.write("s\n")  # START_STATEMACHINE; nothing after it: the signal ends the menu
    proc.stdin.flush()
    out = _signal_after(proc, "FIND_OBJECT --found-->", [signal.SIGTERM])
    assert proc.returncode == 1, out
    assert "interrupted" in out and "QUIT: ended by SIGTERM" in out
    assert "Traceback" not in out


def test_sigterm_ends_experiments_with_the_finished_tries_written(tmp_path):
    proc = _start("experiments", "--only", "exp1_card", "--trials", "3", "--out", str(tmp_path))
    out = _signal_after(proc, "exp1_card/fixed/1", [signal.SIGTERM])
    assert proc.returncode == 130, out
    results = json.loads((tmp_path / "results.json").read_text())
    assert not results["complete"] and 1 <= results["finished_tries"] < 15
    assert len(results["tries"]) == results["finished_tries"]
    assert "exp1_card" in (tmp_path / "report.md").read_text()
    assert "Traceback" not in out
