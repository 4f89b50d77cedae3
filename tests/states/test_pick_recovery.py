"""Pick_Object's answer to each pick outcome, with scripted workers."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from scripted import Scripted, StubRobot, context, execute, outcome, task

from states.pick import PickObject
from states.task import Miss
from top_app.engine import UserData


def found_run() -> UserData:
    run = task("card", then="lay_down")
    estimate = SimpleNamespace(position=np.array([1.0, 0.2, 0.72]))
    run.find = SimpleNamespace(estimate=estimate, frame=object(), detection=None, table=None)
    return run


def test_stop_in_the_lift_with_the_object_sealed_goes_on_to_the_pressure_check() -> None:
    pick = Scripted("pick", outcome("aborted", reason="controller fault", sucked=True))
    ctx = context(StubRobot(sucked=True), pick=pick)
    run = found_run()
    assert execute(PickObject(ctx), run) == "picked"
    assert run.pick_retries == 0 and len(pick.goals) == 1


def test_stop_before_the_seal_is_a_retry_after_neutral() -> None:
    pick = Scripted("pick", outcome("collision", reason="stopped", sucked=False))
    ctx = context(StubRobot(sucked=False), pick=pick)
    run = found_run()
    assert execute(PickObject(ctx), run) == "collision"
    assert run.pick_retries == 1 and run.failure == "collision: stopped"


def test_seal_lost_in_the_stop_is_a_retry_too() -> None:
    """The worker sealed, but the stop shook the object off: nothing on the cup now."""
    pick = Scripted("pick", outcome("aborted", reason="fault", sucked=True))
    ctx = context(StubRobot(sucked=False), pick=pick)
    assert execute(PickObject(ctx), found_run()) == "collision"


def test_a_pick_after_one_that_lost_the_object_asks_for_the_close_look() -> None:
    pick = Scripted("pick", outcome("picked", sucked=True), outcome("picked", sucked=True))
    ctx = context(StubRobot(sucked=True), pick=pick)
    run = found_run()
    execute(PickObject(ctx), run)
    run.misses = (Miss.NOT_THERE,)  # nothing under the hover: the next pick is of another
    execute(PickObject(ctx), run)
    run.misses = (Miss.NOT_THERE, Miss.NO_SEAL)
    execute(PickObject(ctx), run)
    assert [g.look_closely for g in pick.goals] == [False, False, True]


def test_no_plan_hands_the_suggested_standpoint_to_the_machine() -> None:
    stand = SimpleNamespace(x=0.3, y=0.4, yaw=1.0)
    pick = Scripted("pick", outcome("no_plan", reason="no_ik", standpoint=stand))
    ctx = context(StubRobot(), pick=pick)
    run = found_run()
    assert execute(PickObject(ctx), run) == "no_plan"
    assert run.standpoints == ((stand, (1.0, 0.2, 0.72)),)
    assert run.known is run.find.estimate  # where it was: the find from there may use it


def test_the_find_at_the_standpoint_gets_the_known_object_once() -> None:
    """The find from a pick's standpoint is told where the object was (a find that does not
    see it gives that back); the next find is not (a pick that fails again says anew)."""
    from states.find import FindObject

    missing = SimpleNamespace(found=False, instead=[], detection_wall_s=0.0, standpoint=None,
                              unseen_at=None, summary=lambda: {})  # fmt: skip
    find = Scripted("find", missing, missing)
    ctx = context(StubRobot(), find=find)
    run = found_run()
    run.known = was = run.find.estimate
    assert execute(FindObject(ctx), run) == "not_found"
    assert find.goals[0].known is was and run.known is None
    assert execute(FindObject(ctx), run) == "not_found"
    assert find.goals[1].known is None
