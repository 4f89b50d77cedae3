"""The transport pose against the suction model's loads, without the simulator's dynamics.

For every object the robot picks, held centred or off its centre, the still loads in the
transport pose (the seal's pull-off plus peel, and its shear) must leave the seal a margin
for the carry's accelerations: the limits are the simulated cup's (its holding force and
lip friction), the loads the formula its physics uses.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from top_app.planning.carry import (
    CARRY_SHARE_MAX,
    carry_share,
    keeps_hold,
    needs_transport,
    path_keeps,
    transport_configuration,
)
from top_app.planning.collision import CollisionWorld
from top_app.planning.scene import HeldObject
from top_app.robot.description import CONTROLLED, CUP_LINK, NEUTRAL_ARM, WRIST_FLEX
from top_app.robot.seal_loads import CUP_RIM_RADIUS_M, SealLoads, static_loads
from top_app.sim.object_catalog import CATALOG
from top_app.sim.suction import SuctionParams

#: the still load may take this share of the seal's limits: the rest is for the carry's swing
MARGIN = 0.5
#: the hand's farthest reach from the base's centre while carrying (the footprint is 0.21 m)
MAX_REACH_M = 0.40
#: the detector's classes the cup can cover: the pushpin's 10 mm head is narrower than its rim
TARGETS = [
    name
    for name, t in CATALOG.items()
    if t.detector_class is not None and t.size_m[1] / 2 > CUP_RIM_RADIUS_M
]


@pytest.fixture(scope="module")
def world():
    w = CollisionWorld()
    w.add_floor()
    yield w
    w.close()


def held(name: str, offset: tuple[float, float] = (0.0, 0.0), turn: float = 0.0) -> HeldObject:
    length, width, thickness = CATALOG[name].size_m
    return HeldObject(length, width, thickness, offset, turn)


def loads_at(world: CollisionWorld, q: np.ndarray, name: str, obj: HeldObject) -> SealLoads:
    world.set_configuration(q)
    _, quat = world.link_pose(CUP_LINK)
    rot = Rotation.from_quat(quat)
    centre, _ = obj.pose_in_cup()
    return static_loads(CATALOG[name].mass_kg, rot.apply(centre), rot.as_matrix()[:, 2])


def offsets(name: str) -> list[tuple[float, float]]:
    """Centred, and off the centre by up to 2 cm (or to the coin's edge) four ways."""
    reach = min(0.02, CATALOG[name].size_m[1] / 2 - 0.009)
    out = [(0.0, 0.0)]
    for d in (reach / 2, reach):
        out += [(d, 0.0), (-d, 0.0), (0.0, d), (d / math.sqrt(2), -d / math.sqrt(2))]
    return out


def test_the_seal_model_and_the_planner_share_the_cup_s_rim():
    assert SuctionParams().cup_radius_m == CUP_RIM_RADIUS_M


@pytest.mark.parametrize("name", TARGETS)
def test_still_loads_in_the_transport_pose_are_within_the_seal_s_limits(world, name):
    params = SuctionParams()
    hold = params.max_force_n
    q0 = np.zeros(len(CONTROLLED))
    for offset in offsets(name):
        obj = held(name, offset, turn=0.4)
        world.attach_box(obj.half_extents(), obj.pose_in_cup())
        q = transport_configuration(world, q0, obj)
        loads = loads_at(world, q, name, obj)
        assert loads.pull <= MARGIN * hold, (name, offset, loads)
        assert loads.shear <= MARGIN * params.friction * hold, (name, offset, loads)
        assert not world.collisions(q), (name, offset, world.collisions(q))
        boxes = world.link_boxes(q)
        corners = np.concatenate([boxes[:, 0, :2], boxes[:, 1, :2]])
        assert np.linalg.norm(corners, axis=1).max() <= MAX_REACH_M, (name, offset)
    world.detach()


def test_a_centred_load_hangs_under_a_cup_facing_straight_down(world):
    obj = held("box")
    world.attach_box(obj.half_extents(), obj.pose_in_cup())
    q = transport_configuration(world, np.zeros(len(CONTROLLED)), obj)
    world.set_configuration(q)
    axis = Rotation.from_quat(world.link_pose(CUP_LINK)[1]).as_matrix()[:, 2]
    assert axis @ np.array([0.0, 0.0, -1.0]) > math.cos(math.radians(1.0))
    loads = loads_at(world, q, "box", obj)
    weight = CATALOG["box"].mass_kg * 9.81
    assert loads.pull == pytest.approx(weight, rel=1e-6) and loads.shear < 1e-6
    world.detach()


def test_the_wrist_tilts_a_box_held_2_cm_off_its_centre_so_it_peels_less(world):
    """Straight down, a box held 2 cm off its centre levers the rim with its weight: pull and
    peel 3.1 N, over the 3 N a full seal holds; tilted, well under it."""
    obj = held("box", (0.02, 0.0))
    world.attach_box(obj.half_extents(), obj.pose_in_cup())
    q = transport_configuration(world, np.zeros(len(CONTROLLED)), obj)
    straight = transport_configuration(world, np.zeros(len(CONTROLLED)), None)
    hold = SuctionParams().max_force_n
    assert loads_at(world, straight, "box", obj).pull > hold
    assert loads_at(world, q, "box", obj).pull < 0.5 * hold
    world.detach()


def test_neutral_s_upright_face_loads_the_seal_more_than_the_transport_pose(world):
    obj = held("box")
    world.attach_box(obj.half_extents(), obj.pose_in_cup())
    q0 = np.zeros(len(CONTROLLED))
    neutral = q0.copy()
    for joint, value in NEUTRAL_ARM.items():
        neutral[CONTROLLED.index(joint)] = value
    transport = transport_configuration(world, q0, obj)
    upright, down = loads_at(world, neutral, "box", obj), loads_at(world, transport, "box", obj)
    assert upright.peel > 1.3 and down.peel < 1e-6  # the box's weight through 15 mm, or none
    assert upright.ratio(3.0, 0.8) > down.ratio(3.0, 0.8)
    world.detach()


def test_light_loads_are_carried_at_neutral_the_box_in_the_transport_pose(world):
    """The robot's own object models decide: a card or a coin loads neutral's upright seal by
    a few per cent of its limits and is carried compactly there; the box is not."""
    from top_app.perception.localize import MASS_KG

    q0 = np.zeros(len(CONTROLLED))
    neutral = q0.copy()
    for joint, value in NEUTRAL_ARM.items():
        neutral[CONTROLLED.index(joint)] = value
    for name, at_neutral in (("card", True), ("coin", True), ("box", False)):
        length, width, thickness = CATALOG[name].size_m
        obj = HeldObject(length, width, thickness, mass_kg=MASS_KG[name])
        assert MASS_KG[name] == CATALOG[name].mass_kg  # the robot's model is the object's
        assert needs_transport(world, neutral, obj) is not at_neutral, name
    # a card held at its corner still hangs light enough
    card = HeldObject(0.086, 0.054, 0.0008, (0.02, 0.015), mass_kg=MASS_KG["card"])
    assert not needs_transport(world, neutral, card)


def test_a_carry_that_tilts_a_box_held_by_its_end_fails_the_seal_s_test(world):
    """A box held at its end hangs its weight 4 cm under the cup: the transport pose keeps
    it within the carry's limit, a path through a cup tilted by 30 degrees does not (a planned
    fold did that and the box fell into the bin), and a start already above the limit (a load
    held off its centre) bounds the test instead of failing every configuration."""
    on_end = HeldObject(0.028, 0.06, 0.085, mass_kg=0.097)
    q = np.zeros(len(CONTROLLED))
    down = transport_configuration(world, q, on_end)
    tilted = down.copy()
    tilted[CONTROLLED.index(WRIST_FLEX)] += math.radians(30.0)
    assert carry_share(world, down, on_end) < CARRY_SHARE_MAX < carry_share(world, tilted, on_end)
    keep = keeps_hold(world, on_end, [down, down])
    assert path_keeps([down, down], keep) and not path_keeps([down, tilted, down], keep)
    heavy = replace(on_end, mass_kg=0.3)
    start = carry_share(world, down, heavy)
    assert start > CARRY_SHARE_MAX and keeps_hold(world, heavy, [down, down])(down)
    assert not keeps_hold(world, heavy, [down, down])(tilted)
