"""After the placement's release the cup rises, and the pressure sensor and the wrist say
whether the object stayed on the table; a weighing the release contradicts is not taken for
an object still on the cup."""

from __future__ import annotations

import pytest

from actions.place import after_the_rise


@pytest.mark.parametrize(
    "mass_kg, came_off, sucked, verdict",
    [
        (0.1, True, False, "placed"),  # a cracker box's 1 N came off the wrist
        (0.1, False, True, "still_attached"),  # the seal still holds it
        (0.012, False, False, "unfelt"),  # a packet: too light to weigh coming off
        (0.012, False, True, "still_attached"),
        # weighed 175 g, yet nothing came off with the sensor false: the residual vacuum
        # cannot hold what the wrist can weigh, so the weighing was wrong
        (0.175, False, False, "weighed_wrong"),
    ],
)
def test_what_the_sensors_say_after_the_rise(mass_kg, came_off, sucked, verdict):
    assert after_the_rise(mass_kg, came_off, sucked) == verdict
