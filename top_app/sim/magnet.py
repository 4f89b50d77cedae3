"""Electromagnet physics: seed 002's gripper (25 mm face, 50 N at most, its force set per
stage by pulse-width modulation) with seed 000's reach (parts move about 5 cm from the tip).

What the two-stage method needs from it, and how each follows from one set force:
- **Several at once, or one**: the face's flux is shared by the steel parts on it. A part on
  the face is held with the share of the face its contact covers, measured by rays out of a
  grid of points on the face (a bolt's 8.5 mm head an eighth of the 25 mm face, a nut's ring
  more than half; a neighbour that only reaches under the face's edge, a sliver); a part
  clinging to a held part gets ``through_share`` of that one's hold, and so on down a chain.
  At full force a blind grab into a pile comes up with a cluster; at a force just above one
  part's weight only the part touching the face stays.
- **Pulled in from near**: a free part within ``reach_m`` is drawn towards the face centre
  with its nominal share (``ferrous_share``: its flattest side's) of the force falling off
  as ``(1 + d / d0) ** -3`` (a dipole's near field): a bolt 5 cm off is dragged over a table
  at full force, one 2 cm off jumps on.
- **Residual magnetisation** (seed 002's failure): switched off, a part that was on the face
  keeps ``residual_n``, more than a bolt weighs, so a straight rise out of a fixture's hole
  takes it along; the face holds sideways only by friction, so a move away at an angle, the
  hole's wall holding the bolt, shears it off.

A held part is a fixed constraint to the tool's link whose force is capped at its hold; the
part comes off when the constraint's pull-off exceeds the hold, its shear the face's
friction times the hold, or it drifts (the solver could not keep it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.sim.magnet_poses import Catch, HangOf, caught_by_head, flat_pose, hanging_pose
from top_app.sim.robot_body import RAY_MASK_WORLD, ROBOT_COLLISION_GROUP

#: body id -> the share of the face its flattest side covers (0: not steel): what draws a free
#: part in; on the face, the share it does cover holds it
FerrousShare = Callable[[int], float]
#: points of the face where its cover is measured: a square grid 1.5 mm apart within the disc
#: (unit radius), about 220 of them
_GRID = np.arange(-1.0, 1.0 + 1e-9, 0.12)
FACE_GRID = np.array([(x, y) for x in _GRID for y in _GRID if x * x + y * y <= 1.0])
#: body id -> half its thickness where its +-z faces are flat ones that lie flat on the face
#: (a nut), None where no side of it does (a bolt's round shank)
FlatHalf = Callable[[int], "float | None"]
FLAT_WITHIN_DEG = 80.0  # a flat side this near square to the face is drawn flat onto it
SETTLE_S = 0.1  # the time it is given to get there before its drift counts
#: a bolt hanging by its head this near square to the face is drawn flush onto it again
HEAD_FLUSH_DEG = 30.0
RAY_BACK_M = 0.002  # the rays start inside the magnet: a part pressed into the face is hit


@dataclass(frozen=True)
class MagnetParams:
    max_force_n: float = 50.0  # seed 002: the retention on steel covering the whole face
    face_radius_m: float = 0.0125  # seed 002: 25 mm in diameter
    reach_m: float = 0.05  # seed 000: the field acts about 5 cm from the tip
    near_field_m: float = 0.010  # d0 of the fall-off (a bolt 5 cm off at full force: 27 mN)
    contact_m: float = 0.0015  # a part this near the face, or a held part, is held
    through_share: float = 0.25  # what a part passes on to one clinging to it
    residual_n: float = 0.08  # switched off: a 4.4 g bolt (43 mN) stays on
    friction: float = 0.4  # steel on the face: the sideways hold over the normal one
    coil_time_constant_s: float = 0.02
    #: the loads a part comes off under are smoothed over this: a part flying onto the face
    #: gives the solver's constraint a one-step spike, a pull that lasts opens the contact
    response_s: float = 0.03
    detach_distance_m: float = 0.004


@dataclass
class Held:
    body: int
    constraint: int
    depth: int  # 0: on the face; n: through n held parts
    through: int | None  # the held part it clings to (None: the face)
    hold_n: float = 0.0
    pull_n: float = 0.0  # the smoothed pull-off and shear on it
    shear_n: float = 0.0
    in_tool: np.ndarray = field(default_factory=lambda: np.zeros(3))  # its origin, tool frame
    settling_s: float = 0.0  # a part pulled flat onto the face: how long it may take to get there
    catch: Catch | None = None  # a bolt caught by its head, to hang once it is lifted clear


class Electromagnet:
    """The magnet on a link of ``body`` (its face ``face_offset`` along the link's +z, facing
    +z); :meth:`update` runs after every physics step."""

    def __init__(
        self,
        client: int,
        body: int,
        link: int,
        ferrous_share: FerrousShare,
        candidates: Callable[[], list[int]],
        params: MagnetParams | None = None,
        face_offset: float = 0.0,
        flat_half: FlatHalf | None = None,
        hang_of: HangOf | None = None,
    ) -> None:
        self.client, self.body, self.link = client, body, link
        self.flat_half = flat_half or (lambda body: None)
        self.hang_of = hang_of or (lambda body: None)
        self.params = params or MagnetParams()
        self.ferrous_share = ferrous_share
        self.candidates = candidates  # the bodies that might be steel (the world's objects)
        self.face_offset = face_offset
        self.commanded_n = 0.0  # the set force (0: off)
        self.force_n = 0.0  # the coil's force now (it follows the set one)
        self.remanent = False  # off with parts on the face: they hold ``residual_n`` each
        self.held: dict[int, Held] = {}
        self._gaps: dict[int, float] = {}  # how far each covering body was off the face
        self._masses: dict[int, list[tuple[int, float]]] = {}
        # the face's rays pass through the tool (and the robot) as the cup's do
        p.setCollisionFilterGroupMask(
            body, link, ROBOT_COLLISION_GROUP, 0xFFFF, physicsClientId=client
        )

    # -- commands and readings -------------------------------------------------------------------
    def set_force(self, newtons: float) -> None:
        """The force the coil is driven to (0 switches it off), at most ``max_force_n``."""
        self.commanded_n = float(np.clip(newtons, 0.0, self.params.max_force_n))

    @property
    def held_bodies(self) -> tuple[int, ...]:
        return tuple(sorted(self.held))

    def face_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The face's centre and its rotation matrix (its +z points away from the tool)."""
        if self.link < 0:
            pos, quat = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        else:
            state = p.getLinkState(self.body, self.link, physicsClientId=self.client)
            pos, quat = state[4], state[5]
        rot = Rotation.from_quat(quat).as_matrix()
        return np.asarray(pos) + rot[:, 2] * self.face_offset, rot

    # -- dynamics --------------------------------------------------------------------------------
    def update(self, dt: float) -> None:
        prm = self.params
        self.force_n += (self.commanded_n - self.force_n) * (
            1.0 - math.exp(-dt / prm.coil_time_constant_s)
        )
        # switched off with parts on the face, the steel stays magnetised while they touch
        self.remanent = self.commanded_n == 0.0 and bool(self.held)
        if not self.held and (self.commanded_n == 0.0 or self.force_n <= 1e-3):
            return  # off and holding nothing: no field, nothing to measure
        cover = self.coverage()
        if self.commanded_n > 0.0 and self.force_n > 1e-3:
            self._pull_free_parts()
            self._attach_touching(cover)
        self._update_holds(dt, cover)

    def _share(self, body: int) -> float:
        return float(np.clip(self.ferrous_share(body), 0.0, 1.0))

    def coverage(self) -> dict[int, float]:
        """The share of the face each body covers: the face's grid points whose ray, out of
        the face along its axis, meets that body first within ``contact_m`` of the face."""
        centre, rot = self.face_pose()
        axis = rot[:, 2]
        points = centre + (self.params.face_radius_m * FACE_GRID) @ rot[:, :2].T
        starts = points - axis * RAY_BACK_M
        ends = points + axis * self.params.contact_m
        hits = p.rayTestBatch(
            starts.tolist(),
            ends.tolist(),
            collisionFilterMask=RAY_MASK_WORLD,  # through the magnet they start in
            physicsClientId=self.client,
        )
        counts: dict[int, int] = {}
        self._gaps = {}
        length = RAY_BACK_M + self.params.contact_m
        for hit in hits:
            body = hit[0]
            if body >= 0 and body != self.body:
                counts[body] = counts.get(body, 0) + 1
                gap = max(0.0, hit[2] * length - RAY_BACK_M)
                self._gaps[body] = min(gap, self._gaps.get(body, gap))
        return {b: n / len(FACE_GRID) for b, n in counts.items()}

    def _face_holds(self, cover: dict[int, float]) -> dict[int, float]:
        """Each face part's hold: the force over the share of the face it covers (and
        ``residual_n`` each while remanent, for as long as it touches the face)."""
        face = [h.body for h in self.held.values() if h.depth == 0]
        holds = {b: self.force_n * cover.get(b, 0.0) for b in face}
        if self.remanent:  # the coil's field dies away; the remanence stays
            return {
                b: max(hold, self.params.residual_n if cover.get(b, 0.0) > 0 else 0.0)
                for b, hold in holds.items()
            }
        return holds

    def _pull_free_parts(self) -> None:
        """Free steel parts in reach are drawn in: towards the face with its force over their
        nominal share, and towards each held part with what that one passes on (its hold
        times ``through_share``: the held steel is magnetised too, so a cluster grows as the
        face dwells in a pile); each by the strongest of these, falling off with the gap."""
        prm = self.params
        centre, rot = self.face_pose()
        falloff = lambda gap: (1.0 + max(gap, 0.0) / prm.near_field_m) ** -3  # noqa: E731
        for body in self._near():
            if body in self.held or body == self.body:
                continue
            share = self._share(body)
            if share <= 0.0:
                continue
            pos = np.asarray(p.getBasePositionAndOrientation(body, physicsClientId=self.client)[0])
            # (force, towards, at, link): a long part is pulled by each link's near end, with
            # that link's share of the steel (a bolt's shank under the face rises though its
            # head is nearer: the field acts on all of it, not on the nearest point only)
            pulls: list[tuple[float, np.ndarray, np.ndarray, int]] = []
            if self.hang_of(body) is not None:
                for link, part in self._mass_shares(body):
                    near = self._nearest(body, centre, rot, link)
                    if near is not None and near[0] <= prm.reach_m:
                        force = self.force_n * share * part * falloff(near[0])
                        pulls.append((force, centre - near[1], near[1], link))
            else:
                nearest = self._nearest(body, centre, rot)
                if nearest is not None and nearest[0] <= prm.reach_m:
                    pulls.append(
                        (self.force_n * share * falloff(nearest[0]), centre - pos, pos, -1)
                    )
            best = sum(pull[0] for pull in pulls)
            for held in self.held.values():
                source = held.hold_n * prm.through_share * share
                if source <= best:
                    continue
                points = p.getClosestPoints(held.body, body, prm.reach_m,
                                            physicsClientId=self.client)  # fmt: skip
                if not points:
                    continue
                near = min(points, key=lambda q: q[8])
                pull = source * falloff(near[8])
                if pull > best:
                    best = pull
                    pulls = [(pull, np.asarray(near[5]) - np.asarray(near[6]), pos, -1)]
            if best <= 0.0:
                continue
            if best > self._weight(body):  # a part asleep in a pile wakes only if it will move
                p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP,
                                 physicsClientId=self.client)  # fmt: skip
            for force, towards, at, link in pulls:
                length = float(np.linalg.norm(towards))
                if length < 1e-9 or force <= 0.0:
                    continue
                p.applyExternalForce(body, link, (towards / length * force).tolist(),
                                     np.asarray(at).tolist(), p.WORLD_FRAME,
                                     physicsClientId=self.client)  # fmt: skip

    def _weight(self, body: int) -> float:
        return sum(m for _, m in self._link_masses(body)) * 9.81

    def _link_masses(self, body: int) -> list[tuple[int, float]]:
        """(link, mass) of each of the body's links (a bolt's shank is one of its own)."""
        if body not in self._masses:
            links = range(-1, p.getNumJoints(body, physicsClientId=self.client))
            self._masses[body] = [
                (k, p.getDynamicsInfo(body, k, physicsClientId=self.client)[0]) for k in links
            ]
        return self._masses[body]

    def _mass_shares(self, body: int) -> list[tuple[int, float]]:
        masses = self._link_masses(body)
        total = sum(m for _, m in masses)
        return [(k, m / total) for k, m in masses]

    def _near(self) -> list[int]:
        """The candidates whose bounding boxes reach into the field's (the face's reach round
        it, and round what it holds): one broadphase query, not a distance test per part of
        a bin of sixty at every step."""
        centre, _ = self.face_pose()
        reach = self.params.reach_m + self.params.face_radius_m
        lo, hi = centre - reach, centre + reach
        for held in self.held:
            for link in range(-1, p.getNumJoints(held, physicsClientId=self.client)):
                a, b = p.getAABB(held, link, physicsClientId=self.client)
                lo = np.minimum(lo, np.asarray(a) - reach)
                hi = np.maximum(hi, np.asarray(b) + reach)
        found = p.getOverlappingObjects(lo.tolist(), hi.tolist(), physicsClientId=self.client)
        inside = {body for body, _ in found or ()}
        return [b for b in self.candidates() if b in inside]

    def _nearest(self, body: int, centre: np.ndarray, rot: np.ndarray, link: int | None = None):
        """(gap, the point of ``body`` (of its ``link``; None: of any) nearest the face's
        disc), or None beyond the reach."""
        reach = self.params.reach_m + self.params.face_radius_m
        only = {} if link is None else {"linkIndexB": link}
        points = p.getClosestPoints(self.body, body, reach, linkIndexA=self.link,
                                    physicsClientId=self.client, **only)  # fmt: skip
        best = None
        for pt in points:
            on_body = np.asarray(pt[6])  # the point on ``body``
            local = rot.T @ (on_body - centre)
            radial = max(0.0, math.hypot(local[0], local[1]) - self.params.face_radius_m)
            gap = math.hypot(radial, max(local[2], 0.0))
            if best is None or gap < best[0]:
                best = (gap, on_body)
        return best

    def _attach_touching(self, cover: dict[int, float]) -> None:
        """Free steel parts that cover some of the face, or touch a held part, are held."""
        prm = self.params
        changed = True
        while changed:
            changed = False
            for body in self._near():
                if body in self.held or body == self.body or self._share(body) <= 0.0:
                    continue
                if cover.get(body, 0.0) > 0.0:
                    self._attach(body, 0, None, self._gaps.get(body, 0.0))
                    changed = True
                    continue
                for held in list(self.held.values()):
                    near = p.getClosestPoints(held.body, body, prm.contact_m,
                                              physicsClientId=self.client)  # fmt: skip
                    if near:
                        self._attach(body, held.depth + 1, held.body)
                        changed = True
                        break

    def _attach(
        self, body: int, depth: int, through: int | None, gap: float = 0.0, may_hang: bool = True
    ) -> None:
        """Hold ``body`` where it is, or, ``gap`` off the face, where it jumps to: on it; a
        flat part on the face is drawn flat onto it (the field's torque turns it flush)."""
        if self.link < 0:
            tool_pos, tool_quat = p.getBasePositionAndOrientation(
                self.body, physicsClientId=self.client
            )
        else:
            state = p.getLinkState(self.body, self.link, physicsClientId=self.client)
            tool_pos, tool_quat = state[0], state[1]  # the link's centre of mass frame
        obj_pos, obj_quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        settling = 0.0
        flat = self._flat_pose(body, obj_pos, obj_quat) if depth == 0 else None
        if flat is None and depth == 0:
            flat = self._flush_head(body, obj_pos, obj_quat)
        if flat is not None:
            obj_pos, obj_quat = flat
            settling = SETTLE_S
        elif gap > 0.0:
            obj_pos = tuple(np.asarray(obj_pos) - self.face_pose()[1][:, 2] * gap)
        inv_pos, inv_quat = p.invertTransform(tool_pos, tool_quat)
        rel_pos, rel_quat = p.multiplyTransforms(inv_pos, inv_quat, obj_pos, obj_quat)
        constraint = p.createConstraint(
            self.body, self.link, body, -1, p.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=rel_pos, childFramePosition=[0, 0, 0],
            parentFrameOrientation=rel_quat, physicsClientId=self.client,
        )  # fmt: skip
        catch = None
        hang = self.hang_of(body) if depth == 0 and flat is None and may_hang else None
        if hang is not None:
            centre, rot = self.face_pose()
            catch = caught_by_head(centre, rot, obj_pos, obj_quat, *hang)
        self.held[body] = Held(body, constraint, depth, through, in_tool=np.asarray(rel_pos),
                               settling_s=settling, catch=catch)  # fmt: skip

    def _flat_pose(self, body: int, pos, quat) -> tuple[tuple, tuple] | None:
        half = self.flat_half(body)
        if half is None:
            return None
        return flat_pose(*self.face_pose(), pos, quat, half, FLAT_WITHIN_DEG)

    def _flush_head(self, body: int, pos, quat) -> tuple[tuple, tuple] | None:
        """Where a bolt hanging by its head (axis within ``HEAD_FLUSH_DEG`` of the face's, its
        head against it) comes onto the face again after it slid: flush, as a nut's flat
        side is (the head's top is flat; the field's torque turns it so). Held as it was, the
        tilt it slid in stayed, and with it the shank's end a millimetre or two off the axis
        (a bolt's centre of mass under its head swings it as the hand stops)."""
        hang = self.hang_of(body)
        if hang is None:
            return None
        centre, rot = self.face_pose()
        axis = Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])
        if float(axis @ -rot[:, 2]) < math.cos(math.radians(HEAD_FLUSH_DEG)):
            return None
        catch = caught_by_head(centre, rot, pos, quat, *hang)
        return None if catch is None else hanging_pose(catch, centre, rot, quat)

    def _swing(self, held: Held) -> None:
        """A lone bolt caught by its head, lifted clear of the table: put hanging from the face
        (:mod:`top_app.sim.magnet_poses`). In a cluster the others hold it as it is."""
        catch = held.catch
        centre, rot = self.face_pose()
        if catch is None or centre[2] - catch.face_z < catch.swing_rise_m:
            return
        held.catch = None
        if len(self.held) > 1:
            return
        quat = p.getBasePositionAndOrientation(held.body, physicsClientId=self.client)[1]
        at, turned = hanging_pose(catch, centre, rot, quat)
        p.resetBasePositionAndOrientation(held.body, at, turned, physicsClientId=self.client)
        p.resetBaseVelocity(held.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        p.removeConstraint(held.constraint, physicsClientId=self.client)
        self.held.pop(held.body)
        self._attach(held.body, 0, None, may_hang=False)
        self.held[held.body].settling_s = SETTLE_S

    def _update_holds(self, dt: float, cover: dict[int, float]) -> None:
        prm = self.params
        for held in [h for h in self.held.values() if h.catch is not None]:
            self._swing(held)
        holds = self._face_holds(cover)
        for held in sorted(self.held.values(), key=lambda h: h.depth):
            if held.depth == 0:
                held.hold_n = holds.get(held.body, 0.0)
            else:
                parent = self.held.get(held.through) if held.through is not None else None
                held.hold_n = 0.0 if parent is None else parent.hold_n * prm.through_share
        _, rot = self.face_pose()
        axis = rot[:, 2]
        smooth = 1.0 - math.exp(-dt / prm.response_s)
        for held in sorted(self.held.values(), key=lambda h: h.depth):
            if held.body not in self.held:
                continue
            if held.hold_n < 1e-4:
                self._release(held.body)
                continue
            p.changeConstraint(held.constraint, maxForce=held.hold_n, physicsClientId=self.client)
            applied = p.getConstraintState(held.constraint, physicsClientId=self.client)
            force = -np.asarray(applied[:3])  # on the part
            along = float(force @ axis)  # < 0: the face pulls the part towards it
            shear = float(np.linalg.norm(force - along * axis))
            held.pull_n += (max(0.0, -along) - held.pull_n) * smooth
            held.shear_n += (shear - held.shear_n) * smooth
            pulled_off = held.pull_n > 0.98 * held.hold_n
            sheared_off = held.shear_n > prm.friction * held.hold_n
            if held.settling_s > 0.0:  # being drawn flat: the pull that turns it is the field's
                held.settling_s = max(0.0, held.settling_s - dt)
                continue
            if pulled_off or sheared_off or self._drift(held) > prm.detach_distance_m:
                self._release(held.body)

    def _drift(self, held: Held) -> float:
        if self.link < 0:
            pos, quat = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        else:
            state = p.getLinkState(self.body, self.link, physicsClientId=self.client)
            pos, quat = state[0], state[1]
        obj, _ = p.getBasePositionAndOrientation(held.body, physicsClientId=self.client)
        local = Rotation.from_quat(quat).inv().apply(np.asarray(obj) - np.asarray(pos))
        return float(np.linalg.norm(local - held.in_tool))

    def _release(self, body: int) -> None:
        """``body`` comes off, and every part that clung to it."""
        held = self.held.pop(body, None)
        if held is None:
            return
        p.removeConstraint(held.constraint, physicsClientId=self.client)
        for other in [h.body for h in self.held.values() if h.through == body]:
            self._release(other)
