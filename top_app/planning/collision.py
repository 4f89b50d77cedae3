"""The planning scene: the whole robot (hand and cup included) against what it perceived.

The thesis's planner knew only the gripper centre, so the hand pushed cards away and touched
the spam can and the table. Here every collision shape of the robot is checked, in its own
pybullet DIRECT client (never the simulator's), against obstacles built from perception only:
the floor, the table's collision box, voxels, the storage box, and the object held on the cup.

The check follows pybullet-planning's design: joint limits, set the joints, re-place the held
object, then self pairs (no adjacent or always-touching links) and obstacles. ``padding`` grows
the robot's geometry (the thesis's proposed enlarged gripper model): a pair collides when its
distance is under the padding, measured with ``getClosestPoints``. Broad phase: link and
obstacle AABBs (grown by the padding) are compared in numpy first, so only pairs that could
touch reach pybullet's narrow phase; that keeps a check at tens of microseconds.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from top_app.planning.robot_model import LOAD_FLAGS, Limits, read_limits
from top_app.planning.work import WorkMeter
from top_app.robot.description import (
    CONTROLLED,
    CUP_LINK,
    MIMIC_OF,
    MIMIC_RATIO,
    NEVER_TOUCHING,
    TORSO,
    URDF,
)

HELD = "held"  # the name of the attached object in collision reports
_MAX_COMPOUND = 16  # pybullet keeps only the first 16 shapes of a createCollisionShapeArray
_MAX_LINKS = 127  # and at most 127 links per multibody
_IDENTITY = (0.0, 0.0, 0.0, 1.0)
_FEW_PARTS = 64  # obstacle parts up to which the broad phase compares every pair at once


@dataclass(frozen=True, slots=True)
class Contact:
    """One reason a configuration is invalid: ``part`` (a robot link, :data:`HELD`, or a joint
    beyond its limits, then ``other`` is None) touches ``other`` (a link or an obstacle).
    Code asks ``part``; ``str()`` is the sentence reports show."""

    part: str
    other: str | None = None

    def __str__(self) -> str:
        if self.other is None:
            return f"{self.part} beyond its limits"
        return f"{self.part} touches {self.other}"


@dataclass
class _Obstacle:
    """One named obstacle: pybullet bodies, and one AABB per (body, link) part."""

    name: str
    bodies: list[int]
    parts: list[tuple[int, int]]  # (body, link) pairs, link -1 for a base
    aabbs: np.ndarray  # (len(parts), 2, 3)
    allowed: set[str] = field(default_factory=set)  # robot links that may touch it


class CollisionWorld:
    """The robot and its perceived obstacles in a private pybullet client.

    Configurations ``q`` are the controlled joints in ``CONTROLLED`` order (base x, y, yaw,
    arm lift, arm flex, arm roll, wrist flex, wrist roll, head pan, head tilt); the torso
    follows at 0.5 x arm lift. Call :meth:`close` (or use ``with``) to free the client.
    """

    def __init__(
        self,
        padding: float = 0.0,
        link_padding: Mapping[str, float] | None = None,
        self_padding: float = 0.0,
        urdf: str | None = None,
    ) -> None:
        self.client = p.connect(p.DIRECT)
        self.work = WorkMeter()  # every check and IK iteration, charged to the robot's time
        path = str(urdf or URDF)
        self.robot = p.loadURDF(
            path, useFixedBase=True, flags=LOAD_FLAGS, physicsClientId=self.client
        )
        self.link_index: dict[str, int] = {}
        self.link_name: dict[int, str] = {-1: "base_footprint_root"}
        joint_index: dict[str, int] = {}
        parent: dict[int, int] = {}
        fixed: dict[int, bool] = {}
        for i in range(p.getNumJoints(self.robot, physicsClientId=self.client)):
            info = p.getJointInfo(self.robot, i, physicsClientId=self.client)
            joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
            self.link_name[i] = info[12].decode()
            parent[i], fixed[i] = info[16], info[2] == p.JOINT_FIXED
        self.joint_index = joint_index
        self.limits: Limits = read_limits(self.robot, self.client)
        self._q_idx = [joint_index[j] for j in (*CONTROLLED, TORSO)]
        self._lift = CONTROLLED.index(MIMIC_OF)
        self.cup_link = self.link_index[CUP_LINK]
        # links with collision geometry, and the rigid group (links joined by fixed joints)
        self._links = [
            i
            for i in range(len(parent))
            if p.getCollisionShapeData(self.robot, i, physicsClientId=self.client)
        ]
        group = {i: self._rigid_root(i, parent, fixed) for i in range(-1, len(parent))}
        self._group = group
        self._hand_group = group[self.cup_link]
        self.padding = 0.0
        self._link_pad = np.zeros(len(self._links))
        self.self_padding = float(self_padding)
        self.set_padding(padding, link_padding)
        self._obstacles: dict[str, _Obstacle] = {}
        self._parts: list[tuple[str, int, int]] = []
        self._part_lo = self._part_hi = np.zeros((0, 3))
        self._part_allowed = np.zeros((len(self._links), 0), dtype=bool)
        self._held: int | None = None
        self._held_pose: tuple[tuple[float, ...], tuple[float, ...]] = ((0, 0, 0), _IDENTITY)
        self._held_rows = np.array(
            [r for r, i in enumerate(self._links) if group[i] != self._hand_group], dtype=int
        )
        self._self_pairs = self._find_self_pairs(parent)
        self._pair_rows = np.array(
            [(self._links.index(a), self._links.index(b)) for a, b in self._self_pairs], dtype=int
        ).reshape(-1, 2)
        self._q = np.zeros(len(CONTROLLED))
        self.set_configuration(self._q)

    # -- set-up ------------------------------------------------------------------------------
    def _rigid_root(self, i: int, parent: dict[int, int], fixed: dict[int, bool]) -> int:
        while i >= 0 and fixed[i]:
            i = parent[i]
        return i

    def _find_self_pairs(self, parent: dict[int, int]) -> list[tuple[int, int]]:
        """Link pairs worth checking: not in one rigid group, not parent and child groups, not
        touching at the zero configuration (the torso stem slides inside the column), and not
        a pair the robot's description says cannot meet (``NEVER_TOUCHING``)."""
        g = self._group
        names = {v: k for k, v in self.link_index.items()}
        adjacent = {(g[i], g[parent[i]]) for i in parent if g[i] != g[parent[i]]}
        adjacent |= {(b, a) for a, b in adjacent}
        self._reset(np.zeros(len(CONTROLLED)))
        pairs = []
        for k, a in enumerate(self._links):
            for b in self._links[k + 1 :]:
                if g[a] == g[b] or (g[a], g[b]) in adjacent:
                    continue
                if frozenset((names.get(a), names.get(b))) in NEVER_TOUCHING:
                    continue
                if self._closest(self.robot, a, self.robot, b, 0.0):
                    continue
                pairs.append((a, b))
        return pairs

    def set_padding(self, padding: float, link_padding: Mapping[str, float] | None = None) -> None:
        """Grow the robot's geometry by ``padding`` (m) against obstacles, or per link."""
        self.padding = float(padding)
        pads = np.full(len(self._links), self.padding)
        for name, value in (link_padding or {}).items():
            pads[self._links.index(self.link_index[name])] = float(value)
        self._link_pad = pads

    @contextmanager
    def padding_as(
        self, padding: float, link_padding: Mapping[str, float] | None = None
    ) -> Iterator[CollisionWorld]:
        """Use another padding for a while (the last millimetres of a descent onto a card),
        then restore the current one."""
        saved = self.padding, self._link_pad.copy()
        self.set_padding(padding, link_padding)
        try:
            yield self
        finally:
            self.padding, self._link_pad = saved

    # -- obstacles ---------------------------------------------------------------------------
    def add_box(
        self,
        name: str,
        centre: Sequence[float],
        half_extents: Sequence[float],
        quat: Sequence[float] = _IDENTITY,
        allowed_links: Iterable[str] = (),
    ) -> None:
        """A static box obstacle (table box, storage box, a wall). ``allowed_links`` may touch
        it (the base always stands on the floor)."""
        shape = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[float(h) for h in half_extents], physicsClientId=self.client
        )
        body = p.createMultiBody(
            0,
            shape,
            -1,
            [float(c) for c in centre],
            [float(x) for x in quat],
            physicsClientId=self.client,
        )
        self._add(name, [body], allowed_links)

    def add_floor(self, z: float = 0.0, half_size: float = 20.0) -> None:
        """The floor as a box whose top is at ``z``; the base may touch it."""
        self.add_box(
            "floor", (0.0, 0.0, z - 0.05), (half_size, half_size, 0.05), allowed_links=["base_link"]
        )

    def add_voxels(
        self, name: str, centres: np.ndarray, size: float, allowed_links: Iterable[str] = ()
    ) -> None:
        """Occupied voxels (``VoxelMap.centres()``) of edge ``size`` as few bodies.

        Runs of neighbouring voxels along x merge into one box; boxes are grouped by blocks of
        4 x 4 x 4 voxels into compound shapes of at most 16 boxes (pybullet's limit), each a
        link of a multibody of at most 128 parts: a thousand voxels make one body, and the
        broad phase sees compact parts.
        """
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        if len(centres) == 0:
            self._add(name, [], allowed_links)
            return
        origin = centres.min(axis=0)
        ijk = np.unique(np.round((centres - origin) / size).astype(np.int64), axis=0)
        block = ijk // 4
        order = np.lexsort((ijk[:, 0], ijk[:, 1], ijk[:, 2], block[:, 0], block[:, 1], block[:, 2]))
        ijk, block = ijk[order], block[order]
        runs: list[tuple[tuple[int, ...], np.ndarray, np.ndarray]] = []  # block, first, last
        for k in range(len(ijk)):
            b = tuple(block[k])
            if (
                runs
                and runs[-1][0] == b
                and np.array_equal(runs[-1][2][1:], ijk[k, 1:])
                and runs[-1][2][0] + 1 == ijk[k, 0]
            ):
                runs[-1] = (b, runs[-1][1], ijk[k])
            else:
                runs.append((b, ijk[k], ijk[k]))
        # compounds of up to 16 runs, never mixing blocks
        compounds: list[list[tuple[np.ndarray, np.ndarray]]] = []
        for k, (b, first, last) in enumerate(runs):
            if not compounds or len(compounds[-1]) == _MAX_COMPOUND or runs[k - 1][0] != b:
                compounds.append([])
            lo = origin + (first - 0.5) * size
            hi = origin + (last + 0.5) * size
            compounds[-1].append(((lo + hi) / 2, (hi - lo) / 2))
        shapes = [
            p.createCollisionShapeArray(
                [p.GEOM_BOX] * len(c),
                halfExtents=[h.tolist() for _, h in c],
                collisionFramePositions=[m.tolist() for m, _ in c],
                physicsClientId=self.client,
            )
            for c in compounds
        ]
        bodies = []
        for k in range(0, len(shapes), _MAX_LINKS + 1):
            group = shapes[k : k + _MAX_LINKS + 1]
            n = len(group) - 1
            bodies.append(
                p.createMultiBody(
                    0,
                    group[0],
                    -1,
                    [0.0, 0.0, 0.0],
                    linkMasses=[0.0] * n,
                    linkCollisionShapeIndices=group[1:],
                    linkVisualShapeIndices=[-1] * n,
                    linkPositions=[[0.0, 0.0, 0.0]] * n,
                    linkOrientations=[_IDENTITY] * n,
                    linkInertialFramePositions=[[0.0, 0.0, 0.0]] * n,
                    linkInertialFrameOrientations=[_IDENTITY] * n,
                    linkParentIndices=[0] * n,
                    linkJointTypes=[p.JOINT_FIXED] * n,
                    linkJointAxis=[[0.0, 0.0, 1.0]] * n,
                    physicsClientId=self.client,
                )
            )
        self._add(name, bodies, allowed_links)

    def add_table(self, name: str, table, margin: float = 0.0, floor_z: float = 0.0) -> None:
        """A perceived table top (``perception.table_plane.TablePlane``, or anything with its
        ``collision_box(floor_z, margin)``) as a box down to the floor."""
        centre, half, quat = table.collision_box(floor_z=floor_z, margin=margin)
        self.add_box(name, centre, half, quat)

    def add_voxel_map(self, name: str, voxels, allowed_links: Iterable[str] = ()) -> None:
        """A ``perception.obstacles.VoxelMap`` (its ``centres()`` and ``voxel`` edge)."""
        self.add_voxels(name, voxels.centres(), voxels.voxel, allowed_links)

    def _add(self, name: str, bodies: list[int], allowed_links: Iterable[str]) -> None:
        if name in self._obstacles or name == HELD:
            raise ValueError(f"obstacle {name!r} exists already")
        for link in allowed_links:
            if link not in self.link_index:
                raise ValueError(f"unknown robot link {link!r}")
        parts, aabbs = [], []
        for body in bodies:
            for link in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                parts.append((body, link))
                aabbs.append(p.getAABB(body, link, physicsClientId=self.client))
        self._obstacles[name] = _Obstacle(
            name, bodies, parts, np.array(aabbs, dtype=float).reshape(-1, 2, 3), set(allowed_links)
        )
        self._rebuild()

    def allow(self, obstacle: str, link: str) -> None:
        """Let a robot link touch an obstacle (an allowed-collision entry)."""
        self._obstacles[obstacle].allowed.add(link)
        self._rebuild()

    @contextmanager
    def touching(self, obstacles: str | Collection[str], links: Iterable[str]) -> Iterator[None]:
        """For a while, let ``links`` touch ``obstacles`` (one name or several: a descent onto a
        table: the cup and the hand may, the arm may not); names that are not obstacles are
        passed over. Cheap: it flips entries of the allowed-collision matrix and puts them
        back."""
        names = [obstacles] if isinstance(obstacles, str) else list(obstacles)
        names = [n for n in names if n in self._obstacles]
        if not names:
            yield
            return
        rows = [self._links.index(self.link_index[k]) for k in links
                if self.link_index[k] in self._links]  # fmt: skip
        cols = np.flatnonzero(np.isin(self._part_names, names))
        allowed = self._part_allowed
        saved = allowed[np.ix_(rows, cols)].copy()
        allowed[np.ix_(rows, cols)] = True
        try:
            yield
        finally:
            allowed[np.ix_(rows, cols)] = saved  # a rebuild meanwhile made a fresh matrix

    def remove(self, name: str) -> None:
        """Remove a named obstacle; unknown names raise KeyError."""
        obstacle = self._obstacles.pop(name)
        for body in obstacle.bodies:
            p.removeBody(body, physicsClientId=self.client)
        self._rebuild()

    def obstacles(self) -> list[str]:
        return list(self._obstacles)

    def obstacle_of(self, body: int) -> str | None:
        """The name of the obstacle a pybullet body belongs to (None: the robot, or none)."""
        return next((o.name for o in self._obstacles.values() if body in o.bodies), None)

    def _rebuild(self) -> None:
        """Flatten the obstacles' parts for the numpy broad phase."""
        self._parts = [(o.name, b, k) for o in self._obstacles.values() for b, k in o.parts]
        aabbs = [o.aabbs for o in self._obstacles.values() if len(o.aabbs)]
        part_aabb = np.concatenate(aabbs) if aabbs else np.zeros((0, 2, 3))
        self._part_lo, self._part_hi = part_aabb[:, 0].copy(), part_aabb[:, 1].copy()
        allowed = np.zeros((len(self._links), len(self._parts)), dtype=bool)
        for m, (name, _, _) in enumerate(self._parts):
            for link in self._obstacles[name].allowed:
                if self.link_index[link] in self._links:
                    allowed[self._links.index(self.link_index[link]), m] = True
        self._part_allowed = allowed
        self._part_names = np.array([name for name, _, _ in self._parts], dtype=object)
        self._ignore_cache: dict[frozenset[str], np.ndarray] = {}

    # -- the held object ---------------------------------------------------------------------
    def attach_box(
        self,
        half_extents: Sequence[float],
        pose_in_cup: tuple[Sequence[float], Sequence[float]] = ((0, 0, 0), _IDENTITY),
    ) -> None:
        """Hold a box (the picked card or gelatin box) at ``pose_in_cup`` = (position, quat)
        in the ``suction_cup_link`` frame; it moves with the cup and is checked against the
        obstacles and the robot's links outside the hand."""
        self.detach()
        shape = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[float(h) for h in half_extents], physicsClientId=self.client
        )
        self._held = p.createMultiBody(0, shape, -1, [0, 0, 0], physicsClientId=self.client)
        pos, quat = pose_in_cup
        self._held_pose = (tuple(float(x) for x in pos), tuple(float(x) for x in quat))
        self.set_configuration(self._q)

    def detach(self) -> None:
        """Let go of the held object."""
        if self._held is not None:
            p.removeBody(self._held, physicsClientId=self.client)
            self._held = None

    @property
    def holding(self) -> bool:
        return self._held is not None

    # -- configurations ----------------------------------------------------------------------
    def _reset(self, q: np.ndarray) -> None:
        values = [[v] for v in np.asarray(q, dtype=float).tolist()]
        values.append([MIMIC_RATIO * values[self._lift][0]])
        p.resetJointStatesMultiDof(self.robot, self._q_idx, values, physicsClientId=self.client)

    def set_configuration(self, q: Sequence[float] | np.ndarray) -> None:
        """Put the robot at ``q`` (CONTROLLED order) and the held object on its cup."""
        q = np.asarray(q, dtype=float)
        if q.shape != (len(CONTROLLED),):
            raise ValueError(f"q must have {len(CONTROLLED)} values, got shape {q.shape}")
        self._q = q.copy()
        self._reset(q)
        if self._held is not None:
            state = p.getLinkState(self.robot, self.cup_link, physicsClientId=self.client)
            pos, quat = p.multiplyTransforms(state[4], state[5], *self._held_pose)
            p.resetBasePositionAndOrientation(self._held, pos, quat, physicsClientId=self.client)

    @property
    def configuration(self) -> np.ndarray:
        return self._q.copy()

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """Map-frame position and quaternion of a robot link at the current configuration."""
        state = p.getLinkState(self.robot, self.link_index[link], physicsClientId=self.client)
        return np.array(state[4]), np.array(state[5])

    def link_boxes(self, q: Sequence[float] | np.ndarray, grow: float = 0.0) -> np.ndarray:
        """(L, 2, 3) axis-aligned boxes (min, max) of the robot's collision links and the held
        object at ``q``, grown by ``grow``: a conservative swept volume for path monitoring."""
        self.set_configuration(q)
        boxes = [p.getAABB(self.robot, i, physicsClientId=self.client) for i in self._links]
        if self._held is not None:
            boxes.append(p.getAABB(self._held, -1, physicsClientId=self.client))
        out = np.array(boxes, dtype=float)
        out[:, 0] -= grow
        out[:, 1] += grow
        return out

    # -- queries -----------------------------------------------------------------------------
    def _closest(self, a: int, la: int, b: int, lb: int, distance: float) -> list:
        """Points of a pair closer than ``distance`` (strictly; touching at 0 is free)."""
        pts = p.getClosestPoints(
            a, b, distance, linkIndexA=la, linkIndexB=lb, physicsClientId=self.client
        )
        return [pt for pt in pts if pt[8] < distance]

    def _link_aabbs(self) -> np.ndarray:
        return np.array(
            [p.getAABB(self.robot, i, physicsClientId=self.client) for i in self._links]
        )

    def _candidates(self, lo: np.ndarray, hi: np.ndarray, skip: np.ndarray) -> np.ndarray:
        """(row, part) index pairs whose grown AABBs overlap, minus the ``skip`` mask. Parts
        outside the AABB around all rows are dropped first (most voxels, usually)."""
        if len(self._parts) == 0:
            return np.zeros((0, 2), dtype=int)
        plo, phi = self._part_lo, self._part_hi
        if len(plo) <= _FEW_PARTS:  # the prefilter costs more than it saves
            hit = ((lo[:, None, :] <= phi[None]) & (hi[:, None, :] >= plo[None])).all(axis=2)
            return np.argwhere(hit & ~skip)
        near = np.flatnonzero(((plo <= hi.max(axis=0)) & (phi >= lo.min(axis=0))).all(axis=1))
        if len(near) == 0:
            return np.zeros((0, 2), dtype=int)
        hit = ((lo[:, None, :] <= phi[None, near]) & (hi[:, None, :] >= plo[None, near])).all(
            axis=2
        ) & ~skip[:, near]
        rows, cols = np.nonzero(hit)
        return np.column_stack([rows, near[cols]])

    def _ignored(self, ignore: Collection[str]) -> np.ndarray:
        """Mask of the parts of the ``ignore``d obstacles (cached: planners repeat it)."""
        key = frozenset(ignore)
        mask = self._ignore_cache.get(key)
        if mask is None:
            mask = np.isin(self._part_names, list(key)) if key else np.zeros(len(self._parts), bool)
            self._ignore_cache[key] = mask
        return mask

    def _check(
        self, q: np.ndarray, ignore: Collection[str], first: bool, check_limits: bool = True
    ) -> list[Contact]:
        """Every (or, with ``first``, the first found) collision at ``q``."""
        self.work.checks += 1
        q = np.asarray(q, dtype=float)
        found: list[Contact] = []
        bad = self.limits.violations(q) if check_limits else []
        if bad:
            found += [Contact(j) for j in bad]
            if first:
                return found
        self.set_configuration(q)
        aabb = self._link_aabbs()
        names = self.link_name
        # self pairs (AABBs grown by the self padding)
        sp = self.self_padding
        lo, hi = aabb[:, 0], aabb[:, 1]
        ra, rb = self._pair_rows[:, 0], self._pair_rows[:, 1]
        near = ((lo[ra] - sp <= hi[rb]) & (lo[rb] - sp <= hi[ra])).all(axis=1)
        for k in np.flatnonzero(near).tolist():
            a, b = self._self_pairs[k]
            if self._closest(self.robot, a, self.robot, b, sp):
                found.append(Contact(names[a], names[b]))
                if first:
                    return found
        # robot links against obstacles
        skip = self._part_allowed | self._ignored(ignore)[None, :] if ignore else self._part_allowed
        pad = self._link_pad[:, None]
        for row, m in self._candidates(lo - pad, hi + pad, skip).tolist():
            name, body, link = self._parts[m]
            if self._closest(self.robot, self._links[row], body, link, self._link_pad[row]):
                found.append(Contact(names[self._links[row]], name))
                if first:
                    return found
        # the held object against obstacles and the robot outside the hand
        if self._held is not None:
            held_aabb = np.array(p.getAABB(self._held, -1, physicsClientId=self.client))
            pad = self.padding
            skip = self._ignored(ignore)[None, :]  # the held object may touch all but these
            for _, m in self._candidates(held_aabb[None, 0] - pad, held_aabb[None, 1] + pad, skip):
                name, body, link = self._parts[m]
                if self._closest(self._held, -1, body, link, pad):
                    found.append(Contact(HELD, name))
                    if first:
                        return found
            rows = self._held_rows
            near = np.all(aabb[rows, 0] - sp <= held_aabb[1], axis=1) & np.all(
                held_aabb[0] - sp <= aabb[rows, 1], axis=1
            )
            for k in np.flatnonzero(near):
                link = self._links[rows[k]]
                if self._closest(self._held, -1, self.robot, link, sp):
                    found.append(Contact(HELD, names[link]))
                    if first:
                        return found
        return found

    def in_collision(
        self,
        q: Sequence[float] | np.ndarray,
        ignore: Collection[str] = (),
        check_limits: bool = True,
    ) -> bool:
        """Whether ``q`` is outside the joint limits, in self-collision, or closer than the
        padding to an obstacle (``ignore`` names obstacles to leave out, e.g. the table the
        cup is about to touch). ``check_limits=False`` is for a planner that samples within
        the limits already. Leaves the robot at ``q``."""
        return bool(self._check(np.asarray(q, dtype=float), ignore, True, check_limits))

    def collisions(
        self, q: Sequence[float] | np.ndarray, ignore: Collection[str] = ()
    ) -> list[str]:
        """Every collision at ``q``, e.g. ``"hand_l_finger_link touches table"``: reasons."""
        return [str(c) for c in self.contacts(q, ignore)]

    def contacts(
        self, q: Sequence[float] | np.ndarray, ignore: Collection[str] = ()
    ) -> list[Contact]:
        """Every collision at ``q`` as data, for code that asks what touches."""
        return list(dict.fromkeys(self._check(np.asarray(q, dtype=float), ignore, first=False)))

    def clearance(
        self,
        q: Sequence[float] | np.ndarray,
        max_distance: float = 0.5,
        ignore: Collection[str] = (),
    ) -> float:
        """Smallest distance (m) from the robot's unpadded geometry or the held object to an
        obstacle, ``max_distance`` when nothing is nearer; negative when penetrating."""
        self.set_configuration(np.asarray(q, dtype=float))
        best = max_distance
        for name, obstacle in self._obstacles.items():
            if name in ignore:
                continue
            for body in obstacle.bodies:
                for pt in p.getClosestPoints(
                    self.robot, body, max_distance, physicsClientId=self.client
                ):
                    if self.link_name[pt[3]] not in obstacle.allowed:
                        best = min(best, pt[8])
                if self._held is not None:
                    for pt in p.getClosestPoints(
                        self._held, body, max_distance, physicsClientId=self.client
                    ):
                        best = min(best, pt[8])
        return float(best)

    # -- lifetime ----------------------------------------------------------------------------
    def close(self) -> None:
        if self.client >= 0:
            p.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> CollisionWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
