"""Where the base could stand instead when a pick has no plan from where it is: all round the
object, the far side of a table included, and under a deep top's edge when only that reaches
(backed off clear of it, for the knee look to check)."""

from __future__ import annotations

import math

import numpy as np

from actions.grasps import Grasp
from actions.standpoint import BASE_CLEAR_M, standpoint
from top_app.perception.obstacles import VoxelMap
from top_app.perception.scene import PerceivedScene
from top_app.perception.table_plane import UP, TablePlane, plane_frame
from top_app.planning.scene import PlanningScene
from top_app.planning.table_model import footprint_distance
from top_app.robot.description import CONTROLLED, NEUTRAL

DOWN = np.array([0.0, 0.0, -1.0])
HERE = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])  # at the origin, facing +x


def _top(x: float, size: tuple[float, float], height: float) -> TablePlane:
    centre = np.array([x, 0.0, height])
    half = np.array(size) / 2
    hull = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    return TablePlane(UP, height, plane_frame(UP, centre), np.array(size), hull, 1000, 0.0)


def _card_on(table: TablePlane, dx: float) -> list[Grasp]:
    point = table.centre + np.array([dx, 0.0, 0.0008])
    return [
        Grasp(point, DOWN, yaw, k, f"yaw {yaw:.1f}") for k, yaw in enumerate((0.0, math.pi / 2))
    ]


def _faces(stand, point: np.ndarray) -> bool:
    """Whether the base at ``stand`` faces ``point`` within 45 degrees (the arm reaches ahead
    and to the left)."""
    bearing = math.atan2(point[1] - stand.y, point[0] - stand.x)
    return math.cos(bearing - stand.yaw) > math.cos(math.radians(45))


def _stand_by(scene: PlanningScene, table: TablePlane, dx: float):
    empty = VoxelMap(np.zeros(0, dtype=np.int64), 0.015)
    scene.update(PerceivedScene(table, empty, 0.0))
    return standpoint(scene, _card_on(table, dx), HERE, (0.1, 0.05))


def test_a_card_at_the_far_edge_is_reached_from_the_far_side():
    """A desk 0.4 m deep whose near edge is 0.61 m ahead: a card 3 cm from its far edge is out
    of reach from here, and the standpoint is round the desk, facing back."""
    scene = PlanningScene()
    try:
        desk = _top(0.81, (0.4, 0.8), 0.72)
        stand = _stand_by(scene, desk, 0.17)
        assert stand is not None
        assert stand.x > 1.01  # beyond the far edge
        assert _faces(stand, desk.centre + np.array([0.17, 0.0, 0.0]))  # back towards the card
        assert footprint_distance(desk, np.array([stand.x, stand.y])) >= BASE_CLEAR_M
    finally:
        scene.close()


def test_a_card_deep_on_a_counter_gets_a_standpoint_off_the_edge_the_base_may_go_under():
    """A 0.9 m square counter 0.7 m high: a card 0.33 m in from every edge has no IK with the
    base clear of the top, but has it with the base's front under the edge; the standpoint
    is backed off clear (the pick from there looks under the edge before counting on it). A
    top too low to go under gets none."""
    scene = PlanningScene()
    try:
        counter = _top(1.2, (0.9, 0.9), 0.7)
        stand = _stand_by(scene, counter, 0.12)
        assert stand is not None
        assert BASE_CLEAR_M <= footprint_distance(counter, np.array([stand.x, stand.y])) < 0.5
        low = _top(1.2, (0.9, 0.9), 0.36)
        assert _stand_by(scene, low, 0.12) is None
    finally:
        scene.close()


def test_over_a_high_counter_the_standpoint_is_for_the_lower_pre_grasp():
    """A counter 0.88 m high: 10 cm over a card the hand cannot point down from any side (the
    wrist is at its limit), 5 cm over it it can. With only the usual pre-grasp there is no
    standpoint; with the lower one too (the pick tries it next) there is one, round the far
    side (wild seed 139, try 5: a box 11 cm from a 0.83 m counter's far edge)."""
    scene = PlanningScene()
    try:
        counter = _top(0.81, (0.4, 0.8), 0.88)
        empty = VoxelMap(np.zeros(0, dtype=np.int64), 0.015)
        scene.update(PerceivedScene(counter, empty, 0.0))
        card = _card_on(counter, 0.17)
        assert standpoint(scene, card, HERE, (0.1,)) is None
        stand = standpoint(scene, card, HERE, (0.1, 0.05))
        assert stand is not None
        assert stand.x > 1.01 and _faces(stand, counter.centre + np.array([0.17, 0.0, 0.0]))
    finally:
        scene.close()


def test_a_card_mid_way_into_a_long_coffee_table_gets_a_standpoint_off_its_side():
    """A coffee table 0.72 x 1.6 m, 0.5 m high: a card half way in, 0.35 m from its end, is
    reached only with the base's front under a long side; the first IK goals found all round
    lie deeper under it than the knee guess allows, so more are asked for (wild seed 149 try
    7: no standpoint, the task failed at its only viewpoint)."""
    scene = PlanningScene()
    try:
        table = _top(0.75, (0.72, 1.6), 0.5)
        empty = VoxelMap(np.zeros(0, dtype=np.int64), 0.015)
        scene.update(PerceivedScene(table, empty, 0.0))
        point = table.centre + np.array([0.0, 0.45, 0.0008])
        card = [Grasp(point, DOWN, yaw, k, "g") for k, yaw in enumerate((0.0, math.pi / 2))]
        stand = standpoint(scene, card, HERE, (0.1, 0.05))
        assert stand is not None
        assert footprint_distance(table, np.array([stand.x, stand.y])) >= BASE_CLEAR_M
    finally:
        scene.close()
