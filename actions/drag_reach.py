"""Whether the lay-down's drag can take the held object's edge past a wall's inner face.

The drag peels the object off against the box's inner wall, but the hand stops short of the
wall (its padded model meets it first) and the base cannot always follow the arm: from some
hand yaws the palm leads the drag and meets the near wall while the object's edge is still
3 cm short, from others the base meets the box (wild seed 151 try 19: 5 mm and 29 mm short,
and the card stayed on the cup). The lay-down asks this of each way to stand above the box
and takes one from which the drag reaches, as a person turns the hand to drag with the free
end of the object.
"""

from __future__ import annotations

import math

import numpy as np

from top_app.planning.cartesian import descend, move_cup
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import cup_pose
from top_app.planning.scene import HeldObject

#: the object's modelled edge this far beyond the inner face: where the cup sealed on it is
#: known only to the estimate's error (a card planned 13 mm past stopped short: wild seed 239
#: try 10; at 10 mm, 229 try 5 as well)
PAST_M = 0.02


def leading_extent(held: HeldObject, cup_rotation: np.ndarray, direction: np.ndarray) -> float:
    """How far ahead of the cup's axis the held object reaches along map ``direction``: its
    box (width along the cup's x, length along its y, turned by ``turn``, off the axis by
    ``offset``) projected on it."""
    d = (cup_rotation.T @ np.asarray(direction, float))[:2]
    c, s = math.cos(held.turn), math.sin(held.turn)
    across, along = np.array([c, s]), np.array([-s, c])
    return float(
        np.asarray(held.offset) @ d
        + held.width / 2 * abs(across @ d)
        + held.length / 2 * abs(along @ d)
    )


def drag_reaches(
    world: CollisionWorld,
    q_above: np.ndarray,
    held: HeldObject,
    lower_m: float,
    centre: np.ndarray,
    along: np.ndarray,
    half_inner: float,
) -> bool:
    """Whether, lowered ``lower_m`` from ``q_above``, a drag along ``along`` or against it
    (``half_inner`` from the box's centre, checked as the worker checks it) takes the held
    object's edge ``PAST_M`` beyond that wall's inner face. ``world`` must not hold the
    object: in the drag it may touch the walls."""
    low = descend(world, q_above, lower_m)
    if not low.ok:
        return False
    q = low.configurations[-1]
    centre = np.asarray(centre, float)
    for d in (np.asarray(along, float), -np.asarray(along, float)):
        path = move_cup(world, q, d, half_inner)
        cup = cup_pose(world, path.configurations[-1])
        ahead = (cup.position - centre) @ d
        ahead += leading_extent(held, cup.rotation.as_matrix(), d)
        if ahead >= half_inner + PAST_M:
            return True
    return False
