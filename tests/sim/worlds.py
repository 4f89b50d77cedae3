"""Small test worlds: the robot at the origin facing +x, a desk it can reach over.

With ``arm_flex = wrist_flex = -pi/2`` the cup points straight down at (0.474, 0.049) in the
base frame, at height ``CUP_Z0 + arm_lift``; ``CARD_AT`` puts a card right under it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from top_app.missions.loader import load_mission
from top_app.sim.session import SimSession, start_session

DESK_X = 0.55
DESK = {"name": "desk", "x": DESK_X, "y": 0.0, "size": [0.5, 0.8, 0.72]}
CUP_XY = (0.4743, 0.049)
CUP_Z0 = 0.1448  # cup rim height at arm_lift 0 in the pick pose
UNDER_CUP = [round(CUP_XY[0] - DESK_X, 4), CUP_XY[1]]
PICK_POSE = {
    "arm_flex_joint": -math.pi / 2,
    "wrist_flex_joint": -math.pi / 2,
    "arm_roll_joint": 0.0,
    "wrist_roll_joint": 0.0,
}


def mission(objects: list[dict[str, Any]], **extra: Any) -> dict[str, Any]:
    world = {"tables": [dict(DESK)], "objects": objects, **extra.pop("world", {})}
    return {
        "name": "test-world",
        "map": {
            "waypoints": {
                "start": {"x": 0.0, "y": 0.0, "yaw_deg": 0, "gaze": [1.0, 0.0, 0.3]},
                "handover": {"x": 0.0, "y": 0.0, "yaw_deg": 90},
            },
            "start": "start",
            "viewpoints": ["start"],
            "handover_point": "handover",
        },
        "world": world,
        **extra,
    }


#: the magnet's stand before a bench: the two-stage tests' robot, 0.55 m from its front
BENCH_STAND = {"x": 0.15, "y": 0.0, "yaw_deg": 0, "gaze": [0.47, 0.0, 0.5]}


def bench_mission(name: str, seed: int, world: dict[str, Any]) -> dict[str, Any]:
    """A magnet mission of ``world`` with the robot at ``BENCH_STAND``."""
    return {
        "name": name,
        "seed": seed,
        "tool": "magnet",
        "map": {
            "waypoints": {"stand": dict(BENCH_STAND)},
            "start": "stand",
            "viewpoints": ["stand"],
        },
        "world": world,
    }


def session(tmp_path: Path, data: dict[str, Any]) -> SimSession:
    path = tmp_path / "mission.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return start_session(load_mission(path))


def lift_for(cup_height: float) -> float:
    return cup_height - CUP_Z0


def over(robot, cup_height: float) -> None:
    """Raise the arm, swing it into the pick pose, and lower the cup to ``cup_height``."""
    for targets in ({"arm_lift_joint": 0.69}, PICK_POSE, {"arm_lift_joint": lift_for(cup_height)}):
        result = robot.move_joints(targets)
        assert result.succeeded, result


def descend(robot, cup_height: float, speed: float = 0.02, stop_on_seal: bool = True):
    """Lower the cup slowly (as a pick does), stopping when the pressure sensor reports a seal."""
    import numpy as np

    from top_app.robot.types import JointTrajectory, Stop, StopCause

    start = robot.joint_state()["arm_lift_joint"]
    goal = lift_for(cup_height)
    duration = max(abs(start - goal) / speed, 0.05)
    traj = JointTrajectory(
        ("arm_lift_joint",), np.array([0.0, duration]), np.array([[start], [goal]])
    )
    robot.wait(0.2)  # the force sensor rings after a motion; take the baseline at rest
    f0 = robot.wrist_wrench().force

    def monitor(r):
        if stop_on_seal and r.suction().sucked:
            return Stop(StopCause.SEALED)
        if np.linalg.norm(r.wrist_wrench().force - f0) > 3.0:
            return Stop(StopCause.TOUCHED)
        return None

    return robot.follow_trajectory(traj, monitor=monitor)


def smooth_move(robot, targets: dict[str, float], duration: float):
    """A minimum-jerk move (bounded acceleration), the way a planned trajectory moves."""
    import numpy as np

    from top_app.robot.types import JointTrajectory

    names = tuple(targets)
    start = np.array([robot.joint_state()[n] for n in names])
    goal = np.array([targets[n] for n in names])
    s = np.linspace(0.0, 1.0, 60)
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    positions = start + np.outer(shape, goal - start)
    return robot.follow_trajectory(JointTrajectory(names, s * duration, positions))
