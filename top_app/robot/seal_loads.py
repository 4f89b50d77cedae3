"""The suction seal's two loads, as a suction gripper is sized: one formula for the simulated
cup's physics and for the robot choosing how to carry what it holds.

A cup holds against its vacuum force H. What it supplies to the held object (a force and a
torque at the object's centre of mass) loads the seal twice: a pull along the cup's axis plus
a peel (the moment about the cup's centre, perpendicular to the axis, levering the rim open
through the rim radius) against H; and a shear along the lip against its friction times H.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: the cup's rim radius (the URDF's ``hand_suction_link`` cylinder)
CUP_RIM_RADIUS_M = 0.009
#: the cup's holding force as the robot rates it (the thesis's figure for the HSR's pad)
CUP_HOLD_N = 3.0
#: the residual vacuum's decay after the pump stops, and the share of the full vacuum at
#: which the pressure switch reads false, as the cup's datasheet gives them: a light object
#: is still held for a while after the sensor reads false (the thesis: a card up to a minute)
CUP_RESIDUAL_S = 14.0
CUP_SENSOR_SHARE = 0.1
#: the lip's friction a gripper is sized with, for a margin (rubber on a dry face holds more)
SIZING_FRICTION = 0.5
GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass(frozen=True)
class SealLoads:
    along: float  # the force along the cup's axis (N); > 0: the cup pushes (no pull-off)
    peel: float  # the moment perpendicular to the axis through the rim radius (N)
    shear: float  # along the lip (N), against its friction times the holding force

    @property
    def pull(self) -> float:
        """Pull-off plus peel (N), against the vacuum's holding force."""
        return max(0.0, -self.along) + self.peel

    def ratio(self, holding_n: float, friction: float = SIZING_FRICTION) -> float:
        """The larger share of its limit either load takes (1: the seal is at its limit)."""
        hold = max(holding_n, 1e-9)
        return max(self.pull / hold, self.shear / (friction * hold))


def seal_loads(
    force: np.ndarray,
    torque: np.ndarray,
    lever: np.ndarray,
    axis: np.ndarray,
    rim_radius_m: float = CUP_RIM_RADIUS_M,
) -> SealLoads:
    """The loads of the cup supplying ``force`` and ``torque`` to the object at ``lever`` (the
    object's centre of mass from the cup's centre), ``axis`` out of the cup; all in one frame.
    A push along the axis (compression) is no pull. In plain float arithmetic: the simulated
    cup asks at every physics step, and numpy's small-array calls took 0.1 ms a step."""
    fx, fy, fz = map(float, force)
    tx, ty, tz = map(float, torque)
    lx, ly, lz = map(float, lever)
    ax, ay, az = map(float, axis)
    mx, my, mz = tx + ly * fz - lz * fy, ty + lz * fx - lx * fz, tz + lx * fy - ly * fx
    m_along = mx * ax + my * ay + mz * az
    along = fx * ax + fy * ay + fz * az  # > 0: the cup pushes the object
    peel = math.sqrt((mx - m_along * ax) ** 2 + (my - m_along * ay) ** 2
                     + (mz - m_along * az) ** 2) / rim_radius_m  # fmt: skip
    shear = math.sqrt((fx - along * ax) ** 2 + (fy - along * ay) ** 2 + (fz - along * az) ** 2)
    return SealLoads(along, peel, shear)


def static_loads(mass_kg: float, lever: np.ndarray, axis: np.ndarray) -> SealLoads:
    """The loads of an object of ``mass_kg`` hanging still on the cup (map frame): the cup
    carries its weight, and no torque beyond the weight's lever."""
    return seal_loads(-mass_kg * GRAVITY, np.zeros(3), lever, axis)


def residual_hold_s(
    mass_kg: float, share_of_weight: float = 0.5, hold_n: float = CUP_HOLD_N
) -> float:
    """How long after the pressure sensor reads false the residual vacuum of a tool rated at
    ``hold_n`` still holds more than ``share_of_weight`` of an object of ``mass_kg`` (0 for
    one heavier than that)."""
    weight = max(mass_kg, 1e-6) * -GRAVITY[2]
    at_trip = CUP_SENSOR_SHARE * hold_n
    return max(0.0, CUP_RESIDUAL_S * float(np.log(at_trip / (share_of_weight * weight))))
