"""How long a light object must stay pressed on the table after the pressure sensor reads
false: the cup's residual vacuum still holds it then (the thesis's card, up to a minute)."""

from __future__ import annotations

import math

import pytest

from top_app.robot.seal_loads import residual_hold_s
from top_app.sim.suction import SuctionParams


def test_heavy_objects_need_no_hold_and_lighter_ones_longer():
    assert residual_hold_s(0.097) == 0.0  # a gelatin box falls off as the sensor trips
    packet, pepper, card = residual_hold_s(0.012), residual_hold_s(0.008), residual_hold_s(0.005)
    assert 0.0 < packet < pepper < card < 45.0


@pytest.mark.parametrize("mass", [0.005, 0.008, 0.012])
def test_after_the_hold_the_simulated_cup_holds_less_than_the_weight(mass):
    """The datasheet's figures against the simulated cup's physics: a full seal's residual
    vacuum, from the sensor's trip on, is below the object's weight when the hold ends."""
    sim = SuctionParams()
    hold = residual_hold_s(mass)
    vacuum = sim.sensor_threshold * math.exp(-hold / sim.residual_time_constant_s)
    assert sim.max_force_n * vacuum < mass * 9.81


def test_the_nozzle_lets_a_pushpin_go_sooner_than_the_cup_would_and_after_its_hold_it_has():
    """The small nozzle's residual vacuum pulls over a smaller area: a 0.6 g pin is let go
    sooner than the cup would let it go, and the simulated nozzle, from its sensor's trip,
    holds less than the pin's weight when the robot's wait ends."""
    from top_app.robot.tools import NOZZLE

    pin = 0.0006
    nozzle = residual_hold_s(pin, hold_n=NOZZLE.hold_n)
    assert 0.0 < nozzle < residual_hold_s(pin)
    sim = SuctionParams.for_tool(NOZZLE)
    vacuum = sim.sensor_threshold * math.exp(-nozzle / sim.residual_time_constant_s)
    assert sim.max_force_n * vacuum < pin * 9.81
