"""How a part caught by the magnet comes to lie on its face: a flat part drawn flush onto it
(a nut), or a bolt hanging from it.

A bolt caught by its head swings to hang from the magnet, head flush on the face, shank
down (seed 002's single grasp: the tip of the gripper on the bolt's head, one bolt lifted).

A long steel part held at one end turns along the field, whose lines leave the face square
to it, and gravity swings its other end down: lifted off the table, a bolt caught at its head
hangs head up from the face. Caught at its shank, the field holds it along the shank and it
stays lying across the face (seed 002's failure: a bolt not centred under the gripper, or
tilted, goes next to the hole). Where its head's centre lay across the face when it was
caught, it hangs: off the face's centre by that much.

Modelled in two steps, so the hanging shank never pierces the table it was lying on: caught,
the bolt is held where it lies; once the face has risen ``swing_rise_m`` over where it caught
it (clear of the table by the bolt's length), it is put hanging.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

#: body id -> (the distance from its origin to its head's top along its +z: a bolt's half head
#: height, its head spanning +-that about the origin; its length), None for a part that does
#: not hang so
HangOf = Callable[[int], "tuple[float, float] | None"]
CAUGHT_WITHIN_M = 0.001  # the face's centre this far past the head's underside still catches it


@dataclass(frozen=True)
class Catch:
    """A part caught by its head: where the face caught it, to hang it from once it is up."""

    face_z: float  # the face centre's height (map) when caught
    offset: np.ndarray  # the head centre's offset across the face then (face frame x, y)
    head_top_m: float
    swing_rise_m: float


def caught_by_head(
    face_centre: np.ndarray, face_rot: np.ndarray, pos, quat, head_top_m: float, length_m: float
) -> Catch | None:
    """The catch, where the face's centre is over the part's head (its axial coordinate, in
    the part's frame, above the head's underside); None where it is over the shank."""
    r = Rotation.from_quat(quat)
    local = r.inv().apply(np.asarray(face_centre) - np.asarray(pos))
    if local[2] < -head_top_m - CAUGHT_WITHIN_M:
        return None
    across = face_rot.T @ (np.asarray(pos) - np.asarray(face_centre))
    return Catch(float(face_centre[2]), across[:2].copy(), head_top_m, length_m)


def hanging_pose(
    catch: Catch, face_centre: np.ndarray, face_rot: np.ndarray, quat
) -> tuple[tuple, tuple]:
    """The part hanging from the face: its +z against the face's axis (head up to a face
    looking down), its head's top on the face, its head's centre ``catch.offset`` across it;
    turned the least way from how it was held."""
    axis = face_rot[:, 2]
    r = Rotation.from_quat(quat)
    turn, _ = Rotation.align_vectors([-axis], [r.as_matrix()[:, 2]])
    centre = np.asarray(face_centre) + face_rot[:, :2] @ catch.offset + axis * catch.head_top_m
    return tuple(centre.tolist()), tuple((turn * r).as_quat().tolist())


def flat_pose(
    centre: np.ndarray, rot: np.ndarray, pos, quat, half: float, within_deg: float
) -> tuple[tuple, tuple] | None:
    """Where a flat part lies flush on the face (a nut: the field's torque turns it flush):
    turned the least way that puts one of its flat (+-z) sides on it, its centre that side's
    half thickness ``half`` off the face, where it was across the face; None for one standing
    on its edge (its flat sides more than ``within_deg`` from square to the face)."""
    axis = rot[:, 2]
    r = Rotation.from_quat(quat)
    z = r.as_matrix()[:, 2]
    cos = float(z @ axis)
    if abs(cos) < math.cos(math.radians(within_deg)):
        return None
    target = axis if cos > 0 else -axis  # the side towards the face turned onto it
    turn, _ = Rotation.align_vectors([target], [z])
    at = np.asarray(pos) - axis * float((np.asarray(pos) - centre) @ axis) + axis * half
    return tuple(at.tolist()), tuple((turn * r).as_quat().tolist())
