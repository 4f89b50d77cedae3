"""Fixtures of the worker tests: ``scene(objects, **world)`` builds and closes a scene."""

from __future__ import annotations

import pytest
from robot_scenes import make_scene, mission_data


@pytest.fixture
def scene(tmp_path):
    made = []

    def make(objects, desk=None, settings=None, **world):
        kwargs = {"desk": desk} if desk is not None else {}
        s = make_scene(tmp_path, mission_data(objects, **kwargs, **world), **(settings or {}))
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()
