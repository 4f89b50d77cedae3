"""After the lay-down's release, a pressure sensor reading false is checked before the object
counts as gone: a light object on a partial seal stays on the cup below the sensor's
threshold, and only a moment of pumping tells an open cup from one that still carries it."""

from __future__ import annotations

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
