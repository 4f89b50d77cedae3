"""The find worker with the shipped detector, on the thesis's scenes and the cases its
detector failed: spam in front of the card, a card on the box, the tilted table, look-alikes,
and a scene without the target (not found after the second, lower look)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from desks import DESK, THESIS_POSITIONS, desk_session
from scipy.spatial.transform import Rotation

from actions import run_worker
from actions.find import FindGoal, FindWorker, table_from_frame
from top_app.perception.detector.infer import Detection, Detector
from top_app.perception.localize import ObjectEstimate
from top_app.perception.seen_well import partly_hidden, partly_seen, smeared


@pytest.fixture(scope="module")
def detector():
    return Detector()


@pytest.fixture
def find(tmp_path, detector):
    sessions = []

    def run(objects, label="card", desk=DESK, gaze=(1.0, 0.0, 0.3), **goal):
        s = desk_session(tmp_path / f"m{len(sessions)}.yaml", objects, desk, gaze)
        sessions.append(s)
        result = run_worker(FindWorker(s.robot, detector), FindGoal(label, **goal)).value
        return s, result

    yield run
    for s in sessions:
        s.close()


def top_of(s, name: str, thickness: float) -> np.ndarray:
    pos, quat = s.truth.pose(name)
    return pos + Rotation.from_quat(quat).apply([0, 0, thickness / 2])


@pytest.mark.parametrize(("at", "yaw"), THESIS_POSITIONS)
def test_the_card_is_found_at_the_thesis_positions(find, at, yaw):
    """Experiment 1's five positions: found on the first look, within 5 mm."""
    s, r = find([{"type": "card", "on": "desk", "at": at, "yaw_deg": yaw}])
    assert r.found and r.looks == 1
    assert np.linalg.norm(r.estimate.position - top_of(s, "card", 0.0008)) < 0.005


def test_the_card_is_found_with_spam_in_front_of_it(find):
    """Experiment 3 (thesis: found 2 of 5): spam between the robot and the card."""
    s, r = find(
        [
            {"type": "card", "on": "desk", "at": [0.05, 0.0], "yaw_deg": 90},
            {"type": "spam", "on": "desk", "at": [-0.1, 0.02]},
            {"type": "mustard", "on": "desk", "at": [0.0, -0.2]},
        ]
    )
    assert r.found
    # only the visible part is measured: the spam hides part of the card, so its estimate
    # shifts, though it stays on the card (the cup needs 18 mm of margin across it)
    assert np.linalg.norm(r.estimate.position - top_of(s, "card", 0.0008)) < 0.03


def test_a_card_on_the_box_and_the_box_under_it_are_both_found(find, detector):
    """The thesis's Figure 5.4a: the card lying on the gelatin box."""
    objects = [
        {"type": "box", "on": "desk", "at": [0.0, 0.0]},
        {"type": "card", "on": "box", "at": [0.0, 0.0], "yaw_deg": 90},
    ]
    s, card = find(objects, "card")
    assert card.found
    assert np.linalg.norm(card.estimate.position - top_of(s, "card", 0.0008)) < 0.008
    s2, box = find(objects, "box")
    assert box.found
    assert np.linalg.norm(box.estimate.position[:2] - top_of(s2, "box", 0.028)[:2]) < 0.02


def test_the_card_on_the_tilted_table(find):
    """Experiment 5: the desk tilted by 10 degrees; the normal comes out tilted too."""
    s, r = find([{"type": "card", "on": "desk", "at": [0.0, 0.0]}], desk={**DESK, "tilt_deg": 10})
    assert r.found
    assert np.linalg.norm(r.estimate.position - top_of(s, "card", 0.0008)) < 0.005
    assert math.degrees(math.acos(r.estimate.normal[2])) == pytest.approx(10, abs=2)


TILTED = [  # layouts not the thesis's: a lectern, a desk tilted sideways and turned, a low top
    ({"name": "desk", "x": 0.75, "y": 0.0, "size": [0.5, 0.7, 0.85], "tilt_deg": 8}, [0.05, -0.1]),
    (
        {"name": "desk", "x": 0.7, "y": 0.1, "size": [0.6, 0.9, 0.8], "yaw_deg": 20}
        | {"tilt_deg": 6, "tilt_axis": "x"},
        [0.1, 0.15],
    ),
    ({"name": "desk", "x": 0.8, "y": 0.0, "size": [0.7, 1.2, 0.5], "tilt_deg": -5}, [0.0, 0.3]),
]


@pytest.mark.parametrize(("desk", "at"), TILTED, ids=["lectern", "sideways", "low"])
def test_a_card_on_a_tilted_top_is_located_within_5_mm(find, desk, at):
    """Tilted tops of other heights, axes and turns: the card within 5 mm, its normal the
    top's."""
    gaze = (desk["x"], desk["y"], desk["size"][2])  # as a map's viewpoint would have it
    s, r = find([{"type": "card", "on": "desk", "at": at, "yaw_deg": 30}], desk=desk, gaze=gaze)
    assert r.found
    assert np.linalg.norm(r.estimate.position - top_of(s, "card", 0.0008)) < 0.005
    tilt = math.degrees(math.acos(r.estimate.normal[2]))
    assert tilt == pytest.approx(abs(desk["tilt_deg"]), abs=2)


def test_the_box_among_look_alikes(find):
    """Experiment 4's confusion (a card reported instead of the box): box and card side by
    side, each found as itself."""
    objects = [
        {"type": "box", "on": "desk", "at": [0.0, 0.12]},
        {"type": "card", "on": "desk", "at": [0.0, -0.1]},
        {"type": "spam", "on": "desk", "at": [0.12, 0.3]},
    ]
    s, box = find(objects, "box")
    assert box.found
    assert np.linalg.norm(box.estimate.position - top_of(s, "box", 0.028)) < 0.008
    assert "card" in box.instead


def test_no_target_means_not_found_once_the_whole_top_was_seen(find):
    """Nothing to find: two looks (the second with the head lowered), then one to either
    side, where the desk runs out of the first view; then not found, with what was seen
    instead, and a base pose behind the desk to see what the box hides."""
    s, r = find([{"type": "box", "on": "desk", "at": [0.0, 0.0]}], "card")
    assert not r.found and "box" in r.instead
    assert r.looks == 4
    assert r.seen_fraction > 0.9 and 0.002 < r.unseen_m2 < 0.03  # the box's shadow
    assert r.standpoint is not None and r.standpoint.x > 0.8  # beyond the desk's far edge
    assert abs(abs(r.standpoint.yaw) - math.pi) < 0.3  # facing back at it
    assert np.linalg.norm(r.unseen_at[:2] - top_of(s, "box", 0.0)[:2]) < 0.1


def test_without_coverage_not_found_comes_after_the_two_looks_and_the_sweep(find):
    """A goal that asks for no coverage turns the head by its sweep instead."""
    _, r = find([{"type": "box", "on": "desk", "at": [0.0, 0.0]}], "card", cover=False)
    assert not r.found and r.looks == 2 + len(FindGoal("card").sweep_rad)
    assert r.seen_fraction is None and r.standpoint is None


def test_a_card_out_of_the_first_view_on_a_wide_coffee_table_is_found(find):
    """A coffee table 1.6 m wide and 0.9 m deep: the card near its end is in neither of the
    thesis's looks; the head is aimed where the top runs out of view and finds it."""
    table = {"name": "desk", "x": 0.85, "y": 0.0, "size": [0.9, 1.6, 0.45]}
    card = {"type": "card", "on": "desk", "at": [0.1, 0.66], "yaw_deg": 20}
    s, r = find([card], "card", desk=table)
    assert r.found and r.looks > 2
    assert np.linalg.norm(r.estimate.position - top_of(s, "card", 0.0008)) < 0.01


def test_a_place_found_empty_is_passed_over(find):
    """Two cards: the one nearest the robot is chosen, unless a closer look ruled its place
    out (the pick's hand camera saw nothing there); then the other one is."""
    objects = [
        {"type": "card", "on": "desk", "at": [-0.1, 0.1], "yaw_deg": 90},
        {"type": "card", "on": "desk", "at": [0.1, -0.15], "yaw_deg": 90, "name": "far_card"},
    ]
    s, first = find(objects, "card")
    assert first.found
    near = top_of(s, "card", 0.0008)
    assert np.linalg.norm(first.estimate.position - near) < 0.01
    ruled_out = (tuple(float(v) for v in first.estimate.position),)
    s2, other = find(objects, "card", ruled_out=ruled_out)
    assert other.found
    assert np.linalg.norm(other.estimate.position - top_of(s2, "far_card", 0.0008)) < 0.01
    _, none = find(objects, "card", ruled_out=(*ruled_out, tuple(other.estimate.position)))
    assert not none.found


def test_an_object_cut_by_the_image_border_is_looked_at_again_with_the_head_turned(find):
    """A box at the desk's front left corner lies across the head image's left border: its
    mask is part of it and the estimate came out 29 mm and 30 degrees off. Turned to it, the
    head sees it whole."""
    box = {"type": "box", "on": "desk", "at": [-0.1527, 0.1967], "yaw_deg": 175}
    s, r = find([box], label="box")
    assert r.found and r.recentred
    assert np.linalg.norm(r.estimate.position - top_of(s, "box", 0.028)) < 0.006
    yaw_error = (math.degrees(r.estimate.yaw) - 175.0 + 90.0) % 180.0 - 90.0
    assert abs(yaw_error) < 5.0
    s, r = find([box], label="box", recentre=False)
    assert r.found and not r.recentred
    assert np.linalg.norm(r.estimate.position - top_of(s, "box", 0.028)) > 0.015  # the cut view


class WithAFaintLookAlike:
    """The shipped detector (or none), and in the first image a faint coin (0.35) low on the
    desk where there is none: a look-alike in the wood, as the detector sees some."""

    def __init__(self, detector: Detector | None) -> None:
        self.detector, self.calls = detector, 0

    def detect(self, rgb: np.ndarray, threshold: float = 0.5) -> list[Detection]:
        self.calls += 1
        found = [] if self.detector is None else self.detector.detect(rgb, threshold)
        if self.calls == 1:
            mask = np.zeros(rgb.shape[:2], bool)
            mask[452:462, 150:162] = True
            found = [Detection("coin", 0.35, (150.0, 452.0, 162.0, 462.0), mask), *found]
        return found


@pytest.mark.parametrize("coin", [True, False], ids=["coin_there", "only_the_look_alike"])
def test_a_faint_detection_is_taken_only_when_no_look_shows_a_sure_one(tmp_path, detector, coin):
    """Coins count from a low threshold (the close look verifies them): a faint look-alike
    nearer the image's lower edge than the real coin is passed over for it; alone, it is
    taken once every look is done."""
    objects = [{"type": "coin", "on": "desk", "at": [0.0, 0.05], "surface": "smooth"}]
    s = desk_session(tmp_path / "m.yaml", objects if coin else [])
    try:
        faint = WithAFaintLookAlike(detector if coin else None)
        worker = FindWorker(s.robot, faint, table_finder=table_from_frame)
        r = run_worker(worker, FindGoal("coin", threshold=0.3, sure=0.5)).value
        assert r.found
        if coin:
            assert r.detection.score >= 0.5 and r.looks == 1
            assert np.linalg.norm(r.estimate.position - top_of(s, "coin", 0.0023)) < 0.015
        else:
            assert r.detection.score == pytest.approx(0.35) and r.looks == faint.calls > 2
    finally:
        s.close()


def _card_estimate(extent: tuple[float, float], label: str = "card") -> ObjectEstimate:
    up = np.array([0.0, 0.0, 1.0])
    return ObjectEstimate(label, np.array([0.6, 0.0, 0.72]), up, 0.0, extent, 400, "depth", 0.9)


def test_a_card_top_seen_in_part_is_partly_hidden_unless_the_border_cuts_it():
    """Experiment 3's card behind the spam can: 64 x 22 mm of its 86 x 54 mm top in view.
    That is a part (the machine looks from the next viewpoint); 84 x 52 mm is the card."""
    inside, at_border = np.zeros((480, 640), bool), np.zeros((480, 640), bool)
    inside[200:220, 300:340] = True
    at_border[200:220, 0:30] = True
    assert partly_seen(_card_estimate((0.064, 0.022)))
    assert partly_hidden(_card_estimate((0.064, 0.022)), inside)
    assert not partly_hidden(_card_estimate((0.064, 0.022)), at_border)  # the border cut it
    assert not partly_seen(_card_estimate((0.084, 0.052)))
    assert not partly_seen(_card_estimate((0.02, 0.02), "coin"))  # a disc: no footprint


def test_a_card_seen_so_obliquely_that_it_smeared_is_left_for_a_nearer_viewpoint(find, monkeypatch):
    """A card 1.2 m away at 6 degrees to a tilted top came out 17 cm long and 36 mm off (wild
    seed 151 try 20): like a card seen in part, the find passes it over where another
    viewpoint is left to try, and takes it at the last one."""
    import actions.find as find_module

    assert smeared(_card_estimate((0.17, 0.077))) and not smeared(_card_estimate((0.1, 0.06)))
    assert smeared(_card_estimate((0.04, 0.03), "coin"))
    stretched = find_module.localize

    def localize(*args, **kwargs):
        est = stretched(*args, **kwargs)
        return None if est is None else replace(est, extent=(2 * est.extent[0], est.extent[1]))

    monkeypatch.setattr(find_module, "localize", localize)
    card = [{"type": "card", "on": "desk", "at": [-0.1, 0.0], "yaw_deg": 0}]
    _, r = find(card, partial=False)
    assert not r.found
    _, r = find(card, partial=True)
    assert r.found


def test_a_known_object_no_look_shows_is_given_back_with_a_frame_of_it(find):
    """From a pick's standpoint the object may not be detected (a coin on a tilted top, seen
    from its far side): the find gives back where the pick saw it, the head turned to it for a
    frame of the planning scene, and says so; without one it stays not found."""
    where = np.array([0.6, 0.05, 0.72])
    known = ObjectEstimate("card", where, np.array([0.0, 0.0, 1.0]), 0.0, (0.085, 0.054), 0,
                           "depth", 0.9)  # fmt: skip
    _, r = find([], "card", known=known)
    assert r.found and r.remembered and r.estimate is known
    assert r.frame is not None and not r.frame.dropped
    axis = r.frame.pose.rotation.apply([0.0, 0.0, 1.0])  # the head looks at it
    to = where - r.frame.pose.position
    assert float(axis @ to) / np.linalg.norm(to) > 0.99
    _, r = find([], "card")
    assert not r.found and not r.remembered


class WithACoinInTheCardsPrint:
    """The shipped detector, and a coin (0.55) at the centre of every card it detects: the
    look-alike disc in a card's print, as the detector sees now and then from afar."""

    def __init__(self, detector: Detector) -> None:
        self.detector = detector

    def detect(self, rgb: np.ndarray, threshold: float = 0.5) -> list[Detection]:
        found = self.detector.detect(rgb, threshold)
        for card in [d for d in found if d.label == "card"]:
            cx, cy = card.centre
            mask = np.zeros(rgb.shape[:2], bool)
            mask[int(cy) - 3 : int(cy) + 3, int(cx) - 4 : int(cx) + 4] = True
            found.append(Detection("coin", 0.55, (cx - 4, cy - 3, cx + 4, cy + 3), mask))
        return found


def test_a_coin_in_a_cards_print_is_passed_over_for_the_coin_beside_it(tmp_path, detector):
    """The card nearer the robot (first by the find's 'lowest' rule), the coin behind it: the
    disc in the card's print is part of the card, and the coin is found (wild seed 197
    try 6)."""
    objects = [
        {"type": "card", "on": "desk", "at": [-0.12, 0.0], "yaw_deg": 30},
        {"type": "coin", "on": "desk", "at": [0.08, 0.12], "surface": "smooth"},
    ]
    s = desk_session(tmp_path / "m.yaml", objects)
    try:
        worker = FindWorker(s.robot, WithACoinInTheCardsPrint(detector), table_from_frame)
        r = run_worker(worker, FindGoal("coin")).value
        assert r.found
        assert np.linalg.norm(r.estimate.position - top_of(s, "coin", 0.0023)) < 0.015
    finally:
        s.close()
