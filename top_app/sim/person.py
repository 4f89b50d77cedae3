"""People in the world: one who takes what is held out to them, and ones who walk across.

The handover person reaches for an object held on the suction cup within arm's reach, waits
``take_delay_s``, then pulls it towards themselves with a force that grows over one second to
``pull_force_n`` (the wrist sensor feels the pull grow, as with a real hand). Once it comes off
the cup they hold it, and after ``STOW_AFTER_S`` put it away (off the stage), so that a second
handover finds their hand free; what they were given stays theirs. A crossing person is a
body that walks a straight line at a set time, for testing the robot's collision monitoring.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from top_app.missions.schema import PersonCrossing, PersonSpec
from top_app.sim.simulation import Body, BodyKind, Simulation
from top_app.sim.suction import SuctionCup

REACH_M = 0.55
OFFERED_STILL_M_S = 0.05  # an object moving slower than this within reach is held out
OFFERED_ABOVE_M = 0.8  # ... and held up above this (a folded arm carries it at 0.6-0.7 m)
HAND_HEIGHT_M = 1.0
BODY_RADIUS_M = 0.18
BODY_HEIGHT_M = 1.7
#: how near a walking person lets the robot come ahead of them before they stop and wait:
#: the near end of personal space (proxemics' 0.45 m, less the body radius already modelled)
PERSONAL_M = 0.3
STOW_AFTER_S = 3.0  # how long the person holds what they took before putting it away
STOWED_AT = np.array([70.0, 70.0])  # where put-away objects lie (off the stage, one apart)


#: the most a person pushes with, on the robot or anything else: a firm push (a heavy door
#: takes 30-50 N), well above the scoring's 10 N, so a person who walks into the robot is
#: still rated; a kinematic body would push with whatever the solver needs (400-1200 N)
PUSH_N = 50.0
#: the body's mass as its driver feels it: light, so it keeps its walking pace (50 N moves
#: 0.5 kg at 100 m/s^2), while what it pushes with is capped by the driver; and a bump at
#: walking speed (1.4 m/s) meets the robot at about 155 N for a solver step (5 kg: over
#: 600 N), under ISO/TS 15066's transient limits for the body (hand, arm, chest: 280-300 N)
DRIVEN_KG = 0.5


class PersonBody:
    """A standing person: a cylinder that physics moves, held upright and walked by a
    driver (a constraint to the world) whose force is capped at ``PUSH_N``, so whatever they
    run into, the robot included, feels at most what a person would push with. Tables do not
    stop them: the mission gives their way, and a real person steps round the desk's corner
    that the coarse cylinder would clip (the thesis's crossing passes between the robot and
    the desk's front edge); the robot and the objects do."""

    def __init__(self, sim: Simulation, xy: np.ndarray, rgba: list[float]) -> None:
        c = self.client = sim.client
        col = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=BODY_RADIUS_M, height=BODY_HEIGHT_M, physicsClientId=c
        )
        vis = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=BODY_RADIUS_M,
            length=BODY_HEIGHT_M,
            rgbaColor=rgba,
            physicsClientId=c,
        )
        where = self._at(xy)
        self.id = p.createMultiBody(DRIVEN_KG, col, vis, where, physicsClientId=c)
        # no friction on the floor (the driver walks them) and no tipping over
        p.changeDynamics(self.id, -1, lateralFriction=0.0, physicsClientId=c)
        self.driver = p.createConstraint(
            self.id, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], where, physicsClientId=c
        )
        p.changeConstraint(self.driver, where, maxForce=PUSH_N, physicsClientId=c)
        for table in sim.bodies.values():
            if table.kind == BodyKind.TABLE:
                for link in range(-1, p.getNumJoints(table.id, physicsClientId=c)):
                    p.setCollisionFilterPair(self.id, table.id, -1, link, 0, physicsClientId=c)

    @staticmethod
    def _at(xy: np.ndarray) -> list[float]:
        return [float(xy[0]), float(xy[1]), BODY_HEIGHT_M / 2]

    def position(self) -> np.ndarray:
        return np.array(p.getBasePositionAndOrientation(self.id, physicsClientId=self.client)[0])

    def walk_to(self, xy: np.ndarray, jump: bool = False) -> None:
        """Where the person means to be: the driver pulls them there (held up by what is in
        the way); a ``jump`` (onto or off the stage) puts them there at once."""
        where = self._at(xy)
        if jump:
            p.resetBasePositionAndOrientation(
                self.id, where, [0, 0, 0, 1], physicsClientId=self.client
            )
            p.resetBaseVelocity(self.id, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        p.changeConstraint(self.driver, where, maxForce=PUSH_N, physicsClientId=self.client)


@dataclass
class HandoverState:
    reaching_since: float | None = None
    holding: int | None = None  # body id of the object taken
    constraint: int | None = None
    held_since: float | None = None
    received: list[int] = field(default_factory=list)  # every object taken, put away or not


class HandoverPerson:
    """Stands at ``xy`` facing the robot's side of the room."""

    def __init__(self, sim: Simulation, spec: PersonSpec, xy: np.ndarray, cup: SuctionCup) -> None:
        self.sim, self.spec, self.cup = sim, spec, cup
        self.xy = np.asarray(xy, dtype=float)
        self.person = PersonBody(sim, self.xy, [0.3, 0.5, 0.8, 1])
        self.body = sim.add_body(
            Body(
                "person",
                self.person.id,
                BodyKind.PERSON,
                "person",
                spec,
            )
        )
        self.state = HandoverState()
        sim.on_pre_step(self._pull)
        sim.on_post_step(self._update)

    @property
    def hand_point(self) -> np.ndarray:
        return np.array([self.xy[0], self.xy[1], HAND_HEIGHT_M])

    def _offered(self, pulling: bool) -> int | None:
        """The object on the cup if it is held out to the person: within reach of their hand,
        held up towards it and still there until they take hold of it (a robot that carries
        it past, folded and low, is not offering it, also when it stops by them to look; one
        they pull on moves, and they go on pulling)."""
        body = self.cup.attached_body
        if body is None:
            return None
        c = self.sim.client
        pos = np.array(p.getBasePositionAndOrientation(body, physicsClientId=c)[0])
        if np.linalg.norm(pos - self.hand_point) > REACH_M or pos[2] < OFFERED_ABOVE_M:
            return None
        speed = float(np.linalg.norm(p.getBaseVelocity(body, physicsClientId=c)[0]))
        return body if pulling or speed <= OFFERED_STILL_M_S else None

    def _pull(self, dt: float) -> None:
        st = self.state
        now = self.sim.clock.now()
        since = st.reaching_since
        body = self._offered(since is not None and now - since >= self.spec.take_delay_s)
        if body is None or st.holding is not None:
            st.reaching_since = None if body is None else st.reaching_since
            return
        if st.reaching_since is None:
            st.reaching_since = now
        if now - st.reaching_since < self.spec.take_delay_s:
            return
        pulling_for = now - st.reaching_since - self.spec.take_delay_s
        force = self.spec.pull_force_n * min(1.0, pulling_for / 1.0)
        pos = np.array(p.getBasePositionAndOrientation(body, physicsClientId=self.sim.client)[0])
        towards = self.hand_point - pos
        towards[2] = 0.0  # the hand takes the object where it is held, pulling it level
        direction = towards / max(np.linalg.norm(towards), 1e-6)
        p.applyExternalForce(
            body,
            -1,
            (direction * force).tolist(),
            pos.tolist(),
            p.WORLD_FRAME,
            physicsClientId=self.sim.client,
        )
        self._last_pulled = body

    def has(self, body: int) -> bool:
        """Whether the person was given ``body`` (held now, or put away)."""
        return body in self.state.received

    def _stow(self) -> None:
        """Put the held object away: the hand is free for the next one."""
        st, c = self.state, self.sim.client
        assert st.holding is not None and st.constraint is not None
        p.removeConstraint(st.constraint, physicsClientId=c)
        spot = STOWED_AT + np.array([len(st.received), 0.0])
        p.resetBasePositionAndOrientation(
            st.holding, [*spot, 0.05], [0, 0, 0, 1], physicsClientId=c
        )
        st.holding, st.constraint, st.held_since = None, None, None

    def _update(self, dt: float) -> None:
        """Once the pulled object is off the cup, take it: hold it and draw it to the hand."""
        st = self.state
        if st.holding is not None and self.sim.clock.now() - (st.held_since or 0.0) > STOW_AFTER_S:
            self._stow()
        pulled = getattr(self, "_last_pulled", None)
        self._last_pulled = None
        if st.holding is not None or pulled is None or self.cup.attached_body == pulled:
            return
        pos = np.array(p.getBasePositionAndOrientation(pulled, physicsClientId=self.sim.client)[0])
        if np.linalg.norm(pos - self.hand_point) > REACH_M + 0.1:
            return
        towards = self.hand_point - pos
        towards[2] = 0.0
        grip = pos + 0.15 * towards / max(np.linalg.norm(towards), 1e-6)  # away from the cup
        base = np.array([*self.xy, BODY_HEIGHT_M / 2])
        st.holding, st.held_since = pulled, self.sim.clock.now()
        st.received.append(pulled)
        st.constraint = p.createConstraint(
            self.body.id,
            -1,
            pulled,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            parentFramePosition=(grip - base).tolist(),
            childFramePosition=[0, 0, 0],
            physicsClientId=self.sim.client,
        )
        p.changeConstraint(st.constraint, maxForce=20.0, physicsClientId=self.sim.client)


class CrossingPerson:
    """Walks from ``from`` to ``to`` at ``speed``, starting ``at_s`` seconds into the run, and
    reacts to the robot as people do: stops while any part of it is within
    ``PERSONAL_M`` ahead (or touching), and walks on once it is clear again. The robot's
    monitoring is tested on a person who crosses its way, not on one who walks through it."""

    def __init__(self, sim: Simulation, event: PersonCrossing, index: int) -> None:
        self.sim, self.event = sim, event
        self.start = np.array(event.from_, dtype=float)
        self.end = np.array(event.to, dtype=float)
        self.walked = 0.0  # metres along the way so far
        self.waited_s = 0.0  # how long they stood for the robot
        self.trail: list[tuple[float, np.ndarray]] = []  # (time, x y) while on stage
        self.off_stage = np.array([50.0 + index, 50.0])
        self._on_stage = False
        self.person = PersonBody(sim, self.off_stage, [0.8, 0.4, 0.3, 1])
        self.body = sim.add_body(
            Body(
                f"walker_{index}",
                self.person.id,
                BodyKind.PERSON,
                "walker",
                event,
            )
        )
        sim.on_pre_step(self._move)

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    def position(self) -> np.ndarray | None:
        """Where the walker is now, or None before they appear or after they left."""
        if self.sim.clock.now() < self.event.at_s or self.walked > self.length:
            return None
        return self.start + (self.end - self.start) * (self.walked / max(self.length, 1e-9))

    def position_at(self, t: float) -> np.ndarray | None:
        """Where the walker was at time ``t`` (from their trail), or None if off stage."""
        times = [when for when, _ in self.trail]
        k = bisect.bisect_right(times, t + 1e-9) - 1
        if k < 0 or (k == len(self.trail) - 1 and self.position() is None):
            return None
        return self.trail[k][1]

    def _robot_ahead(self) -> bool:
        """Whether a part of the robot is within ``PERSONAL_M`` of the walker and ahead of
        them (within 90 degrees of their way), or touches them."""
        c = self.sim.client
        way = (self.end - self.start) / max(self.length, 1e-9)
        here = np.array(p.getBasePositionAndOrientation(self.body.id, physicsClientId=c)[0])
        near = p.getClosestPoints(self.body.id, self.sim.robot.id, PERSONAL_M, physicsClientId=c)
        for point in near:
            towards = np.array(point[6][:2]) - here[:2]  # the robot's closest point
            if point[8] <= 0.0 or float(towards @ way) > 0.0:
                return True
        return False

    def _move(self, dt: float) -> None:
        now = self.sim.clock.now()
        if now >= self.event.at_s and self.walked <= self.length:
            if self.event.stops_for_robot and self._robot_ahead():
                self.waited_s += dt
            else:
                self.walked += self.event.speed * dt
        xy = self.position()
        on_stage = xy is not None
        if xy is None:
            xy = self.off_stage
        else:
            self.trail.append((now, xy))
        self.person.walk_to(xy, jump=on_stage != self._on_stage)
        self._on_stage = on_stage
