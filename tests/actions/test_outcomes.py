"""The workers' outcome vocabulary: stops decide by their cause, and every word a report shows
is the one it showed before the enums (a member serialises as its word)."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from actions.motion import force_monitor, motion_from, touch_monitor
from actions.outcomes import (
    HandoverOutcome,
    LayDownOutcome,
    MotionOutcome,
    MoveOutcome,
    PickOutcome,
    passed_on,
)
from top_app.planning.collision import Contact
from top_app.robot.types import MotionResult, MotionStatus, Stop, StopCause


def test_a_stop_reads_as_the_reason_text_reports_always_showed() -> None:
    assert str(Stop(StopCause.SEALED)) == "sealed"
    assert str(Stop(StopCause.TOUCHED)) == "touched"
    obstacle = Stop(StopCause.OBSTACLE, "25 new depth points in the volume still to sweep")
    assert str(obstacle) == "obstacle on the path: 25 new depth points in the volume still to sweep"
    contact = Stop(StopCause.CONTACT, "wrist force changed by 7.5 N")
    assert str(contact) == "unexpected contact: wrist force changed by 7.5 N"


def test_the_force_monitor_stops_for_unexpected_contact_only_past_its_limit() -> None:
    force = [np.zeros(3)]
    robot = SimpleNamespace(wrist_wrench=lambda: SimpleNamespace(force=force[0]))
    check = force_monitor(robot, 5.0)  # type: ignore[arg-type]
    force[0] = np.array([0.0, 0.0, 4.0])
    assert check(robot) is None  # type: ignore[arg-type]
    force[0] = np.array([0.0, 0.0, 7.5])
    assert check(robot) == Stop(StopCause.CONTACT, "wrist force changed by 7.5 N")  # type: ignore[arg-type]


class _Wrist:
    """A wrist sensor that reads ``rest`` (with ``noise`` added in turn) while waiting."""

    def __init__(self, rest: tuple[float, float, float], noise: float = 0.0) -> None:
        self.force, self.rest, self.noise, self.k = np.array(rest), np.array(rest), noise, 0

    def wait(self, s: float, monitor) -> None:
        for _ in range(int(s / 0.01)):
            self.k += 1
            self.force = self.rest + np.array([0.0, 0.0, self.noise * (-1) ** self.k])
            monitor(self)
        self.force = self.rest

    def wrist_wrench(self) -> SimpleNamespace:
        return SimpleNamespace(force=self.force)


def _touches(check, robot: _Wrist, force: tuple[float, float, float]) -> bool:
    robot.force = np.array(force)
    return check(robot) == Stop(StopCause.TOUCHED)


def test_the_touch_monitor_feels_a_push_into_the_cup_not_sway_or_a_jolt() -> None:
    robot = _Wrist((0.0, 0.0, -4.0))  # a coin's and the hand's weight on the sensor
    plain, axial = touch_monitor(robot, 0.25), touch_monitor(robot, 0.25, axial=True)
    sway, jolt, push = (0.0, 0.3, -4.0), (0.0, 0.0, -4.3), (0.0, 0.0, -3.6)
    assert _touches(plain, robot, sway) and _touches(plain, robot, jolt)
    assert not _touches(axial, robot, sway) and not _touches(axial, robot, jolt)
    assert _touches(axial, robot, push)


def test_a_noisy_wrist_raises_the_touch_limit_above_its_noise() -> None:
    robot = _Wrist((0.0, 0.0, -4.0), noise=0.2)
    check = touch_monitor(robot, 0.25, axial=True)
    assert not _touches(check, robot, (0.0, 0.0, -3.6))  # 0.4 N: within 5 x the noise
    assert _touches(check, robot, (0.0, 0.0, -2.9))


@pytest.mark.parametrize(
    ("cause", "caller_monitor", "expected"),
    [
        (StopCause.SEALED, True, MotionOutcome.STOPPED),  # what the caller waited for
        (StopCause.TOUCHED, True, MotionOutcome.STOPPED),
        (StopCause.OBSTACLE, True, MotionOutcome.COLLISION),  # in the way, monitor or not
        (StopCause.CONTACT, True, MotionOutcome.COLLISION),
        (StopCause.SEALED, False, MotionOutcome.COLLISION),  # no caller: every stop is one
    ],
)
def test_a_stop_is_a_collision_by_its_cause(
    cause: StopCause, caller_monitor: bool, expected: MotionOutcome
) -> None:
    stop = Stop(cause, "detail")
    result = MotionResult(MotionStatus.STOPPED, 0.5, str(stop), stop=stop)
    motion = motion_from(result, monitor_stops_are_collisions=not caller_monitor)
    assert motion.status is expected
    assert motion.reason == str(stop) and motion.stopped_for(cause)


def test_every_robot_status_has_a_motion_outcome() -> None:
    assert {MotionOutcome.of(s) for s in MotionStatus} <= set(MotionOutcome)
    assert MotionOutcome.of(MotionStatus.CONTROLLER_FAILURE) is MotionOutcome.ABORTED


def test_workers_that_pass_a_motion_on_have_every_word_it_can_end_with() -> None:
    for status in MotionOutcome:
        assert passed_on(MoveOutcome, status) == status
        if status is not MotionOutcome.SUCCEEDED:  # a handover's success is handed_over
            assert passed_on(HandoverOutcome, status) == status


def test_outcomes_serialise_and_compare_as_their_words() -> None:
    summary = {"outcome": PickOutcome.PICKED, "reason": LayDownOutcome.BOX_NOT_FOUND}
    assert json.dumps(summary) == '{"outcome": "picked", "reason": "box_not_found"}'
    assert PickOutcome.NOT_THERE == "not_there" and f"{MoveOutcome.BLOCKED}" == "blocked"


def test_a_contact_is_the_sentence_collision_reports_show() -> None:
    assert str(Contact("base_link", "table")) == "base_link touches table"
    assert str(Contact("arm_lift_joint")) == "arm_lift_joint beyond its limits"
