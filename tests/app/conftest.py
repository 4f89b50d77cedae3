"""Missions run once per test session and shared: the demo (as ``make demo`` runs it) and
the thesis missions; the determinism tests compare slowed-down runs against these (once per
xdist worker that needs them)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from top_app.cli import main

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "missions" / "demo.yaml"


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory) -> tuple[int, Path]:
    """``top demo``: its exit code and its output folder."""
    out = tmp_path_factory.mktemp("demo")
    code = main(["demo", "--out", str(out), "--quiet"])
    return code, out


@pytest.fixture(scope="session")
def mission_report(tmp_path_factory) -> Callable[[Path], tuple[int, dict]]:
    """``top run MISSION --no-record``, once per mission: its exit code and its report."""
    done: dict[Path, tuple[int, dict]] = {}

    def run(mission: Path) -> tuple[int, dict]:
        if mission not in done:
            out = tmp_path_factory.mktemp(mission.stem)
            code = main(["run", str(mission), "--out", str(out), "--no-record", "--quiet"])
            done[mission] = (code, json.loads((out / "report.json").read_text()))
        return done[mission]

    return run
