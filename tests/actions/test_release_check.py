"""After the lay-down's release, a pressure sensor reading false is checked before the object
counts as gone: a light object on a partial seal stays on the cup below the sensor's
threshold, and only a moment of pumping tells an open cup from one that still carries it."""

from __future__ import annotations

import math
from types import SimpleNamespace

from actions.lay_down import LayDownResult, LayDownWorker
from actions.outcomes import LayDownOutcome
from top_app.robot.types import SuctionReading


class Cup:
    """The pressure sensor of a cup whose pump seals it only if ``carries`` something."""

    def __init__(self, carries: bool, reads: bool = False) -> None:
        self.carries, self.reads, self.pump, self.waited = carries, reads, False, 0.0

    def suction(self) -> SuctionReading:
        sucked = self.reads or (self.pump and self.carries)
        return SuctionReading(self.pump, sucked, float(sucked), 0.0)

    def set_suction(self, on: bool) -> None:
        self.pump = on

    def wait(self, seconds: float, **_) -> None:
        self.waited += seconds


def on_cup(cup: Cup, result: LayDownResult) -> bool:
    return LayDownWorker._on_cup(SimpleNamespace(robot=cup), result)  # type: ignore[arg-type]


def test_a_true_reading_needs_no_check() -> None:
    cup, result = Cup(carries=True, reads=True), LayDownResult(LayDownOutcome.NO_PLAN)
    assert on_cup(cup, result) and cup.waited == 0.0 and result.steps == []


def test_a_false_reading_with_the_object_still_there_is_found_out() -> None:
    cup, result = Cup(carries=True), LayDownResult(LayDownOutcome.NO_PLAN)
    assert on_cup(cup, result) and result.steps == ["still_on_cup"]
    assert not cup.pump  # the pump is off again: the release goes on


def test_an_open_cup_is_checked_once() -> None:
    cup, result = Cup(carries=False), LayDownResult(LayDownOutcome.NO_PLAN)
    assert not on_cup(cup, result) and result.steps == ["cup_open"]
    waited = cup.waited
    assert not on_cup(cup, result) and cup.waited == waited  # no second pulse


class DrawnCup(Cup):
    """A cup whose vacuum the pump draws up with the simulator's 0.12 s time constant when it
    carries something; the switch closes over 0.1, and ``wait`` heeds its monitor."""

    def __init__(self, vacuum: float) -> None:
        super().__init__(carries=True)
        self.vacuum = vacuum

    def suction(self) -> SuctionReading:
        return SuctionReading(self.pump, self.vacuum > 0.1, self.vacuum, 0.0)

    def wait(self, seconds: float, monitor=None, **_) -> None:
        dt = 1.0 / 240.0  # the simulator's control tick
        for _ in range(round(seconds / dt)):
            if self.pump:
                self.vacuum += (1.0 - self.vacuum) * (1.0 - math.exp(-dt / 0.12))
            self.waited += dt
            if monitor is not None and monitor(self) is not None:
                return


def test_the_check_leaves_the_residual_vacuum_weak() -> None:
    """The pump stops as the switch closes: a coin held on the residual vacuum under the
    threshold is found out, and the seal that the scrapes must break stays as weak as it was
    (pumped for the whole check, it was back at full vacuum: wild seed 179 try 18)."""
    cup, result = DrawnCup(vacuum=0.09), LayDownResult(LayDownOutcome.NO_PLAN)
    assert on_cup(cup, result) and result.steps == ["still_on_cup"]
    assert not cup.pump and cup.vacuum < 0.2
