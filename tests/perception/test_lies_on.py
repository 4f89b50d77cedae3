"""A coin the detector sees in a card's print is part of the card (wild seed 197 try 6: the
find took the card's chip for the coin and the pick sealed on the card); a coin beside a
card turned in the image, or one the detector is surer of than of the card, is a coin."""

from __future__ import annotations

import cv2
import numpy as np

from top_app.perception.detector.infer import Detection
from top_app.perception.lies_on import carrier, lies_on

SHAPE = (480, 640)


def _card(score: float = 0.9) -> Detection:
    """A card turned 30 degrees in the image: its box has empty corners."""
    mask = np.zeros(SHAPE, np.uint8)
    corners = cv2.boxPoints(((320.0, 240.0), (120.0, 76.0), 30.0)).astype(np.int32)
    cv2.fillConvexPoly(mask, corners, 1)
    mask[236:244, 346:356] = 0  # the chip the detector calls a coin: not card in the mask
    ys, xs = np.nonzero(mask)
    box = (float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max()))
    return Detection("card", score, box, mask.astype(bool))


def _coin(cx: float, cy: float, score: float = 0.55) -> Detection:
    mask = np.zeros(SHAPE, bool)
    mask[int(cy) - 4 : int(cy) + 4, int(cx) - 5 : int(cx) + 5] = True
    return Detection("coin", score, (cx - 5, cy - 4, cx + 5, cy + 4), mask)


def test_a_coin_in_the_cards_print_lies_on_the_card():
    card, chip = _card(), _coin(351, 240)
    assert lies_on(chip, card)
    assert carrier(chip, [chip, card]) is card


def test_a_coin_beside_a_turned_card_is_a_coin():
    """Inside the card's box, in its empty corner, outside the card itself."""
    card = _card()
    x0, y0, _, _ = card.box
    corner = _coin(x0 + 8, y0 + 8)
    assert not card.mask[int(y0 + 8), int(x0 + 8)]
    assert carrier(corner, [corner, card]) is None


def test_a_coin_surer_than_the_card_under_it_is_a_coin():
    card = _card(score=0.5)
    assert not lies_on(_coin(351, 240, score=0.8), card)


def test_only_a_class_much_smaller_than_the_other_can_be_its_print():
    """A coin in a card's or a box's print; a card lying on the box covers most of its top
    and is a card (the thesis's Figure 5.4a); a coin is not part of a coin."""
    card = _card()
    box = Detection("box", 0.9, card.box, card.mask)
    assert lies_on(_coin(351, 240), box)
    assert not lies_on(Detection("card", 0.55, (340, 230, 362, 250), _coin(351, 240).mask), box)
    assert not lies_on(_coin(351, 240), _coin(351, 240, score=0.9))
