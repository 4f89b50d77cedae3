"""Seed 002's electromagnet on the robot's hand (``tool: magnet``): a blind grab at full force
comes up with several nuts, a force just above one nut's weight with one, and the wrist's
force sensor weighs what was grabbed (the magnet's counterpart of the cup's pressure sensor).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.sim.worlds import UNDER_CUP, descend, mission, over, session
from top_app.sim.object_catalog import CATALOG

NUT = CATALOG["nut"]
NUT_N = NUT.mass_kg * 9.81
DESK_TOP = 0.72


def _nuts(offsets: list[float]) -> list[dict]:
    """Nuts lying flat on the desk in a row along y, ``offsets`` from the point under the face."""
    x, y = UNDER_CUP
    return [{"type": "nut", "on": "desk", "at": [x, round(y + d, 4)]} for d in offsets]


def _grab(tmp_path, offsets: list[float], force_n: float):
    """Lower the magnet at ``force_n`` onto the row until the wrist feels the touch, lift it
    10 cm; the session, what the magnet holds and the wrist's weighing of it."""
    s = session(tmp_path, mission(_nuts(offsets), tool="magnet"))
    robot = s.robot
    over(robot, DESK_TOP + 0.05)
    robot.wait(0.3)
    empty = robot.wrist_wrench().force.copy()
    robot.set_magnet_force(force_n)
    touch = descend(robot, DESK_TOP - 0.01, stop_on_seal=False)
    assert touch.status.name == "STOPPED", touch
    lift = robot.joint_state()["arm_lift_joint"] + 0.10
    assert robot.move_joints({"arm_lift_joint": lift}).succeeded
    robot.wait(0.5)
    weight = float(np.linalg.norm(robot.wrist_wrench().force - empty))
    return s, robot.magnet.held_bodies, weight


def test_a_blind_grab_at_full_force_comes_up_with_several_nuts_the_wrist_weighs(tmp_path):
    s, held, weight = _grab(tmp_path, [-0.025, 0.0, 0.025], 50.0)
    try:
        assert len(held) >= 2
        for body in held:  # up with the hand, 10 cm over the desk
            assert s.sim.body_by_id(body) is not None
        assert weight == pytest.approx(len(held) * NUT_N, rel=0.2)
    finally:
        s.close()


def test_a_force_just_above_one_nut_s_weight_takes_one(tmp_path):
    """The face nut holds its share (0.61) of 1 N, 0.61 N against its 0.33 N; a neighbour
    clinging to it would get a quarter of that, less than it weighs."""
    s, held, weight = _grab(tmp_path, [-0.025, 0.0, 0.025], 1.0)
    try:
        assert len(held) == 1
        assert weight == pytest.approx(NUT_N, rel=0.2)
    finally:
        s.close()


def test_a_magnet_robot_has_no_suction_and_a_cup_robot_no_magnet(tmp_path):
    s = session(tmp_path, mission([], tool="magnet"))
    try:
        with pytest.raises(ValueError, match="no suction"):
            s.robot.set_suction(True)
        with pytest.raises(ValueError, match="magnet force"):
            s.robot.set_magnet_force(80.0)
    finally:
        s.close()
    s = session(tmp_path, mission([]))
    try:
        with pytest.raises(NotImplementedError, match="not a magnet"):
            s.robot.set_magnet_force(10.0)
    finally:
        s.close()
