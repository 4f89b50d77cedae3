"""The electromagnet (seeds 000 and 002): several M5 bolts at full force, one at a force just
above one bolt's weight, and residual magnetisation that a straight rise out of a fixture's
hole does not shed but a move away at an angle does. A free magnet (25 x 20 mm) is moved by a
constraint over bolts on a plane; what is held is read from the magnet itself."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from top_app.sim.magnet import Electromagnet, MagnetParams

HEAD_R, HEAD_H, SHANK_R, SHANK_L = 0.00425, 0.005, 0.0025, 0.020  # ISO 4762 M5 x 20
BOLT_KG = 0.0044
HEAD_SHARE = (HEAD_R / 0.0125) ** 2  # the face the head covers
DT = 1 / 240
DOWN = p.getQuaternionFromEuler((math.pi, 0.0, 0.0))  # the magnet's +z (its face) down


class Bench:
    """A plane, a magnet moved by a constraint, and the bolts it may hold."""

    def __init__(self) -> None:
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(DT, physicsClientId=c)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        p.createMultiBody(0, plane, physicsClientId=c)
        shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=0.0125, height=0.02,
                                       physicsClientId=c)  # fmt: skip
        self.magnet = p.createMultiBody(0.2, shape, basePosition=(0, 0, 0.2),
                                        baseOrientation=DOWN, physicsClientId=c)  # fmt: skip
        self.drive = p.createConstraint(self.magnet, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0),
                                        (0, 0, 0), (0, 0, 0.2), childFrameOrientation=DOWN,
                                        physicsClientId=c)  # fmt: skip
        p.changeConstraint(self.drive, maxForce=500, physicsClientId=c)
        self.bolts: list[int] = []
        self.at = np.array([0.0, 0.0, 0.2])
        self.tool = Electromagnet(c, self.magnet, -1, self._share, lambda: self.bolts,
                                  MagnetParams(), face_offset=0.01)  # fmt: skip

    def _share(self, body: int) -> float:
        return HEAD_SHARE if body in self.bolts else 0.0

    def bolt(self, xy, yaw: float = 0.0, standing: bool = False) -> int:
        """A bolt lying on its side along ``yaw`` (its head at -x), or standing on its shank's
        end in a hole (``standing``: ``xy`` is then (x, y, z) of its head's underside)."""
        c = self.client
        shapes = p.createCollisionShapeArray(
            [p.GEOM_CYLINDER, p.GEOM_CYLINDER],
            radii=[HEAD_R, SHANK_R],
            lengths=[HEAD_H, SHANK_L],
            collisionFramePositions=[[0, 0, HEAD_H / 2], [0, 0, -SHANK_L / 2]],
            physicsClientId=c,
        )
        if standing:
            pos, orn = tuple(xy), (0, 0, 0, 1)
        else:
            pos = (xy[0], xy[1], HEAD_R)
            orn = p.getQuaternionFromEuler((0.0, -math.pi / 2, yaw))  # its axis along yaw
        body = p.createMultiBody(BOLT_KG, shapes, basePosition=pos, baseOrientation=orn,
                                 physicsClientId=c)  # fmt: skip
        # a bolt on its side rests on its head and its shank's end: it rolls in a circle, hard
        p.changeDynamics(body, -1, lateralFriction=0.4, rollingFriction=0.002,
                         spinningFriction=0.002, physicsClientId=c)  # fmt: skip
        self.bolts.append(body)
        return body

    def step(self, seconds: float) -> None:
        for _ in range(max(1, round(seconds / DT))):
            p.stepSimulation(physicsClientId=self.client)
            self.tool.update(DT)

    def move(self, to, seconds: float = 1.0) -> None:
        """The magnet's centre along a straight line to ``to``, at a steady speed."""
        start, end = self.at.copy(), np.asarray(to, float)
        n = max(1, round(seconds / DT))
        for k in range(1, n + 1):
            self.at = start + (end - start) * k / n
            p.changeConstraint(self.drive, self.at.tolist(), DOWN, maxForce=500,
                               physicsClientId=self.client)  # fmt: skip
            self.step(DT)

    def lower_until_held(self, xy, floor_z: float, force: float) -> None:
        """Over ``xy``, the force set, down until something is held or the face is 1 mm off
        ``floor_z``, then a little further (the wrist's contact stop), and up 10 cm."""
        self.move((xy[0], xy[1], 0.08), 0.5)
        self.tool.set_force(force)
        while self.at[2] - 0.01 > floor_z + 0.001 and not self.tool.held:
            self.move(self.at - np.array((0, 0, 0.001)), 0.02)
        self.step(0.3)
        self.move(self.at + np.array((0, 0, 0.1)), 1.5)
        self.step(0.5)

    def close(self) -> None:
        p.disconnect(self.client)


@pytest.fixture
def bench():
    b = Bench()
    yield b
    b.close()


def _row(bench: Bench, n: int, apart: float = 2 * HEAD_R * 1.02) -> list[int]:
    """``n`` bolts side by side, ``apart`` between their axes (by default touching), heads
    at -x."""
    return [bench.bolt((0.0, (k - (n - 1) / 2) * apart)) for k in range(n)]


def test_full_force_takes_several_bolts_and_a_low_force_one(bench):
    bolts = _row(bench, 3)
    bench.step(0.5)
    head_x = -SHANK_L / 2 - HEAD_H / 2  # the middle bolt's head, 2 * HEAD_R tall
    bench.lower_until_held((head_x + 0.012, 0.0), 2 * HEAD_R, 50.0)
    assert len(bench.tool.held) >= 2  # its neighbours cling to it (and are drawn in)
    assert all(p.getBasePositionAndOrientation(b)[0][2] > 0.05 for b in bench.tool.held)
    bench.tool.set_force(0.0)
    bench.step(0.3)  # off: the remanence holds each face part with 0.08 N, more than a bolt
    bench.move(bench.at + np.array((0.2, 0.0, 0.0)), 1.0)  # over elsewhere: still the face's
    assert set(bench.tool.held) <= set(bolts)


def test_a_force_just_above_a_bolt_s_weight_lifts_only_the_one_under_the_face(bench):
    """Seed 002's single pick: the face on one bolt's head, neighbours 3 cm to each side (13
    mm beyond the face's edge: the weak field's 6 mN there does not drag them over the
    table; 2 cm apart, they slid in under the face). The face bolt holds HEAD_SHARE of 0.6 N
    = 70 mN (it weighs 43 mN)."""
    bolts = _row(bench, 3, apart=0.03)
    bench.step(0.5)
    head_x = -SHANK_L / 2 - HEAD_H / 2
    bench.lower_until_held((head_x, 0.0), 2 * HEAD_R, 0.6)
    assert list(bench.tool.held) == [bolts[1]]
    assert p.getBasePositionAndOrientation(bolts[1])[0][2] > 0.05
    for other in (bolts[0], bolts[2]):
        assert p.getBasePositionAndOrientation(other)[0][2] < 0.01  # still on the table


def test_a_bolt_clinging_to_the_held_one_falls_off_at_a_low_force_not_at_full(bench):
    """Two bolts end to end, the second touching the first's shank's end from beyond the
    face: it clings through the first with a quarter of its hold. At full force (1.45 N) it
    comes up; at 0.6 N (17 mN, under its 43 mN) it falls back."""
    for force, expected in ((50.0, 2), (0.6, 1)):
        first = bench.bolt((0.0, 0.0))
        second = bench.bolt((SHANK_L + HEAD_H + 0.0003, 0.0))  # its head on the first's end
        bench.step(0.5)
        bench.lower_until_held((-SHANK_L / 2 - HEAD_H / 2, 0.0), 2 * HEAD_R, force)
        assert len(bench.tool.held) == expected, force
        depths = sorted(h.depth for h in bench.tool.held.values())
        assert depths == [0, 1][:expected]
        bench.tool.set_force(0.0)
        bench.move(bench.at + np.array((0.3, 0.3, 0.0)), 1.0)  # away, then off: shed at an angle
        for body in (first, second):
            p.removeBody(body, physicsClientId=bench.client)
        bench.bolts.clear()
        bench.tool.held.clear()


def _fixture(bench: Bench, depth: float = 0.025, hole: float = 0.006) -> float:
    """A block with a square hole at the origin (four boards round it); its top's height."""
    c = bench.client
    wall = 0.02
    for sx, sy, hx, hy in ((1, 0, wall / 2, hole / 2 + wall), (-1, 0, wall / 2, hole / 2 + wall),
                           (0, 1, hole / 2, wall / 2), (0, -1, hole / 2, wall / 2)):  # fmt: skip
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=(hx, hy, depth / 2),
                                       physicsClientId=c)  # fmt: skip
        x = sx * (hole / 2 + wall / 2)
        y = sy * (hole / 2 + wall / 2)
        p.createMultiBody(0, shape, basePosition=(x, y, depth / 2), physicsClientId=c)
    return depth


@pytest.mark.parametrize("away", ["straight", "at_an_angle"])
def test_residual_magnetisation_keeps_a_bolt_on_a_straight_rise_not_an_angled_one(bench, away):
    top = _fixture(bench)
    bolt = bench.bolt((0.0, 0.0, top + 0.0005), standing=True)  # its shank in the hole
    bench.step(0.5)
    face_on_head = top + HEAD_H + 0.01  # the magnet's centre with its face on the head
    bench.move((0.0, 0.0, face_on_head + 0.01), 0.5)
    bench.tool.set_force(0.6)
    bench.move((0.0, 0.0, face_on_head - 0.0005), 0.5)
    bench.step(0.3)
    assert list(bench.tool.held) == [bolt]
    bench.tool.set_force(0.0)  # inserted: off
    bench.step(0.3)
    if away == "straight":
        bench.move((0.0, 0.0, face_on_head + 0.06), 1.0)
        assert list(bench.tool.held) == [bolt]  # the remanence took it out of the hole
        assert p.getBasePositionAndOrientation(bolt)[0][2] > top + 0.04
    else:
        bench.move((0.03, 0.0, face_on_head + 0.03), 1.0)  # away at 45 degrees
        bench.step(0.5)
        assert not bench.tool.held
        pos = p.getBasePositionAndOrientation(bolt)[0]
        assert abs(pos[0]) < 0.004 and abs(pos[2] - top) < 0.003  # left in its hole
