"""The pick's close look with the hand camera: the disc locator on a drawn image, and in the
simulator the correction of a coin estimate that is 1 to 2 cm off, which the descent alone
would miss (the cup is 18 mm wide, the coin 23 mm)."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "perception"))

from drawn import INFO, grain, looking_down

from actions.pick import PickGoal
from top_app.perception.close_look import locate_disc
from top_app.robot.types import CameraFrame

COIN = {"type": "coin", "surface": "smooth", "on": "desk", "at": [-0.05, 0.05]}


@pytest.mark.parametrize("shift_mm", [(0.0, 0.0), (12.0, -7.0), (-15.0, 10.0)])
def test_the_disc_locator_finds_a_drawn_coin_to_a_millimetre(shift_mm):
    """A 23 mm brass disc on a grainy table, 15 cm below the camera: the located centre is
    within 1 mm of the truth although the prior (the first estimate) is 1-2 cm off."""
    rng = np.random.default_rng(3)
    pose, z = looking_down(0.15), 0.15
    g = grain(rng)
    table = np.clip(np.stack([150 + g, 105 + g, 70 + g], -1), 0, 255).astype(np.uint8)
    truth = np.array([0.004, -0.006, 0.0])
    u = INFO.fx * truth[0] / z + INFO.cx  # optical x = map x, optical y = -map y
    v = INFO.fy * -truth[1] / z + INFO.cy
    r = INFO.fx * 0.0116 / z
    cv2.circle(table, (round(u * 16), round(v * 16)), round(r * 16), (200, 165, 95), -1,
               cv2.LINE_AA, shift=4)  # fmt: skip
    frame = CameraFrame(table, None, INFO, pose, 0.0)
    prior = truth + np.array([*shift_mm, 0.0]) / 1000
    fix = locate_disc(frame, prior, np.array([0.0, 0.0, 1.0]), 0.0232)
    assert fix is not None
    assert np.linalg.norm(fix.position - truth) < 0.001
    assert fix.position[2] == pytest.approx(0.0, abs=1e-9)  # on the prior's plane


def test_the_disc_locator_reports_nothing_on_a_bare_table():
    rng = np.random.default_rng(4)
    table = np.clip(np.stack([150 + grain(rng)] * 3, -1), 0, 255).astype(np.uint8)
    frame = CameraFrame(table, None, INFO, looking_down(0.15), 0.0)
    assert locate_disc(frame, np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.0232) is None


def test_a_coin_estimate_off_by_one_and_a_half_cm_is_corrected_before_the_descent(scene):
    s = scene([COIN])
    found = s.find("coin")
    (coin,) = [n for n, b in s.session.sim.bodies.items() if b.type == "coin"]
    shift = np.array([0.012, -0.009, 0.0])  # 15 mm: the cup would land on the coin's rim
    off = replace(found.estimate, position=found.estimate.position + shift)
    picked = s.run(s.tools.pick, PickGoal(off, found.frame, found.detection.mask))
    look = picked.close_look
    assert look is not None and look["seen"], look
    correction = np.array(look["correction_mm"][:2]) / 1000
    assert np.linalg.norm(correction + shift[:2]) < 0.004  # it undid the shift
    assert picked.sucked, picked.summary()
    assert s.truth.cup_offset(coin) < 0.003  # the cup sealed near the coin's centre


def test_a_card_estimate_a_centimetre_off_is_corrected_when_cards_get_the_close_look(scene):
    """With ``close_look_below_m`` raised over a card's size, the rectangle locator moves the cup
    from a first estimate 12 mm off to within 2 mm of the card's centre."""
    card = {"type": "card", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}
    s = scene([card], settings={"close_look_below_m": 0.12})
    found = s.find("card")
    (name,) = [n for n, b in s.session.sim.bodies.items() if b.type == "card"]
    shift = np.array([-0.007, 0.01, 0.0])
    off = replace(found.estimate, position=found.estimate.position + shift)
    start = s.tools.pick.mover.q_now()[:2]
    picked = s.run(s.tools.pick, PickGoal(off, found.frame, found.detection.mask))
    # the scene rebuilt after the look is still the one seen from the start: the fold will
    # look again, the base having moved since (a scene dated at the hover skipped that look,
    # and the arm folded into a desk end no frame had shown)
    assert np.linalg.norm(s.tools.scene.seen_from - start) < 1e-6
    assert np.linalg.norm(s.tools.pick.mover.q_now()[:2] - start) > 0.05  # it did move
    look = picked.close_look
    assert look is not None and look["seen"] and look["looks"] >= 2, look
    assert np.linalg.norm(np.array(look["correction_mm"][:2]) / 1000 + shift[:2]) < 0.004
    assert picked.sucked, picked.summary()
    assert s.truth.cup_offset(name) < 0.002


def test_a_box_seen_in_part_is_looked_at_closely_and_sealed_near_its_centre(scene):
    """A box top seen over 60 % of its area (something hid the rest), its centre 15 mm off:
    the close look, which boxes do not get by default, finds the whole top and centres the cup
    (wild seed 223 try 1: three picks sealed at the edge and lost the box on the lift)."""
    s = scene([{"type": "box", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 20}])
    found = s.find("box")
    (name,) = [n for n, b in s.session.sim.bodies.items() if b.type == "box"]
    shift = np.array([0.009, -0.012, 0.0])
    long, short = found.estimate.extent
    part = replace(found.estimate, position=found.estimate.position + shift,
                   extent=(long, 0.6 * short))  # fmt: skip
    picked = s.run(s.tools.pick, PickGoal(part, found.frame, found.detection.mask))
    look = picked.close_look
    assert look is not None and look["seen"], look
    assert np.linalg.norm(np.array(look["correction_mm"][:2]) / 1000 + shift[:2]) < 0.004
    assert picked.sucked and s.truth.cup_offset(name) < 0.004


def test_a_pick_after_a_lost_one_looks_at_a_card_closely(scene):
    s = scene([{"type": "card", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}])
    found = s.find("card")
    goal = PickGoal(found.estimate, found.frame, found.detection.mask, look_closely=True)
    picked = s.run(s.tools.pick, goal)
    assert picked.close_look is not None and picked.close_look["seen"] and picked.sucked


def test_a_card_on_a_tilted_top_is_looked_at_closely_and_sealed_near_its_centre(scene):
    """On a top tilted 8 degrees the head camera's estimate of a card can be 5 to 6 mm off
    (wild seed 211 try 12); the close look puts the cup within 2 mm of the centre."""
    from robot_scenes import DESK

    card = {"type": "card", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}
    s = scene([card], desk={**DESK, "tilt_deg": 8})
    found = s.find("card")
    (name,) = [n for n, b in s.session.sim.bodies.items() if b.type == "card"]
    shift = np.array([0.004, -0.004, 0.0])  # as far off as the wild tries saw it
    off = replace(found.estimate, position=found.estimate.position + shift)
    picked = s.run(s.tools.pick, PickGoal(off, found.frame, found.detection.mask))
    assert picked.close_look is not None and picked.close_look["seen"], picked.close_look
    assert picked.sucked and s.truth.cup_offset(name) < 0.002


def test_cards_are_not_looked_at_twice(scene):
    """The close look is for small objects (``close_look_below_m``): a card goes straight down."""
    s = scene([{"type": "card", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}])
    found = s.find("card")
    picked = s.run(s.tools.pick, PickGoal(found.estimate, found.frame, found.detection.mask))
    assert picked.close_look is None and picked.sucked


def test_a_disc_with_a_faint_outline_is_found_by_its_body():
    """An embossed coin's rim shows little edge; its body still stands out from the table."""
    rng = np.random.default_rng(5)
    z = 0.15
    g = grain(rng)
    table = np.stack([150 + g, 105 + g, 70 + g], -1)
    disc = np.zeros((240, 320), np.float32)
    cv2.circle(disc, (150, 130), round(INFO.fx * 0.0116 / z), 1.0, -1, cv2.LINE_AA)
    disc = cv2.GaussianBlur(disc, (0, 0), 2.5)[..., None]  # a soft rim
    image = np.clip(table * (1 - disc) + np.array([205, 170, 100]) * disc, 0, 255)
    frame = CameraFrame(image.astype(np.uint8), None, INFO, looking_down(z), 0.0)
    truth = np.array([(150 - INFO.cx) * z / INFO.fx, -(130 - INFO.cy) * z / INFO.fy, 0.0])
    prior = truth + np.array([0.01, 0.008, 0.0])
    fix = locate_disc(frame, prior, np.array([0.0, 0.0, 1.0]), 0.0232)
    assert fix is not None
    assert np.linalg.norm(fix.position - truth) < 0.0015


def _at_the_edge(rng, coin_colour=None) -> np.ndarray:
    """A grainy table top with the bright floor beyond its edge, softly focused, and maybe a
    smooth coin of a colour close to the wood's at (140, 165) px."""
    g = grain(rng)
    table = np.stack([150 + g, 105 + g, 70 + g], -1)
    table[:, 190:] = (195, 195, 185)
    table = np.clip(table, 0, 255).astype(np.uint8)
    if coin_colour is not None:
        r16 = round(INFO.fx * 0.0116 / 0.15 * 16)
        cv2.circle(table, (140 * 16, 165 * 16), r16, coin_colour, -1, cv2.LINE_AA, shift=4)
    return cv2.GaussianBlur(table, (0, 0), 1.5)


def test_a_smooth_coin_of_the_woods_colour_at_the_tables_edge_is_found():
    """Its outline is faint (the first edge threshold finds no circle at all, as for a smooth
    coin on a high counter's edge in a wild layout): the softer second pass finds it."""
    z = 0.15
    frame = CameraFrame(_at_the_edge(np.random.default_rng(6), (165, 120, 78)), None, INFO,
                        looking_down(z), 0.0)  # fmt: skip
    truth = np.array([(140 - INFO.cx) * z / INFO.fx, -(165 - INFO.cy) * z / INFO.fy, 0.0])
    fix = locate_disc(frame, truth + np.array([0.006, 0.004, 0.0]), np.array([0, 0, 1.0]), 0.0232)
    assert fix is not None
    assert np.linalg.norm(fix.position - truth) < 0.001


def test_the_softer_pass_finds_nothing_on_the_bare_edge_of_a_table():
    for seed in range(4):
        frame = CameraFrame(_at_the_edge(np.random.default_rng(seed)), None, INFO,
                            looking_down(0.15), 0.0)  # fmt: skip
        prior = np.array([(140 - INFO.cx) * 0.15 / INFO.fx, -(165 - INFO.cy) * 0.15 / INFO.fy, 0])
        assert locate_disc(frame, prior, np.array([0.0, 0.0, 1.0]), 0.0232) is None, seed


class _DroppingHand:
    """A robot whose hand camera drops ``drops`` frames (black, no data) and then gives a
    bare table: enough of the robot interface for the close look's first look."""

    def __init__(self, drops: int) -> None:
        rng = np.random.default_rng(5)
        table = np.clip(np.stack([150 + grain(rng)] * 3, -1), 0, 255).astype(np.uint8)
        self.bare = CameraFrame(table, None, INFO, looking_down(0.15), 0.0)
        self.drops, self.frames = drops, 0

    def wait(self, _s: float) -> None:
        pass

    def think(self, _kind, s: float) -> float:
        return s

    def hand_camera(self) -> CameraFrame:
        self.frames += 1
        if self.frames <= self.drops:
            black = np.zeros_like(self.bare.rgb)
            return CameraFrame(black, None, INFO, self.bare.pose, 0.0, dropped=True)
        return self.bare


class _Goal:
    def check_cancel(self) -> None:
        pass


@pytest.mark.parametrize(("drops", "absent"), [(1, True), (99, False)])
def test_a_dropped_hand_camera_frame_is_taken_again_and_never_means_nothing_is_there(drops, absent):
    """One dropped frame: the next one is looked at (a bare table: the coin is absent). Every
    frame dropped: no picture is no evidence, the estimate stands and nothing is ruled out
    (a dropped frame read as "no coin" once ruled the real coin out for the whole task)."""
    from actions.close_look import take_close_look
    from top_app.perception.localize import ObjectEstimate

    robot = _DroppingHand(drops)
    estimate = ObjectEstimate(
        "coin", np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.0, (0.023, 0.023), 0, "depth", 0.9
    )
    look = take_close_look(robot, None, estimate, lambda _c: None, _Goal())  # type: ignore[arg-type]
    assert look.absent is absent
    assert not look.seen
    assert robot.frames == (drops + 1 if absent else 3)
