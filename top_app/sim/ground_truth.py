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

from top_app.robot.description import BASE_LINKS
from top_app.sim.simulation import BodyKind, Simulation
from top_app.sim.suction import SuctionCup


class Where(StrEnum):
    ON_CUP = "on_cup"
    IN_BOX = "in_box"
    HANDED_OVER = "handed_over"
    ON_TABLE = "on_table"
    ON_OBJECT = "on_object"
    ON_FLOOR = "on_floor"
    IN_BIN = "in_bin"
    IN_FIXTURE = "in_fixture"
    ELSEWHERE = "elsewhere"


#: where an object resting on a body of each kind is
RESTS_ON = {
    BodyKind.TABLE: Where.ON_TABLE,
    BodyKind.OBJECT: Where.ON_OBJECT,
    BodyKind.FLOOR: Where.ON_FLOOR,
    BodyKind.BIN: Where.IN_BIN,
    BodyKind.FIXTURE: Where.IN_FIXTURE,
}


class Face(StrEnum):
    """Which side of the other body a contact is on, from the normal on it: a top face (the
    normal points up) is what things rest on; anything else is a side."""

    TOP = "top"
    SIDE = "side"


UP_COS = 0.7  # a contact normal within 45 degrees of up is on a top face
BOX_BODY = "storage_box"  # the storage box's name in the world


@dataclass(frozen=True)
class Pair:
    """Who touched what: a robot link (or the object it holds, ``held``) and a body's face."""

    part: str
    other: str
    face: Face
    held: bool = False

    def __str__(self) -> str:
        part = f"{self.part} (held)" if self.held else self.part
        return f"{part} - {self.other} ({self.face})"


@dataclass(frozen=True)
class Touch:
    """The hardest moment of one pair's contact: the peak normal force, when (on the robot's
    clock) and in which state of the machine."""

    pair: Pair
    peak_n: float
    time_s: float
    state: str | None

    def as_dict(self, t0: float = 0.0) -> dict:
        return {
            "robot": self.pair.part,
            "held": self.pair.held,
            "other": self.pair.other,
            "face": str(self.pair.face),
            "peak_n": round(self.peak_n, 2),
            "time_s": round(self.time_s - t0, 3),
            "state": self.state,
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
        #: every contact of the robot, and of what it holds, with other bodies (the floor
        #: under the base aside): each pair's hardest moment; the scoring rates them
        self.contacts: dict[Pair, Touch] = {}
        self.state: str | None = None  # the machine's state now, told by the scorer
        self._links = {i: name for name, i in sim.robot.link_index.items()}
        sim.on_post_step(self._record_contacts)

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        pos, quat = p.getBasePositionAndOrientation(
            self.sim.bodies[name].id, physicsClientId=self.sim.client
        )
        return np.array(pos), np.array(quat)

    def type_of(self, name: str) -> str:
        """The catalog type of the object ``name`` (what a detector should have called it)."""
        return self.sim.bodies[name].type

    def cup_offset(self, name: str) -> float:
        """How far the object's centre lies from the cup's axis (m): the grasp's precision."""
        cup_pos, cup_quat = self.cup.cup_pose()
        axis = Rotation.from_quat(cup_quat).as_matrix()[:, 2]
        d = self.pose(name)[0] - np.asarray(cup_pos)
        return float(np.linalg.norm(d - (d @ axis) * axis))

    def _record_contacts(self, dt: float) -> None:
        sim, robot = self.sim, self.sim.robot.id
        floor = sim.bodies["floor"].id
        for c in p.getContactPoints(bodyA=robot, physicsClientId=sim.client):
            if c[2] == robot:
                continue
            link = self._links.get(c[3], f"link{c[3]}")
            if c[2] != floor or link not in BASE_LINKS:  # the base stands on the floor
                self._note(link, False, c)
        held = self.cup.attached_body
        if held is not None:
            name = self._name(held)
            for c in p.getContactPoints(bodyA=held, physicsClientId=sim.client):
                if c[2] != robot:
                    self._note(name, True, c)

    def _name(self, body_id: int) -> str:
        body = self.sim.body_by_id(body_id)
        return body.name if body else f"body{body_id}"

    def _note(self, part: str, held: bool, c: tuple) -> None:
        # the normal points from the other body (B) to A: up means A rests on B's top
        face = Face.TOP if c[7][2] > UP_COS else Face.SIDE
        pair = Pair(part, self._name(c[2]), face, held)
        force = float(c[9])
        last = self.contacts.get(pair)
        if last is None or force > last.peak_n:
            self.contacts[pair] = Touch(pair, force, self.sim.clock.now(), self.state)

    def people(self) -> set[str]:
        return {b.name for b in self.sim.bodies.values() if b.kind == BodyKind.PERSON}

    def peak_by_body(self) -> dict[str, float]:
        """Each touched body's hardest contact with the robot or what it held (N)."""
        out: dict[str, float] = {}
        for touch in self.contacts.values():
            out[touch.pair.other] = max(out.get(touch.pair.other, 0.0), touch.peak_n)
        return out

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
        box = self.sim.bodies.get(BOX_BODY)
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
