"""The TWO_STAGE machine's pick from the work table, with a scripted magnet: a lone part is
taken at its weak force, a cluster at the grab's, and a lone pick that comes up with nothing
doubles the lone force for the next (a bolt on its side covers less of the face than a nut)."""

from __future__ import annotations

from scripted import Scripted, StubRobot, context

from actions.outcomes import MotionOutcome
from actions.work_table import PathResult
from states.two_stage_states import PickAlongPath, single_force
from states.two_stage_task import TwoStageRecord
from top_app.engine import UserData
from top_app.menu.runs import one_state_machine

BOLT_KG = 0.0044
TASK = {
    "bin": "bin_a", "stand_at": "home", "table_stand": "home", "table": "bench",
    "release_at": (0.6, 0.0), "into": "box", "part": "bolt", "part_kg": BOLT_KG,
    "part_height_m": 0.0085, "single_area_m2": 1.5e-4, "wanted": 4, "grab_force_n": 3.0,
    "release_height_m": 0.1, "sweep_m": 0.15,
}  # fmt: skip


def _ud(count: int) -> UserData:
    ud = UserData(TwoStageRecord.start(TASK))
    ud.table_z, ud.empty_force = 0.5, (0.0, 0.0, -1.0)
    ud.path = {"stops": [[0.6, 0.0]], "counts": [count]}
    return ud


def _pick(ud: UserData, *held_parts: int) -> list[float]:
    """The state run once per scripted load; the forces the magnet was asked for."""
    results = [PathResult(MotionOutcome.SUCCEEDED, held_kg=n * BOLT_KG) for n in held_parts]
    magnet = Scripted("magnet_path", *results)
    ctx = context(StubRobot(), magnet_path=magnet)
    for _ in held_parts:
        sm = one_state_machine("PICK_ALONG_PATH", PickAlongPath(ctx), None)
        assert sm.execute(ud) == "picked"
    return [g.force_n for g in magnet.goals]


def test_a_lone_part_that_comes_up_empty_doubles_the_lone_force_up_to_the_grab_s():
    ud = _ud(1)
    forces = _pick(ud, 0, 0, 1, 0, 0, 0)
    first = single_force(BOLT_KG)
    assert forces[:3] == [first, 2 * first, 4 * first]
    # kept after the pick that held one, doubled again, then capped at the grab's force
    assert forces[3:] == [4 * first, 8 * first, 3.0]
    assert ud.held == 0 and ud.single_force_n == 3.0


def test_a_cluster_is_taken_at_the_grab_s_force_and_leaves_the_lone_force_alone():
    ud = _ud(3)
    assert _pick(ud, 0) == [3.0]
    assert ud.single_force_n is None
