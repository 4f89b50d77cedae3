"""The hand out of the padding before a plan that started inside it: ``UNSTICK_M`` straight
up, or back along the cup's axis, said in the feedback (the neutral's and the table scan's
one helper)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from actions.motion import UNSTICK_M, Motion, Mover
from actions.outcomes import MotionOutcome
from top_app.planning.kinematics import cup_axis, cup_pose, solve_cup_pose
from top_app.planning.planner import PlanFailure, PlanResult
from top_app.planning.scene import PlanningScene
from top_app.robot.description import CONTROLLED, NEUTRAL
from top_app.settings import Settings

#: the cup tilted 20 degrees off straight down: backing off along it is not straight up
TILTED = np.array([np.sin(np.radians(20.0)), 0.0, -np.cos(np.radians(20.0))])


class StillRobot:
    """A robot standing in one configuration (all the mover reads of it here)."""

    def __init__(self, q: np.ndarray) -> None:
        self.q = q

    def joint_state(self) -> dict[str, float]:
        return dict(zip(CONTROLLED, self.q.tolist(), strict=True))


@pytest.fixture(scope="module")
def scene():
    s = PlanningScene(0.01)
    yield s
    s.close()


def test_the_hand_comes_out_straight_up_or_back_along_the_cup(scene, monkeypatch):
    neutral = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
    q = solve_cup_pose(scene.world, (0.7, 0.0, 0.8), TILTED, 0.0, neutral)[0]
    mover = Mover(StillRobot(q), scene, Settings())
    moves = []

    def straight(self, move, **kwargs):
        moves.append(move)
        return Motion(MotionOutcome.SUCCEEDED)

    monkeypatch.setattr(Mover, "straight", straight)
    said: list[dict] = []
    ctx = SimpleNamespace(feedback=said.append, cancel_event=None)
    stuck = PlanResult(False, reason=PlanFailure.START_IN_COLLISION)
    start = cup_pose(scene.world, q).position
    assert mover.unstick(stuck, ctx, up=True).ok
    up = cup_pose(scene.world, moves[-1].configurations[-1]).position - start
    assert np.allclose(up, [0.0, 0.0, UNSTICK_M], atol=1e-3), up
    assert mover.unstick(stuck, ctx).ok
    back = cup_pose(scene.world, moves[-1].configurations[-1]).position - start
    assert np.allclose(cup_axis(scene.world, q), TILTED, atol=1e-2)
    assert np.allclose(back, -UNSTICK_M * cup_axis(scene.world, q), atol=1e-3), back
    assert back[0] < -0.008  # away from where the cup points, not up
    assert [s["phase"] for s in said] == ["unstick", "unstick"]
