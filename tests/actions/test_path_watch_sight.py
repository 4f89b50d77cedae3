"""The path watch calls a point new only where the plan's frame saw free space: a point its
line of sight reached only through the robot's own hand (too near the head camera to return
depth) was not seen, and must not stop the fold that moves the hand away from it."""

from __future__ import annotations

import numpy as np

from actions.path_watch import behind_robot

EYE = np.array([0.3, 0.0, 1.05])  # the head camera over the base
HAND = np.array([[[0.38, -0.05, 0.88], [0.46, 0.05, 0.96]]])  # a box under and before it


def test_a_point_behind_the_hand_is_hidden_and_one_beside_it_is_not() -> None:
    behind = EYE + 2.0 * (HAND[0].mean(axis=0) - EYE)  # on through the hand to the table
    beside = behind + np.array([0.0, 0.25, 0.0])
    assert behind_robot(np.array([behind, beside]), EYE, HAND).tolist() == [True, False]


def test_a_point_in_front_of_the_hand_is_seen() -> None:
    before = EYE + 0.4 * (HAND[0].mean(axis=0) - EYE)  # between the camera and the hand
    assert not behind_robot(before[None], EYE, HAND)[0]


def test_a_point_on_the_hand_itself_is_not_taken_for_hidden() -> None:
    """The last few centimetres of a line of sight may touch the robot's box (the point is
    the robot, which the self filter judges), not a body in front of it."""
    near_face = np.array([0.42, 0.0, 0.965])  # just over the hand box's top
    assert not behind_robot(near_face[None], EYE, HAND)[0]


def test_without_a_body_nothing_is_hidden() -> None:
    points = np.random.default_rng(3).uniform(0.0, 1.0, (50, 3))
    assert not behind_robot(points, EYE, np.zeros((0, 2, 3))).any()


def test_the_head_the_camera_sits_in_hides_nothing() -> None:
    """Every line of sight starts inside the head's own box; that box is no body in front."""
    head = np.array([[EYE - 0.1, EYE + 0.1]])
    point = np.array([[1.0, 0.0, 0.75]])
    assert not behind_robot(point, EYE, head)[0]
    assert behind_robot(
        EYE + 2.0 * (HAND[0].mean(axis=0) - EYE)[None], EYE, np.concatenate([head, HAND])
    )[0]
