"""Shared planning scenes: the desk with two spam cans, padded and bare, and a pre-grasp."""

from __future__ import annotations

import pytest
from planning_scenes import DOWN, NEUTRAL_Q, above_target, desk_world

from top_app.planning.kinematics import solve_cup_pose


@pytest.fixture(scope="module")
def world():
    """The desk scene with the default 1 cm padding."""
    w = desk_world(padding=0.01)
    yield w
    w.close()


@pytest.fixture(scope="module")
def bare():
    """The same scene without padding: the robot's true geometry, to verify paths on."""
    w = desk_world(padding=0.0)
    yield w
    w.close()


@pytest.fixture(scope="module")
def pregrasp(world):
    """The cup 10 cm above the card, between the two spam cans."""
    return solve_cup_pose(world, above_target(0.0, 0.0, 0.1), DOWN, 0.0, NEUTRAL_Q)[0]
