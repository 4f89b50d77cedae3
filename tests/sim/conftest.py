"""Shared fixtures of the simulator tests."""

from __future__ import annotations

import pytest
from worlds import mission, session


@pytest.fixture
def world(tmp_path):
    """``world(objects, **mission_keys)`` builds a test world; every session is closed after."""
    made = []

    def make(objects, **extra):
        s = session(tmp_path, mission(objects, **extra))
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()
