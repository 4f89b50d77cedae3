"""Seed 001 scores a bin task per object: what was taken out, what lies in its cell."""

from __future__ import annotations

from types import SimpleNamespace

from top_app.engine.events import MachineEvent
from top_app.scoring.bins import BinTaskScorer
from top_app.sim.ground_truth import Location, Where


class Truth:
    """The ground truth of a pile of two packets, one of them on the cup or not."""

    def __init__(self) -> None:
        self.state, self.contacts, self.on_cup = None, {}, None

    def location(self, name: str) -> Location:
        return Location(Where.ON_CUP if name == self.on_cup else Where.IN_BIN)


def _pick(scorer: BinTaskScorer) -> None:
    scorer.hook(MachineEvent("transition", "BIN", 0.0, "PICK_FROM_BIN", "picked", "CHECK"))


def test_an_object_dropped_in_the_fold_and_picked_again_is_picked_once():
    truth = Truth()
    scorer = BinTaskScorer(truth, ["packet_1", "packet_2"], "bench", [(0.5, 0.0)], 0.0, None)
    truth.on_cup = "packet_1"
    _pick(scorer)
    truth.on_cup = None  # it fell back into the bin in the fold
    _pick(scorer)  # a pick that took nothing
    truth.on_cup = "packet_1"
    _pick(scorer)
    score = scorer.finish(SimpleNamespace(placed=[]))
    assert score.picked == 1 and score.objects == 2 and score.left_in_bin == 1  # one on the cup
