"""The transport pose: how the arm carries what the cup holds, chosen against the seal's loads.

Folded to neutral, the cup's face stands upright and a held box's weight peels the seal open
through the box's thickness (a 97 g box: 1.4 N of the 3 N the vacuum holds), and the fold
there turns the face by a quarter turn on the way. In the transport pose
(:data:`~top_app.robot.description.TRANSPORT_ARM`) the hand points down beside the base's
front, so a centred load only pulls (its weight, 0.95 N) and the fold out of a pick keeps the
face down. A load held off its centre would lever the rim open even so (2 cm off the axis:
2.1 N of peel), so the wrist tilts the cup until the load's centre hangs about under it and
turns it so the tilt is that way: of a grid of wrist flex and roll angles, the one whose still
load takes the smallest share of the seal's limits (:mod:`top_app.robot.seal_loads`, with the
lip's sizing friction), then the most compact, then the nearest to the wrist's roll now. The
load's centre is where the planner holds the object (:class:`HeldObject`): the robot's own
estimate, from its grasp and the object's localisation.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.planning.collision import CollisionWorld
from top_app.planning.planner import MIN_RESOLUTION, N
from top_app.planning.robot_model import weighted_distance
from top_app.planning.scene import HeldObject
from top_app.robot.description import (
    CONTROLLED,
    CUP_LINK,
    NEUTRAL_ARM,
    TRANSPORT_ARM,
    WRIST_FLEX,
    WRIST_ROLL,
)
from top_app.robot.seal_loads import CUP_HOLD_N, GRAVITY, SIZING_FRICTION, static_loads

#: how far the wrist may tilt the cup off straight down, and the grid it is searched on
MAX_TILT_RAD = math.radians(60.0)
TILT_STEP_RAD = math.radians(5.0)
ROLL_STEP_RAD = math.radians(10.0)
#: loads per unit weight this close count as equal (then the compact pose wins)
LOAD_TIE = 0.02
#: a load that takes at most this share of the seal's limits, hanging still in neutral, is
#: carried there (compact, proven round tables and clutter): a card (5 g) or a coin takes
#: 2-3 %; the gelatin box (97 g), levered through its 28 mm, about 47 %, and the fold's swings
#: add to that (it fell off in exp4), so it goes to the transport pose
NEUTRAL_SHARE_MAX = 0.2
#: the most of the cup's rated hold the load may take, hanging still, anywhere along a carry
#: (a planned fold tilted a box held at its top by its end, its weight 4 cm under the cup, by
#: 31 degrees: 1.07 of the hold, and it fell into the bin; the fold's swings come on top)
CARRY_SHARE_MAX = 0.8
_FLEX, _ROLL = CONTROLLED.index(WRIST_FLEX), CONTROLLED.index(WRIST_ROLL)


def with_arm(q: np.ndarray, arm: Mapping[str, float]) -> np.ndarray:
    """``q`` with the arm joints of ``arm`` set (base, head and the rest unchanged)."""
    out = np.asarray(q, dtype=float).copy()
    for name, value in arm.items():
        out[CONTROLLED.index(name)] = value
    return out


def transport_arm(q: np.ndarray) -> np.ndarray:
    """``q`` with the arm at :data:`TRANSPORT_ARM` (base and head unchanged)."""
    return with_arm(q, TRANSPORT_ARM)


def load_share(world: CollisionWorld, q: np.ndarray, held: HeldObject) -> float:
    """The larger share of its limit (pull-off and peel against the holding force, shear
    against the lip's sizing friction times it) that ``held``'s still weight takes at ``q``,
    per newton of holding force per newton of weight: 1.0 is a centred load under a cup facing
    straight down."""
    world.set_configuration(q)
    _, quat = world.link_pose(CUP_LINK)
    rot = Rotation.from_quat(quat)
    centre, _ = held.pose_in_cup()
    loads = static_loads(1.0 / 9.81, rot.apply(np.array(centre, float)), rot.as_matrix()[:, 2])
    return loads.ratio(1.0, SIZING_FRICTION)


def carry_share(world: CollisionWorld, q: np.ndarray, held: HeldObject) -> float:
    """The share of the cup's rated hold ``held``'s still weight takes at ``q``."""
    weight = held.mass_kg * float(np.linalg.norm(GRAVITY))
    return weight * load_share(world, q, held) / CUP_HOLD_N


def keeps_hold(
    world: CollisionWorld, held: HeldObject, ends: Sequence[np.ndarray]
) -> Callable[[np.ndarray], bool]:
    """A planner's test of a carry's configurations: the load within ``CARRY_SHARE_MAX`` of
    the hold, or within what it takes at the carry's ``ends`` where that is more (a load held
    off its centre may start above it; the carry must not make it worse)."""
    limit = max(CARRY_SHARE_MAX, *(carry_share(world, q, held) for q in ends)) + 1e-3
    return lambda q: carry_share(world, q, held) <= limit


def path_keeps(path: Sequence[np.ndarray], keep: Callable[[np.ndarray], bool]) -> bool:
    """Whether every checking step along ``path`` passes ``keep`` (collisions aside)."""
    for a, b in itertools.pairwise(np.asarray(q, dtype=float) for q in path):
        n = max(1, math.ceil(weighted_distance(a[:N], b[:N]) / MIN_RESOLUTION))
        if not all(keep(a + (b - a) * (k / n)) for k in range(n + 1)):
            return False
    return True


def needs_transport(world: CollisionWorld, q: np.ndarray, held: HeldObject | None) -> bool:
    """Whether ``held`` must be carried in the transport pose: its still weight would take
    more than ``NEUTRAL_SHARE_MAX`` of the seal's limits with the arm at neutral (``q``'s base)."""
    if held is None:
        return False
    return carry_share(world, with_arm(q, NEUTRAL_ARM), held) > NEUTRAL_SHARE_MAX


def _reach(world: CollisionWorld, q: np.ndarray, held: HeldObject) -> float:
    """How far from the base's centre (horizontally) the held object's farthest corner is."""
    world.set_configuration(q)
    pos, quat = world.link_pose(CUP_LINK)
    centre, turn = held.pose_in_cup()
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    local = np.array(centre) + Rotation.from_quat(turn).apply(signs * held.half_extents())
    corners = pos + Rotation.from_quat(quat).apply(local)
    return float(np.max(np.linalg.norm(corners[:, :2] - np.asarray(q[:2], float), axis=1)))


def transport_configuration(
    world: CollisionWorld, q: np.ndarray, held: HeldObject | None
) -> np.ndarray:
    """Where to carry ``held`` from ``q``: the base where it is, the head unchanged, the arm
    at the transport pose with the wrist turned for the load (see the module's docstring).
    Empty-handed, the plain transport pose. Only poses free of the robot itself and the floor
    count; what else is in the way is the fold's to plan round."""
    base = transport_arm(q)
    if held is None:
        return base
    limits = world.limits
    lo_r, hi_r = limits.lower[_ROLL], limits.upper[_ROLL]
    tilts = np.arange(-MAX_TILT_RAD, MAX_TILT_RAD + 1e-9, TILT_STEP_RAD)
    rolls = np.arange(lo_r, hi_r + 1e-9, ROLL_STEP_RAD)
    roll_now = float(q[_ROLL])
    ranked = []
    for tilt in tilts:
        flex = base[_FLEX] + tilt
        if not limits.lower[_FLEX] <= flex <= limits.upper[_FLEX]:
            continue
        for roll in rolls:
            c = base.copy()
            c[_FLEX], c[_ROLL] = flex, roll
            share = load_share(world, c, held)
            key = (round(share / LOAD_TIE), round(_reach(world, c, held), 3),
                   abs(roll - roll_now), abs(tilt))  # fmt: skip
            ranked.append((key, c))
    ranked.sort(key=lambda kc: kc[0])
    others = [o for o in world.obstacles() if o != "floor"]
    for _, c in ranked:
        if not world.collisions(c, ignore=others):
            return c
    return base
