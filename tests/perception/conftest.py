"""Fixtures of the perception tests: small simulated worlds, built the way tests/sim builds them.

The simulator and its mission files are used here only to make camera frames and to know the
truth to check against; the code under test sees nothing but the frames.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from top_app.missions.loader import Mission, load_mission
from top_app.sim.session import SimSession, start_session

# the test modules import tests/sim/worlds.py (the small test worlds) as ``worlds``
SIM_TESTS = Path(__file__).resolve().parents[1] / "sim"
if str(SIM_TESTS) not in sys.path:
    sys.path.insert(0, str(SIM_TESTS))


@pytest.fixture
def scene(tmp_path):
    """``scene(data)`` starts a session from a mission dict or a mission file and returns
    ``(session, mission)``; every session is closed after the test."""
    made: list[SimSession] = []

    def make(data: dict[str, Any] | Path) -> tuple[SimSession, Mission]:
        if isinstance(data, Path):
            path = data
        else:
            path = tmp_path / f"mission{len(made)}.yaml"
            path.write_text(yaml.safe_dump(data, sort_keys=False))
        m = load_mission(path)
        s = start_session(m)
        made.append(s)
        return s, m

    yield make
    for s in made:
        s.close()
