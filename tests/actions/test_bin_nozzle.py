"""The bin look with seed 001's small nozzle: which detections it takes, which objects the
hand camera centres the tool over."""

from __future__ import annotations

import numpy as np

from actions.bin_close_look import close_looked
from actions.bin_look import BinLookWorker, min_blob_m2, sealable_footprints
from top_app.perception.detector.infer import Detection
from top_app.robot.tools import NOZZLE, SUCTION
from top_app.settings import DEFAULTS


class _Detector:
    """Answers every frame with the same detections, over the threshold asked for."""

    def __init__(self, detections: list[Detection]) -> None:
        self.detections = detections
        self.asked: list[float] = []

    def detect(self, rgb, threshold: float = 0.5) -> list[Detection]:
        self.asked.append(threshold)
        return [d for d in self.detections if d.score >= threshold]


def _worker(detector: _Detector) -> BinLookWorker:
    from types import SimpleNamespace

    worker = BinLookWorker.__new__(BinLookWorker)  # no robot needed to filter detections
    worker.mover, worker.detector = SimpleNamespace(settings=DEFAULTS), detector
    return worker


def _frame():
    from types import SimpleNamespace

    return SimpleNamespace(rgb=np.zeros((4, 4, 3), np.uint8))


def test_pins_are_taken_down_to_the_verified_threshold_with_the_nozzle_only():
    """A pushpin scored 0.35 is taken where the nozzle can seal pins (the hand camera then
    verifies it, as a coin's on a table); a packet scored 0.35 never is; with the cup the
    look asks the detector as before."""
    pin = Detection("pushpin", 0.35, (0, 0, 4, 4), None)
    packet = Detection("sauce_egg", 0.35, (0, 0, 4, 4), None)
    sure = Detection("sauce_egg", 0.9, (0, 0, 4, 4), None)
    detector = _Detector([sure, pin, packet])
    with_nozzle = [k for k in sealable_footprints(NOZZLE) if close_looked(k)]
    assert with_nozzle == ["pushpin"]
    assert _worker(detector)._detect(_frame(), with_nozzle) == [sure, pin]
    assert detector.asked[-1] == DEFAULTS.verified_detection_threshold
    with_cup = [k for k in sealable_footprints(SUCTION) if close_looked(k)]
    assert with_cup == []
    assert _worker(detector)._detect(_frame(), with_cup) == [sure]
    assert detector.asked[-1] == DEFAULTS.detection_threshold


def test_the_cup_keeps_its_blobs_and_objects_and_the_nozzle_sees_pins():
    """What the cup's look keeps is as before the nozzle came (4 cm2 blobs; no object from a
    detection alone that its lip is wider than); the nozzle's keeps a pin's head."""
    assert min_blob_m2(SUCTION) == 4e-4
    assert "pushpin" not in sealable_footprints(SUCTION) and "coin" in sealable_footprints(SUCTION)
    assert min_blob_m2(NOZZLE) < np.pi * 0.005**2 * 0.9
    assert not close_looked("coin") and close_looked("pushpin")
