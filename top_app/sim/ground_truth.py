"""GROUND TRUTH — the only code that reads simulator truth to judge outcomes.

It is for scoring and reports only: where the target ended (on the cup, in the box, handed
over, on a table, on the floor), which other objects moved and by how much, and which bodies
the robot touched. States, workers, perception and planning never import this module; they
see the world only through the robot's sensors and the map (see docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.sim.simulation import BodyKind, Simulation
from top_app.sim.suction import SuctionCup


class Where(StrEnum):
    ON_CUP = "on_cup"
    IN_BOX = "in_box"
    HANDED_OVER = "handed_over"
    ON_TABLE = "on_table"
    ON_OBJECT = "on_object"
    ON_FLOOR = "on_floor"
    ELSEWHERE = "elsewhere"


#: where an object resting on a body of each kind is
RESTS_ON = {
    BodyKind.TABLE: Where.ON_TABLE,
    BodyKind.OBJECT: Where.ON_OBJECT,
    BodyKind.FLOOR: Where.ON_FLOOR,
}


@dataclass(frozen=True)
class Location:
    """Where an object is; ``support`` names the table or object it rests on."""

    kind: Where
    support: str | None = None


class GroundTruth:
    def __init__(self, sim: Simulation, cup: SuctionCup, person_has=None) -> None:
        self.sim, self.cup = sim, cup
        self._person_has = person_has  # callable(body id) -> whether the person has it
        self.initial = {b.name: self.pose(b.name) for b in sim.objects()}
        self.contacts: dict[str, float] = {}  # robot contact with non-target bodies: max force
        self._ignore: set[int] = set()
        sim.on_post_step(self._record_contacts)

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        pos, quat = p.getBasePositionAndOrientation(
            self.sim.bodies[name].id, physicsClientId=self.sim.client
        )
        return np.array(pos), np.array(quat)

    def cup_offset(self, name: str) -> float:
        """How far the object's centre lies from the cup's axis (m): the grasp's precision."""
        cup_pos, cup_quat = self.cup.cup_pose()
        axis = Rotation.from_quat(cup_quat).as_matrix()[:, 2]
        d = self.pose(name)[0] - np.asarray(cup_pos)
        return float(np.linalg.norm(d - (d @ axis) * axis))

    def set_target(self, name: str | None) -> None:
        """Contacts with the target (and the floor) do not count as collisions; a target
        named late (of several alike, the one the robot went for) drops the contacts with
        it recorded so far."""
        self._ignore = {self.sim.bodies["floor"].id}
        if name is not None:
            self._ignore.add(self.sim.bodies[name].id)
            self.contacts.pop(name, None)

    def _record_contacts(self, dt: float) -> None:
        robot = self.sim.robot.id
        for c in p.getContactPoints(bodyA=robot, physicsClientId=self.sim.client):
            other = c[2]
            if other == robot or other in self._ignore:
                continue
            body = self.sim.body_by_id(other)
            name = body.name if body else f"body{other}"
            self.contacts[name] = max(self.contacts.get(name, 0.0), float(c[9]))

    def poses(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Every object's pose now (a task's start, to tell what it moved)."""
        return {b.name: self.pose(b.name) for b in self.sim.objects()}

    def displacement(self, name: str, since: dict | None = None) -> float:
        start = (since or self.initial)[name]
        return float(np.linalg.norm(self.pose(name)[0] - start[0]))

    def moved_objects(
        self, threshold_m: float = 0.005, exclude: str | None = None, since: dict | None = None
    ) -> dict:
        """Objects farther than ``threshold_m`` from where they were (at the start, or at
        ``since``, a :meth:`poses` snapshot), but ``exclude``."""
        start = since or self.initial
        return {
            n: d for n in start if n != exclude and (d := self.displacement(n, start)) > threshold_m
        }

    def location(self, name: str) -> Location:
        body = self.sim.bodies[name]
        if self.cup.attached_body == body.id:
            return Location(Where.ON_CUP)
        if self._person_has is not None and self._person_has(body.id):
            return Location(Where.HANDED_OVER)
        pos = self.pose(name)[0]
        box = self.sim.bodies.get("storage_box")
        if box is not None and _inside_box(pos, box):
            return Location(Where.IN_BOX)
        for c in p.getContactPoints(bodyA=body.id, physicsClientId=self.sim.client):
            other = self.sim.body_by_id(c[2])
            if other is None or c[7][2] < 0.3:  # the normal on the support must point up
                continue
            kind = RESTS_ON.get(other.kind)
            if kind is not None:
                return Location(kind, None if kind == Where.ON_FLOOR else other.name)
        if pos[2] < 0.05:
            return Location(Where.ON_FLOOR)
        return Location(Where.ELSEWHERE)


def _inside_box(pos: np.ndarray, box) -> bool:
    frame = box.info["frame"]
    local = frame.rotation.inv().apply(pos - frame.position)
    lx, ly, h = box.spec.size
    return abs(local[0]) < lx / 2 and abs(local[1]) < ly / 2 and -0.01 < local[2] < h
