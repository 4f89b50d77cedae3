"""What hangs on the hand, from the wrist's force sensor: the cup's and the magnet's weighing.

The sensor turns with the hand, so the empty hand's force taken in one pose and subtracted as a
vector in another reads the tilt as weight: a tare taken face down over the bin, used over the
work table with the wrist a degree differently tilted, read the hand's own 0.57 kg as 10 g more
(two M5 bolts). The size of the force at rest is the whole weight below the wrist in any pose,
so what hangs is the difference of the sizes.
"""

from __future__ import annotations

import numpy as np

from top_app.robot.interface import Robot

GRAVITY_M_S2 = 9.81
WEIGH_S = 0.4  # the arm rests this long before the wrist's force is read for a weight


def weigh(robot: Robot, empty: np.ndarray, settle_s: float = WEIGH_S) -> float:
    """What hangs on the hand (kg), ``empty`` the empty hand's force (any pose), after the arm
    has rested ``settle_s``; a few grams below zero where nothing hangs (the sensor's rest)."""
    robot.wait(settle_s)
    force = float(np.linalg.norm(robot.wrist_wrench().force))
    return (force - float(np.linalg.norm(empty))) / GRAVITY_M_S2
