"""The TWO_STAGE machine's pick from the work table, with a scripted magnet: a lone part is
taken at its weak force, a cluster at the grab's, and a lone pick that comes up with nothing
doubles the lone force for the next (a bolt on its side covers less of the face than a nut)."""

from __future__ import annotations

from types import SimpleNamespace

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


def test_the_single_stage_baseline_is_its_own_wiring_and_comes_down_on_the_pile():
    from dataclasses import replace

    import numpy as np

    from actions.bin_look import BinLookResult
    from actions.outcomes import BinLookOutcome
    from states.two_stage_baseline import pile_target
    from states.two_stage_machine import build_two_stage_machine

    ctx = context(StubRobot())
    ctx.tools.settings = replace(ctx.tools.settings, two_stage_pick="from_pile")
    sm = build_two_stage_machine(ctx)
    sm.validate()
    children = sm.structure()["children"]
    assert children["GRAB_FROM_BIN"]["transitions"]["picked"] == "MOVE_TO_BOX"
    assert children["SCAN_TABLE"]["transitions"]["bare"] == "MOVE_TO_BIN"  # the box located
    assert "RELEASE_ON_TABLE" not in children and "PICK_ALONG_PATH" not in children
    # no pick point a seal could take: the highest object's top centre
    low = SimpleNamespace(top_m=0.02, centroid=np.array([0.0, 0.0]))
    high = SimpleNamespace(top_m=0.05, centroid=np.array([0.03, -0.01]))

    def to_map(xy, z):  # the bin's floor 0.5 m up, its centre at (0.6, 0.2)
        return np.column_stack([xy + np.array([0.6, 0.2]), np.full(len(xy), 0.5 + z)])

    heights = SimpleNamespace(to_map=to_map)
    look = BinLookResult(BinLookOutcome.SEEN, objects=[low, high], heights=heights)
    assert np.allclose(pile_target(look), (0.63, 0.19, 0.55))
    assert pile_target(replace(look, outcome=BinLookOutcome.EMPTY)) is None


def test_a_region_the_magnet_cannot_reach_is_left_out_of_the_next_paths():
    from states.two_stage_states import reachable

    ud = _ud(1)
    magnet = Scripted("magnet_path", PathResult(MotionOutcome.NO_PLAN, "stop 0: no plan"))
    ctx = context(StubRobot(), magnet_path=magnet)
    sm = one_state_machine("PICK_ALONG_PATH", PickAlongPath(ctx), None)
    assert sm.execute(ud) == "unreachable"
    assert ud.unreachable == ((0.6, 0.0),) and ud.single_force_n is None
    regions = ({"centre": [0.605, 0.005], "count": 1}, {"centre": [0.62, 0.03], "count": 2})
    assert reachable(regions, ud.unreachable) == regions[1:]
    assert reachable(regions, ()) == regions
