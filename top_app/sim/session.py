"""Put a mission's world and the simulated robot together: one call, ready to run."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from top_app.missions.loader import Mission
from top_app.robot.description import BASE_X, BASE_Y, BASE_YAW, NEUTRAL
from top_app.robot.tools import tool
from top_app.sim.ground_truth import GroundTruth
from top_app.sim.person import CrossingPerson, HandoverPerson
from top_app.sim.sim_robot import SimRobot
from top_app.sim.simulation import Simulation
from top_app.sim.world_builder import build_world


@dataclass
class SimSession:
    """The simulator side of a run. ``robot`` is all the software may use; ``truth`` is for
    scoring only."""

    sim: Simulation
    robot: SimRobot
    truth: GroundTruth
    person: HandoverPerson | None
    walkers: list[CrossingPerson]

    def close(self) -> None:
        self.sim.close()


def start_session(
    mission: Mission, seed: int | None = None, texture_dir: Path | None = None, gui: bool = False
) -> SimSession:
    spec = mission.spec
    seed = spec.seed if seed is None else seed
    sim = Simulation(physics_hz=spec.sim.physics_hz, seed=seed, gui=gui, tool=tool(spec.tool))
    build_world(sim, spec, mission.path, texture_dir)
    start = spec.map.waypoints[spec.map.start]
    pose = {
        BASE_X: start.x,
        BASE_Y: start.y,
        BASE_YAW: math.radians(start.yaw_deg),
        **NEUTRAL,
    }
    sim.robot.reset(pose)
    robot = SimRobot(sim, spec.sim, spec.faults, seed)
    if start.gaze is not None:
        yaw = math.radians(start.yaw_deg)
        gx, gy, gz = start.gaze
        point = np.array(
            [
                start.x + gx * math.cos(yaw) - gy * math.sin(yaw),
                start.y + gx * math.sin(yaw) + gy * math.cos(yaw),
                gz,
            ]
        )
        sim.robot.reset({**pose, **robot.gaze_targets(point)})
    sim.robot.hold()
    sim.settle(0.2)
    person = None
    if spec.world.person is not None:
        at = spec.world.person.at
        if isinstance(at, str):
            wp = spec.map.waypoints[at]
            yaw = math.radians(wp.yaw_deg)  # the person stands 0.6 m in front of the waypoint
            xy = np.array([wp.x + 0.6 * math.cos(yaw), wp.y + 0.6 * math.sin(yaw)])
        else:
            xy = np.array(at, dtype=float)
        person = HandoverPerson(sim, spec.world.person, xy, robot.cup)
    walkers = [CrossingPerson(sim, e, i) for i, e in enumerate(spec.world.events)]
    truth = GroundTruth(sim, robot.cup, person.has if person is not None else None)
    return SimSession(sim, robot, truth, person, walkers)
