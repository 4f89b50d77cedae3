"""The wrist's weighing does not read a turn of the hand as weight (the sensor turns with it)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from actions.weighing import GRAVITY_M_S2, weigh

HAND_KG, BOLT_KG = 0.57, 0.0044


class Wrist:
    """A robot whose wrist reads the hand and what hangs on it, turned by ``tilt_deg``."""

    def __init__(self, hanging_kg: float, tilt_deg: float) -> None:
        turn = Rotation.from_euler("x", tilt_deg, degrees=True)
        self.force = turn.apply([0.0, 0.0, (HAND_KG + hanging_kg) * GRAVITY_M_S2])

    def wait(self, seconds: float) -> None:
        pass

    def wrist_wrench(self):
        return SimpleNamespace(force=self.force)


@pytest.mark.parametrize("tilt_deg", [0.0, 1.0, 3.0])
def test_one_bolt_weighs_one_bolt_with_the_wrist_turned(tilt_deg):
    empty = Wrist(0.0, 0.0).force  # the tare, face down over the bin
    assert weigh(Wrist(BOLT_KG, tilt_deg), empty) == pytest.approx(BOLT_KG, abs=1e-9)
    assert weigh(Wrist(0.0, tilt_deg), empty) == pytest.approx(0.0, abs=1e-9)
    # what the difference of the vectors read: the turn of the hand as two bolts and more
    as_vectors = np.linalg.norm(Wrist(0.0, 1.0).force - empty) / GRAVITY_M_S2
    assert as_vectors > 2 * BOLT_KG
