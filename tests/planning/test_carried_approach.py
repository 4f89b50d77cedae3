"""The approach of a load carried face down: joint-space lines that keep the cup level (the
free planner's path tilted it 24 degrees and broke the seal: random bin try 1)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tests.planning.planning_scenes import NEUTRAL_Q
from top_app.perception.table_plane import UP, TablePlane, plane_frame
from top_app.planning.carried_approach import MAX_EXTRA_TILT_DEG, carried_approach, tilt_deg
from top_app.planning.carry import transport_arm
from top_app.planning.collision import CollisionWorld
from top_app.planning.planner import motion_free
from top_app.planning.scene import HeldObject

#: a gelatin box held by its end: 85 mm hanging under the cup
ON_END = HeldObject(0.073, 0.028, 0.085)
#: the bench of the bin missions: 0.5 m high, its front edge 0.45 m ahead of the base
BENCH_X, BENCH_SIZE = 0.7, np.array([0.5, 1.4, 0.5])
TOP = float(BENCH_SIZE[2])


def _bench() -> TablePlane:
    centre = np.array([BENCH_X, 0.0, TOP])
    hx, hy = BENCH_SIZE[:2] / 2
    hull = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return TablePlane(UP, TOP, plane_frame(UP, centre), BENCH_SIZE[:2].copy(), hull, 1000, 0.0)


@pytest.fixture(scope="module")
def scene():
    world = CollisionWorld(padding=0.01)
    world.add_floor()
    world.add_table("table", _bench())
    world.attach_box(np.array([ON_END.length, ON_END.width, ON_END.thickness]) / 2,
                     ON_END.pose_in_cup())  # fmt: skip
    q0 = transport_arm(NEUTRAL_Q.copy())
    q0[1] = -0.28  # where random bin try 1 stood to place
    yield world, q0
    world.close()


def test_the_load_reaches_its_cell_with_the_cup_kept_down(scene):
    world, q0 = scene
    assert not world.in_collision(q0)
    cup_at = np.array([0.56, -0.4, TOP + ON_END.thickness + 0.06])  # over its first cell
    found = carried_approach(world, q0, cup_at, (0.0, np.pi))
    assert found is not None
    path, yaw = found
    assert yaw in (0.0, np.pi)
    assert all(motion_free(world, a, b) for a, b in itertools.pairwise(path))
    limit = max(tilt_deg(world, q0), tilt_deg(world, path[-1])) + MAX_EXTRA_TILT_DEG
    for a, b in itertools.pairwise(path):
        for s in np.linspace(0.0, 1.0, 21):
            assert tilt_deg(world, a + (b - a) * s) <= limit + 1e-6


def test_no_level_way_over_a_wall_is_none(scene):
    world, q0 = scene
    # a cell under the bench's top: the cup cannot get there level (nor at all)
    assert carried_approach(world, q0, np.array([0.6, -0.3, TOP - 0.2]), (0.0,)) is None
