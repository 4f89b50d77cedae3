"""The close look's rectangle locator on drawn hand-camera pictures: a printed card and a
near-square box top on a grainy table, found to a millimetre from a first estimate that is a
centimetre or more off; nothing found on a bare table or for a face of another size."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from drawn import UP, corners, fill, frame, wood

from top_app.perception.close_look import locate_rectangle

CARD = (0.086, 0.054)
BOX = (0.085, 0.073)
Z = 0.15  # the hand camera above the card at the hover


def card_picture(centre: np.ndarray, yaw: float, seed: int = 3) -> np.ndarray:
    """A white card with what an ID card carries: a blue band along a long side, a photo,
    lines of text (edges inside the face, parallel to its sides)."""
    image = wood(np.random.default_rng(seed))
    fill(image, corners(centre, yaw, CARD), Z, (235, 235, 230))
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    along, across = np.array([c, s, 0.0]), np.array([-s, c, 0.0])
    fill(image, corners(centre - 0.02 * across, yaw, (CARD[0], 0.012)), Z, (30, 90, 160))
    fill(image, corners(centre - 0.025 * along + 0.008 * across, yaw, (0.02, 0.024)), Z,
         (60, 45, 40))  # fmt: skip
    for k in range(4):
        line = centre + 0.015 * along + (0.016 - 0.006 * k) * across
        fill(image, corners(line, yaw, (0.03, 0.002)), Z, (50, 50, 60))
    return image


def yaw_error_deg(a: float, b_deg: float) -> float:
    return abs((math.degrees(a) - b_deg + 90.0) % 180.0 - 90.0)


@pytest.mark.parametrize(("shift_mm", "turn_deg"), [((0, 0), 0), ((12, -8), 5), ((-15, 10), -6)])
def test_a_printed_card_is_found_to_a_millimetre(shift_mm, turn_deg):
    truth, yaw = np.array([0.006, -0.004, 0.0]), 20.0
    prior = truth + np.array([*shift_mm, 0.0]) / 1000
    picture = frame(card_picture(truth, yaw), Z)
    fix = locate_rectangle(picture, prior, UP, math.radians(yaw + turn_deg), CARD)
    assert fix is not None
    assert np.linalg.norm(fix.position - truth) < 0.001, fix.summary()
    assert yaw_error_deg(fix.yaw, yaw) < 1.0
    assert fix.position[2] == pytest.approx(0.0, abs=1e-9)  # on the prior's plane


def test_a_near_square_box_top_estimated_turned_by_90_degrees_is_found():
    """The head camera's estimate of a box near an edge can come out square, its long side
    across the true one: the locator also tries the face turned by a quarter."""
    image = wood(np.random.default_rng(6))
    truth, yaw = np.array([-0.004, 0.003, 0.0]), -10.0
    fill(image, corners(truth, yaw, BOX), Z, (190, 30, 45))
    fill(image, corners(truth, yaw, (0.05, 0.03)), Z, (235, 200, 205))  # the label
    prior = truth + np.array([0.006, -0.008, 0.0])
    fix = locate_rectangle(frame(image, Z), prior, UP, math.radians(yaw + 90.0), BOX)
    assert fix is not None
    assert np.linalg.norm(fix.position - truth) < 0.001, fix.summary()
    assert yaw_error_deg(fix.yaw, yaw) < 1.0


def test_a_finger_over_a_corner_hides_part_of_the_outline_only():
    """The hand's fingers (black, at the image's border) cover a corner of the card: the
    sides still visible fix the centre."""
    truth, yaw = np.array([-0.01, 0.0, 0.0]), 90.0
    image = card_picture(truth, yaw)
    image[135:, :135] = 8  # a finger from the lower left border over the card's corner
    prior = truth + np.array([0.008, 0.006, 0.0])
    fix = locate_rectangle(frame(image, Z), prior, UP, math.radians(yaw), CARD)
    assert fix is not None
    assert np.linalg.norm(fix.position - truth) < 0.001, fix.summary()
    assert fix.visible < 0.9  # part of the outline was hidden


def test_nothing_is_found_on_a_bare_table_or_for_a_face_of_another_size():
    bare = frame(wood(np.random.default_rng(4)), Z)
    assert locate_rectangle(bare, np.zeros(3), UP, 0.0, CARD) is None
    image = wood(np.random.default_rng(5))
    fill(image, corners(np.zeros(3), 0.0, (0.06, 0.04)), Z, (235, 235, 230))  # too small
    assert locate_rectangle(frame(image, Z), np.zeros(3), UP, 0.0, CARD) is None
