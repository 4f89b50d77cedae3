"""The simulation: one pybullet client, the robot, the world's bodies and simulated time.

Time moves only in :meth:`Simulation.step`, which advances the :class:`ManualClock` by one
physics step; robot commands step the simulation while they run. So a run is deterministic
for a given seed, and runs as fast as the CPU allows.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
import pybullet as p

from top_app.engine.clock import ManualClock
from top_app.robot.tools import SUCTION, Tool
from top_app.sim.robot_body import RobotBody

StepCallback = Callable[[float], None]


class BodyKind(StrEnum):
    TABLE = "table"
    OBJECT = "object"
    STORAGE_BOX = "storage_box"
    BIN = "bin"
    FIXTURE = "fixture"
    PERSON = "person"
    FLOOR = "floor"


@dataclass
class Body:
    """A named body of the world, of a :class:`BodyKind`."""

    name: str
    id: int
    kind: BodyKind
    type: str = ""
    spec: object = None
    info: dict = field(default_factory=dict)


class Simulation:
    """Owns the pybullet client; everything that touches physics goes through it."""

    def __init__(
        self, physics_hz: int = 240, seed: int = 0, gui: bool = False, tool: Tool = SUCTION
    ) -> None:
        """``gui`` opens pybullet's own window (it needs a display) to watch the world; the
        cameras still render with TinyRenderer, so what the robot sees is the same. The robot
        carries ``tool`` on its hand."""
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            raise RuntimeError("pybullet could not open its window (is there a display?)")
        self.dt = 1.0 / physics_hz
        self.physics_hz = physics_hz
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        p.setTimeStep(self.dt, physicsClientId=self.client)
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setPhysicsEngineParameter(
            deterministicOverlappingPairs=1, numSolverIterations=50, physicsClientId=self.client
        )
        self.bodies: dict[str, Body] = {}
        self._by_id: dict[int, Body] = {}
        floor_shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=self.client)
        floor = p.createMultiBody(0, floor_shape, physicsClientId=self.client)
        p.changeVisualShape(floor, -1, rgbaColor=[0.82, 0.8, 0.76, 1], physicsClientId=self.client)
        self.add_body(Body("floor", floor, BodyKind.FLOOR))
        self.tool = tool
        self.robot = RobotBody(self.client, tool.urdf)
        self.clock = ManualClock()
        self.step_count = 0
        self._pre: list[StepCallback] = []
        self._post: list[StepCallback] = []
        self.lock = threading.RLock()  # one thread steps the physics at a time
        self._closed = False

    # -- bodies ---------------------------------------------------------------------------
    def add_body(self, body: Body) -> Body:
        if body.name in self.bodies:
            raise ValueError(f"duplicate body name {body.name!r}")
        self.bodies[body.name] = body
        self._by_id[body.id] = body
        return body

    def body_by_id(self, body_id: int) -> Body | None:
        return self._by_id.get(body_id)

    def objects(self) -> list[Body]:
        return [b for b in self.bodies.values() if b.kind == BodyKind.OBJECT]

    # -- time -----------------------------------------------------------------------------
    def on_pre_step(self, cb: StepCallback) -> None:
        """``cb(dt)`` before every physics step (controllers, forces)."""
        self._pre.append(cb)

    def on_post_step(self, cb: StepCallback) -> None:
        """``cb(dt)`` after every physics step (sensors, suction, bookkeeping)."""
        self._post.append(cb)

    def step(self, n: int = 1) -> None:
        with self.lock:
            for _ in range(n):
                for cb in self._pre:
                    cb(self.dt)
                p.stepSimulation(physicsClientId=self.client)
                self.step_count += 1
                self.clock.advance(self.dt)
                for cb in self._post:
                    cb(self.dt)

    def settle(self, seconds: float) -> None:
        """Let the world come to rest before the run starts (time is not counted)."""
        with self.lock:
            for _ in range(round(seconds / self.dt)):
                p.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        if not self._closed:
            p.disconnect(physicsClientId=self.client)
            self._closed = True

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
