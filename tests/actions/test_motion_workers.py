"""The motion workers in the simulator: what issue 5's "done when" asks for.

Each test builds the thesis's desk scene, finds the object with the shipped detector and runs
the workers as the state machine would. Ground truth is read here, to judge the outcome; the
workers never see it.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
from robot_scenes import CARD, WAYPOINTS, robot_touched

from actions.drive import BaseGoal
from actions.gaze import GazeGoal
from actions.handover import HandoverGoal
from actions.lay_down import LayDownGoal
from actions.motion import Motion
from actions.neutral import NeutralGoal
from actions.outcomes import MotionOutcome
from actions.pick import PickGoal
from top_app.perception.localize import ObjectEstimate
from top_app.planning.kinematics import cup_axis
from top_app.planning.planner import motion_free
from top_app.planning.scene import StorageBoxModel
from top_app.robot.types import Pose2D
from top_app.scoring import CONTACT_N


def pick_goal(found) -> PickGoal:
    return PickGoal(found.estimate, found.frame, found.detection.mask)


def drive(scene, name: str) -> None:
    wp = WAYPOINTS[name]
    pose = Pose2D(wp["x"], wp["y"], math.radians(wp["yaw_deg"]))
    assert scene.run(scene.tools.base, BaseGoal(pose, name)).outcome == "succeeded"
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    gx, gy, gz = wp["gaze"]
    scene.run(scene.tools.gaze, GazeGoal((pose.x + c * gx - s * gy, pose.y + s * gx + c * gy, gz)))


def clearance_watch(scene, names: list[str]):
    """The smallest distance between the robot and the named bodies at every control tick."""
    sim = scene.session.sim
    ids = [sim.bodies[n].id for n in names]
    closest = [math.inf]

    def listen(robot) -> None:
        for body in ids:
            pts = p.getClosestPoints(sim.robot.id, body, 0.05, physicsClientId=sim.client)
            if pts:
                closest[0] = min(closest[0], min(pt[8] for pt in pts))

    scene.tools.add_listener(listen)
    return closest


def test_pick_beside_spam_and_mustard_keeps_the_whole_hand_out_of_the_padding(scene):
    s = scene(
        [
            CARD,
            {"type": "spam", "on": "desk", "at": [-0.05, 0.16]},
            {"type": "mustard", "on": "desk", "at": [-0.04, -0.08], "yaw_deg": 90},
        ]
    )
    closest = clearance_watch(s, ["spam", "mustard"])
    picked = s.run(s.tools.pick, pick_goal(s.find()))
    assert picked.outcome == "picked" and picked.sucked, picked.summary()
    assert s.truth.location("card").kind == "on_cup"
    assert not ({"spam", "mustard"} & set(s.truth.peak_by_body()))
    assert closest[0] > 0.5 * s.tools.settings.padding_m  # the padded model kept its distance
    assert s.truth.moved_objects(exclude="card") == {}


def test_the_descent_stops_at_the_seal(scene):
    s = scene([CARD])
    picked = s.run(s.tools.pick, pick_goal(s.find()))
    assert picked.descent_stop == "sealed"
    assert picked.sucked and s.truth.location("card").kind == "on_cup"
    assert "desk" not in robot_touched(s.truth)  # it never pushed on through the card


def test_the_descent_stops_at_contact_when_nothing_seals(scene):
    s = scene([{"type": "coin", "on": "desk", "at": [-0.05, 0.05]}])
    picked = s.run(s.tools.pick, pick_goal(s.find("coin")))
    assert picked.descent_stop == "touched", picked.summary()
    assert not picked.sucked  # an embossed coin cannot hold a vacuum
    assert s.truth.displacement("coin") < 0.01  # touched, not shoved
    assert max(s.truth.peak_by_body().values(), default=0.0) < 40.0  # below the safety stop


def test_a_controller_fault_ends_the_pick_as_aborted(scene):
    s = scene([CARD], faults={"controller_failure_rate": 1.0})
    picked = s.run(s.tools.pick, pick_goal(s.find()))
    assert picked.outcome == "aborted"
    assert "controller" in picked.reason


def test_a_goal_out_of_reach_is_no_plan_with_its_reason(scene):
    s = scene([CARD])
    found = s.find()
    far = ObjectEstimate(
        "card", np.array([3.5, 0.0, 0.72]), np.array([0, 0, 1.0]), 0.0, (0.086, 0.054), 0, "", 1.0
    )
    picked = s.run(s.tools.pick, PickGoal(far, found.frame))
    assert picked.outcome == "no_plan" and picked.reason == "no_ik"
    grasps = [a["grasp"] for a in picked.attempts]
    assert grasps[:2] == ["centre, yaw +0", "centre, yaw +90"]  # the thesis's two first
    assert not any(a["ok"] for a in picked.attempts)
    assert sum("low hover" in g for g in grasps) == len(grasps) // 2  # then all, lower
    assert picked.standpoint is None  # and nowhere to stand for it either


def test_on_the_tilted_table_the_approach_follows_its_normal(scene):
    desk = {**CARD_DESK, "tilt_deg": 10}
    s = scene([{**CARD, "at": [-0.05, 0.05]}], desk=desk)
    found = s.find()
    axes = []

    def at_pregrasp(robot) -> None:
        axes.append(cup_axis(s.tools.scene.world, s.tools.pick.mover.q_now()))

    picked_goal = pick_goal(found)
    mover = s.tools.pick.mover
    planned_normal = np.asarray(found.estimate.normal)
    true_normal = np.array([math.sin(math.radians(10)), 0.0, math.cos(math.radians(10))])
    assert math.degrees(math.acos(np.clip(planned_normal @ true_normal, -1, 1))) < 2.0
    mover.listeners.append(at_pregrasp)
    picked = s.run(s.tools.pick, picked_goal)
    assert picked.outcome == "picked" and picked.sucked, picked.summary()
    # the cup axis during the descent points against the table's true normal
    angle = math.degrees(math.acos(np.clip(-axes[-1] @ true_normal, -1, 1)))
    assert angle < 3.0


CARD_DESK = {"name": "desk", "x": 0.60, "y": 0.0, "size": [0.4, 0.8, 0.72]}


def _card_at_the_drop(scene):
    """The card picked, the arm folded, the base at the drop point; and the box's model."""
    s = scene([CARD])
    assert s.run(s.tools.pick, pick_goal(s.find())).sucked
    assert s.run(s.tools.neutral, NeutralGoal()).outcome == "succeeded"
    drive(s, "drop")
    box = s.session.sim.bodies["storage_box"].spec
    return s, StorageBoxModel(tuple(box.size), box.marker_id, box.marker_side())


def test_lay_down_drags_the_card_off_into_the_box(scene):
    s, model = _card_at_the_drop(scene)
    placed = s.run(s.tools.lay_down, LayDownGoal(model))
    assert placed.outcome == "placed", placed.summary()
    assert placed.released_after_m is not None  # the residual vacuum held until the drag
    assert "drag" in placed.steps
    assert not s.robot.suction().sucked
    assert s.truth.location("card").kind == "in_box"
    # the card caught on the wall and peeled off softly; the hand never touched the box
    on_box = [t for t in s.truth.contacts.values() if t.pair.other == "storage_box"]
    assert on_box and all(t.pair.held for t in on_box), on_box
    assert max(t.peak_n for t in on_box) < CONTACT_N


def test_a_coin_the_drag_cannot_catch_is_scraped_off_on_the_rim(scene):
    """A coin lies within the hand's footprint, so no wall catches it in the drag: the cup
    feels the front wall's top with it and slides it across the inner edge; only the coin
    touches the box."""
    s = scene([{"type": "coin", "on": "desk", "at": [-0.05, 0.05], "surface": "smooth"}])
    assert s.run(s.tools.pick, pick_goal(s.find("coin"))).sucked
    assert s.run(s.tools.neutral, NeutralGoal()).outcome == "succeeded"
    drive(s, "drop")
    box = s.session.sim.bodies["storage_box"].spec
    model = StorageBoxModel(tuple(box.size), box.marker_id, box.marker_side())
    placed = s.run(s.tools.lay_down, LayDownGoal(model))
    assert placed.outcome == "placed", " ".join(placed.steps)
    assert "rim_felt" in placed.steps and placed.steps[-1] == "raised", placed.steps
    assert s.truth.location("coin").kind == "in_box"
    assert robot_touched(s.truth).get("storage_box", 0.0) < CONTACT_N


def test_a_fault_in_the_rise_after_the_release_still_counts_as_placed(scene):
    """The controllers fail as the arm rises out of the box, the card already off the cup
    inside it: the card is placed (a retry would find nothing held and fail the task)."""
    s, model = _card_at_the_drop(scene)
    mover = s.tools.lay_down.mover
    straight = mover.straight

    def failing_rise(result, **kwargs):
        if not s.robot.suction().commanded and not s.robot.suction().sucked:
            return Motion(
                MotionOutcome.ABORTED, "motor controller failed 0.20 s into the trajectory"
            )
        return straight(result, **kwargs)

    mover.straight = failing_rise
    placed = s.run(s.tools.lay_down, LayDownGoal(model))
    assert placed.outcome == "placed", placed.summary()
    assert placed.steps[-1] == "rise aborted" and "motor controller" in placed.reason
    assert s.truth.location("card").kind == "in_box"


def test_handover_completes(scene):
    s = scene([CARD], person={"at": "handover"})
    empty = s.run(s.tools.handover, HandoverGoal(timeout_s=15.0))  # an empty cup is not offered
    assert empty.outcome == "nothing_held", empty.summary()
    assert s.run(s.tools.pick, pick_goal(s.find())).sucked
    assert s.run(s.tools.neutral, NeutralGoal()).outcome == "succeeded"
    drive(s, "handover")
    handed = s.run(s.tools.handover, HandoverGoal(timeout_s=15.0))
    assert handed.outcome == "handed_over", handed.summary()
    assert s.truth.location("card").kind == "handed_over"
    assert not s.robot.suction().sucked


def test_a_person_who_grabs_the_box_before_the_arm_is_out_gets_it(scene):
    """A person who takes at once and hard pulls a gelatin box off while the arm still moves it;
    the controllers stop the arm on the box now in their hand, the seal reads lost: that is
    a handover, not a collision (a wild layout failed so)."""
    gelatin = {"type": "box", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}
    person = {"at": "handover", "take_delay_s": 0.0, "pull_force_n": 30.0}
    s = scene([gelatin], person=person)
    assert s.run(s.tools.pick, pick_goal(s.find("box"))).sucked
    assert s.run(s.tools.neutral, NeutralGoal()).outcome == "succeeded"
    drive(s, "handover")
    handed = s.run(s.tools.handover, HandoverGoal(timeout_s=15.0))
    assert handed.outcome == "handed_over", handed.summary()
    assert s.truth.location("box").kind == "handed_over"


def test_a_person_walking_into_the_planned_path_stops_the_arm_within_0_2_s(scene):
    crossing = {
        "at_s": 1.2,  # into the arm's way as it reaches for the card (it starts at 1.0 s)
        "type": "person_crossing",
        "from": [0.45, -1.6],
        "to": [0.45, 1.6],
        "stops_for_robot": False,  # one who does not look: the robot's watch must stop it
    }
    s = scene([CARD], events=[crossing], settings={"watch_period_s": 0.1})
    found = s.find()
    picked = s.run(s.tools.pick, pick_goal(found))
    stopped_at = s.robot.now()
    assert picked.outcome == "collision", picked.summary()
    assert picked.reason.startswith("obstacle on the path")
    watch = s.tools.pick.mover.last_watch
    walker = s.session.walkers[0]
    radius, height = 0.18, 1.7
    entered = None
    t = watch.started_at
    while t <= stopped_at:  # the first moment the body overlaps what the plan still sweeps
        xy = walker.position_at(t)
        if xy is not None:
            body = np.array(
                [[xy[0] - radius, xy[1] - radius, 0.0], [xy[0] + radius, xy[1] + radius, height]]
            )
            ahead = watch.swept(t - watch.started_at)
            overlap = (ahead[:, 0] <= body[1]).all(axis=1) & (ahead[:, 1] >= body[0]).all(axis=1)
            if overlap.any():
                entered = t
                break
        t += 1 / 240
    assert entered is not None, "the person never entered the planned path"
    assert 0.0 <= stopped_at - entered <= 0.2, (entered, stopped_at)
    assert "walker_0" not in s.truth.peak_by_body()  # stopped before touching them


def test_a_drive_with_the_table_in_the_way_goes_round_it(scene):
    """From beside the desk to its other side: the straight line runs through the desk, so
    the drive is planned round it (the desk was seen from the start and is remembered), and
    the robot never touches it."""
    s = scene([CARD])
    right, left = Pose2D(0.3, -0.85, math.pi / 2), Pose2D(0.3, 0.85, math.pi / 2)
    assert s.run(s.tools.base, BaseGoal(right, "right")).outcome == "succeeded"
    s.truth.contacts.clear()
    mover = s.tools.base.mover
    q_right = mover.q_now()
    q_left = q_right.copy()
    q_left[1] = left.y
    moved = s.run(s.tools.base, BaseGoal(left, "left"))
    assert not motion_free(mover.world, q_right, q_left)  # the straight drive was no option
    assert moved.outcome == "succeeded", moved.summary()
    x, y, _ = mover.q_now()[:3]
    assert math.hypot(x - left.x, y - left.y) < 0.03
    assert "desk" not in s.truth.peak_by_body()
