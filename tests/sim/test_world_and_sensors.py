"""The rest of the simulated world: the person, faults, sensors, and worlds built from files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from worlds import UNDER_CUP, descend, lift_for, mission, over, smooth_move

from top_app.cli import main
from top_app.robot.types import MotionStatus, Pose2D, Stop, StopCause
from top_app.sim.person import OFFERED_ABOVE_M, REACH_M, STOW_AFTER_S

TOP = 0.72


def card_turned_to_the_person(world, lift: float):
    """A world with the handover person at (0, 0.6); the card picked, raised to arm lift
    ``lift`` and turned towards them."""
    s = world(
        [{"type": "card", "on": "desk", "at": UNDER_CUP}],
        world={"person": {"at": "handover", "take_delay_s": 0.5, "pull_force_n": 6.0}},
    )
    r = s.robot
    over(r, 0.75)
    r.set_suction(True)
    descend(r, TOP - 0.008)
    r.wait(0.5)
    smooth_move(r, {"arm_lift_joint": lift}, 2.0 if lift > 0.3 else 1.0)
    smooth_move(r, {"base_yaw_joint": math.pi / 2}, 3.0)  # face the person at (0, 0.6)
    return s


def test_the_person_takes_the_object_and_the_wrist_feels_the_pull(world):
    """Held out within reach, the card is pulled: the wrist force grows, the robot switches
    suction off, and the person ends up holding the card."""
    s = card_turned_to_the_person(world, lift=0.69)
    r = s.robot
    r.wait(0.2)
    rest = r.wrist_wrench().force
    pulled = r.wait(
        5.0,
        monitor=lambda rb: (
            Stop(StopCause.PULLED) if np.linalg.norm(rb.wrist_wrench().force - rest) > 1.0 else None
        ),
    )
    assert pulled.status is MotionStatus.STOPPED, "the wrist never felt the person's pull"
    r.set_suction(False)
    r.wait(3.0)
    assert s.truth.location("card").kind == "handed_over"
    # a moment later the card is put away, the hand free for a second handover; still theirs
    r.wait(STOW_AFTER_S + 0.5)
    assert s.person is not None and s.person.state.holding is None
    assert s.truth.location("card").kind == "handed_over"


def test_the_person_takes_nothing_carried_low_past_them(world):
    """The card on the cup turned towards the person, within their reach but low, where a
    folded arm carries it: not held out, so not taken (a robot driving past a person who
    stands by the way kept losing what it carried to them)."""
    s = card_turned_to_the_person(world, lift=0.05)
    r = s.robot
    held_at = np.asarray(s.truth.pose("card")[0])
    reach = np.linalg.norm(held_at - s.person.hand_point)
    assert reach < REACH_M and held_at[2] < OFFERED_ABOVE_M  # in reach, but low
    r.wait(3.0)
    assert s.truth.location("card").kind == "on_cup"
    assert s.person.state.reaching_since is None


def test_a_controller_fault_aborts_the_trajectory(world):
    """With faults at rate 1, the motion stops part-way with controller_failure."""
    s = world([], faults={"controller_failure_rate": 1.0})
    result = s.robot.move_joints({"arm_lift_joint": 0.5})
    assert result.status is MotionStatus.CONTROLLER_FAILURE
    assert 0.02 < s.robot.joint_state()["arm_lift_joint"] < 0.48
    assert s.robot.faults.controller_failures == 1


def test_the_same_seed_fails_the_same_trajectories(world):
    """Fault draws follow the mission seed: two runs fail in the same places."""
    runs = []
    for _ in range(2):
        s = world([], faults={"controller_failure_rate": 0.5}, seed=7)
        runs.append(
            [
                s.robot.move_joints({"head_pan_joint": a}).status
                for a in (0.3, -0.3, 0.3, -0.3, 0.3, -0.3)
            ]
        )
    assert runs[0] == runs[1]
    assert MotionStatus.CONTROLLER_FAILURE in runs[0] and MotionStatus.SUCCEEDED in runs[0]


def test_head_camera_depth_is_realistic_and_can_be_switched_off(world):
    """Depth is metric and close to the truth; noise grows with distance; shiny coins return
    almost nothing; with realism off, depth is exact and complete within range."""
    coin = {"type": "coin", "on": "desk", "at": [0.0, 0.0]}
    real = world([coin])
    exact = world([coin], sim={"depth_realism": False})
    f_real, f_exact = real.robot.head_rgbd(), exact.robot.head_rgbd()
    assert f_real.rgb.shape == (480, 640, 3) and f_real.depth.shape == (480, 640)
    seg = _coin_pixels(exact)
    assert seg.sum() > 30
    assert np.isnan(f_real.depth[seg]).mean() > 0.7  # shiny: mostly missing
    assert np.isfinite(f_exact.depth[seg]).all()
    both = np.isfinite(f_real.depth) & np.isfinite(f_exact.depth) & ~seg
    error = np.abs(f_real.depth[both] - f_exact.depth[both])
    near = both & (f_exact.depth < 1.0)
    far = both & (f_exact.depth > 2.0)
    assert np.median(error) < 0.01
    assert np.std((f_real.depth - f_exact.depth)[far]) > np.std(
        (f_real.depth - f_exact.depth)[near]
    )


def _coin_pixels(s) -> np.ndarray:
    from top_app.sim.cameras import render

    pose = s.robot.link_pose("head_rgbd_sensor_optical_frame")
    r = render(s.sim.client, s.robot.head_info, pose.position, pose.quaternion, segmentation=True)
    return r.segmentation == s.sim.bodies["coin"].id


def test_camera_resolution_is_configurable_and_dropouts_happen(world):
    """A mission can ask for 320x240; with dropout rate 1 every frame is marked dropped."""
    s = world([], sim={"head_camera": [320, 240]}, faults={"sensor_dropout_rate": 1.0})
    frame = s.robot.head_rgbd()
    assert frame.rgb.shape == (240, 320, 3) and frame.info.fx == pytest.approx(537.5 / 2)
    assert frame.dropped and np.isnan(frame.depth).all()


def test_the_tilted_table_tilts_what_lies_on_it(world):
    """A 10 degree desk: the card rests on it, tilted with it, and does not slide."""
    s = world(
        [{"type": "card", "on": "desk", "at": [0.0, 0.0]}],
        world={
            "tables": [
                {"name": "desk", "x": 0.8, "y": 0.0, "size": [0.5, 0.8, 0.72], "tilt_deg": 10}
            ]
        },
    )
    s.robot.wait(2.0)
    _, quat = s.truth.pose("card")
    from scipy.spatial.transform import Rotation

    normal = Rotation.from_quat(quat).apply([0, 0, 1])
    assert math.degrees(math.acos(normal[2])) == pytest.approx(10, abs=0.5)
    assert s.truth.displacement("card") < 0.002
    assert s.truth.location("card").kind == "on_table"


@pytest.mark.parametrize("axis", ["x", "y"])
def test_a_tilted_table_stands_on_upright_legs_inside_its_footprint(axis):
    """A lectern's frame is vertical: its legs reach the floor straight down from under the
    top's corners, so nothing of the table reaches out beyond the top seen from above (the
    robot's planner assumes as much; legs leaning with the top stuck out 9 cm)."""
    from itertools import product

    from top_app.missions.schema import TableSpec
    from top_app.sim.world_builder import table_parts, table_top_frame

    size = (0.5, 1.5, 0.7)
    spec = TableSpec(name="desk", x=0.0, y=0.0, size=size, tilt_deg=9, tilt_axis=axis)
    frame = table_top_frame(spec)
    top, *legs = table_parts(spec)  # the boxes the simulated table is built of
    signs = np.array(list(product((-1, 1), repeat=3)))

    def corners(part):
        centre, half, turn = part
        return frame.apply(centre + turn.apply(signs * half))

    reach = np.abs(corners(top)[:, :2]).max(axis=0) + 1e-9
    for leg in legs:
        points = corners(leg)
        assert np.all(np.abs(points[:, :2]) <= reach)  # inside the top's footprint
        assert points[:, 2].min() == pytest.approx(0.0, abs=1e-9)  # on the floor, not below
        axis_world = (frame.rotation * leg[2]).apply([0.0, 0.0, 1.0])
        assert axis_world == pytest.approx([0.0, 0.0, 1.0])


@pytest.mark.parametrize(
    ("change", "key", "words"),
    [
        (
            lambda m: m["world"]["objects"].append({"type": "stapler", "on": "desk", "at": [0, 0]}),
            "world.objects[1].type",
            "unknown object type 'stapler'",
        ),
        (
            lambda m: m["world"]["tables"][0].update(size=[0.5, -0.8, 0.72]),
            "world.tables[0].size[1]",
            "greater than 0",
        ),
        (
            lambda m: m["world"]["objects"][0].update(on="bench"),
            "world.objects[0].on",
            "'bench' is neither a table nor an object",
        ),
    ],
)
def test_a_bad_world_fails_with_a_clear_message_and_exit_code_2(
    tmp_path, capsys, change, key, words
):
    """Unknown type, negative size, missing table: `top scene` names the file, key and value."""
    data = mission([{"type": "card", "on": "desk", "at": [0.0, 0.0]}])
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and key in err and words in err
    assert not (tmp_path / "out").exists()


def test_top_scene_writes_both_pictures_for_the_default_mission(tmp_path):
    """The default mission's head-camera view and overview come out as real images."""
    import cv2

    out = tmp_path / "scene"
    demo = Path(__file__).resolve().parents[2] / "missions" / "demo.yaml"
    assert main(["scene", str(demo), "--out", str(out)]) == 0
    head = cv2.imread(str(out / "head_camera.png"))
    overview = cv2.imread(str(out / "overview.png"))
    assert head.shape == (480, 1280, 3) and overview.shape == (720, 960, 3)
    assert head.std() > 10 and overview.std() > 10  # not blank


def test_lift_for_helper_matches_the_kinematics(world):
    """The tests' pick-pose shortcut puts the cup where it says (guards the other tests)."""
    s = world([])
    over(s.robot, 0.80)
    cup = s.robot.link_pose("suction_cup_link").position
    assert cup[2] == pytest.approx(0.80, abs=0.003)
    assert lift_for(0.80) == pytest.approx(s.robot.joint_state()["arm_lift_joint"], abs=0.003)


@pytest.mark.parametrize("point", [[1.0, 0.0, 0.3], [0.8, 0.5, 0.72], [2.0, -1.0, 1.5]])
def test_gaze_at_puts_the_point_on_the_optical_axis(world, point):
    """The thesis's start: gaze at a point; the head camera then looks straight at it."""
    s = world([])
    assert s.robot.gaze_at(point).succeeded
    pose = s.robot.link_pose("head_rgbd_sensor_optical_frame")
    to_point = np.asarray(point) - pose.position
    axis = pose.rotation.apply([0.0, 0.0, 1.0])
    angle = math.degrees(math.acos(axis @ to_point / np.linalg.norm(to_point)))
    assert angle < 0.2


def test_the_head_pans_while_it_looks_steeply_down(world):
    """Over a low bench the head tilts to about -1 rad; a marker search still pans it (the
    model's head boxes met the torso's there and stopped the pan at 0.165 rad)."""
    from top_app.robot.description import HEAD_PAN, HEAD_TILT, NEUTRAL

    s = world([])
    s.robot.move_joints(dict(NEUTRAL))
    for pan in (0.45, -0.45, 0.9):
        s.robot.move_joints({HEAD_PAN: 0.0, HEAD_TILT: -0.99})  # looking down first
        s.robot.move_joints({HEAD_PAN: pan, HEAD_TILT: -0.99})
        state = s.robot.joint_state()
        assert abs(state[HEAD_PAN] - pan) < 0.01 and abs(state[HEAD_TILT] + 0.99) < 0.01


def test_region_placement_follows_the_seed(world):
    """Objects placed at random in a region land in the same place for the same seed, and
    elsewhere for another; they never overlap and stay on the desk."""
    objs = [
        {"type": "card", "on": "desk", "region": [[-0.2, -0.3], [0.2, 0.3]]},
        {"type": "box", "on": "desk", "region": [[-0.2, -0.3], [0.2, 0.3]]},
    ]
    a, b, c = (world(objs, seed=s) for s in (3, 3, 4))
    pa, pb, pc = (x.truth.pose("card")[0] for x in (a, b, c))
    assert np.allclose(pa, pb) and not np.allclose(pa, pc)
    for s in (a, b, c):
        assert s.truth.location("card").kind == "on_table"
        assert s.truth.location("box").kind == "on_table"


def test_a_card_can_lie_on_the_box(world):
    """Stacking (the thesis's missed 'card on the box'): the card rests on the box's top."""
    s = world(
        [
            {"type": "box", "on": "desk", "at": [0.0, 0.0]},
            {"type": "card", "on": "box", "at": [0.0, 0.0], "yaw_deg": 90},
        ]
    )
    s.robot.wait(1.0)
    assert s.truth.location("card") == s.truth.location("card").__class__("on_object", "box")
    assert s.truth.pose("card")[0][2] == pytest.approx(TOP + 0.028 + 0.0004, abs=0.002)


def test_a_person_crosses_the_room_at_the_set_time(world):
    """The walker appears at its start at at_s and walks the line at its speed."""
    s = world(
        [],
        world={
            "events": [
                {
                    "at_s": 1.0,
                    "type": "person_crossing",
                    "from": [1.5, -1.0],
                    "to": [1.5, 1.0],
                    "speed": 1.0,
                }
            ]
        },
    )
    walker = s.sim.bodies["walker_0"].id
    import pybullet as p

    def where():
        return np.array(p.getBasePositionAndOrientation(walker, physicsClientId=s.sim.client)[0])

    s.robot.wait(0.5)
    assert np.linalg.norm(where()[:2] - [1.5, -1.0]) > 10  # not there yet
    s.robot.wait(1.5)  # t = 2.0 s: one metre along
    assert where()[:2] == pytest.approx([1.5, 0.0], abs=0.05)


def test_a_crossing_person_waits_for_the_robot_in_their_way_and_walks_on(world):
    """A walker whose line runs through the robot stops short of it (never touching it) and
    waits; once the robot has driven out of the way, they walk on to the end of their line."""
    crossing = {"at_s": 0.0, "type": "person_crossing", "from": [-1.5, 0.0], "to": [1.5, 0.0]}
    s = world([], world={"events": [{**crossing, "speed": 1.0}]})
    walker = s.walkers[0]
    s.robot.wait(2.5)  # long enough to have walked 2.5 m, through the robot at the origin
    xy = walker.position()
    assert xy is not None and -1.2 < xy[0] < -0.3  # stopped in front of it
    assert walker.waited_s > 0.5 and "walker_0" not in s.truth.peak_by_body()
    s.robot.move_base(Pose2D(0.0, 1.2, 0.0))  # out of the way
    s.robot.wait(3.0)
    assert walker.position() is None and walker.walked > walker.length  # walked on, and left


def test_a_person_the_robot_touches_stops_until_it_is_clear(world):
    """Walking slowly away from the robot (it is behind them, not in their way), they are
    caught up with and touched from behind: they stop while touched, and walk on once the
    robot has backed away."""
    crossing = {"at_s": 0.0, "type": "person_crossing", "from": [0.45, 0.0], "to": [2.45, 0.0]}
    s = world([], world={"events": [{**crossing, "speed": 0.1}]})
    walker = s.walkers[0]
    s.robot.move_base(Pose2D(0.6, 0.0, 0.0))  # catches up with them (stopped by the touch)
    assert "walker_0" in s.truth.peak_by_body()
    waited = walker.waited_s
    assert waited > 0.0
    s.robot.move_base(Pose2D(0.0, 0.0, 0.0))
    walked = walker.walked
    s.robot.wait(1.0)
    assert walker.walked > walked + 0.08  # clear: on they go


def test_a_person_who_does_not_stop_pushes_the_robot_no_harder_than_a_person_can(world):
    """One who does not look walks into the standing robot: the bump is a rated collision of
    a person's strength, and then they stand pressed against it (not through it) with what a
    person pushes with, not the solver's hundreds of newtons for a body that cannot be held
    up."""
    import pybullet as p

    from top_app.sim.person import BODY_RADIUS_M, PUSH_N

    crossing = {"at_s": 0.0, "type": "person_crossing", "from": [-1.5, 0.0], "to": [1.5, 0.0]}
    s = world([], world={"events": [{**crossing, "speed": 1.0, "stops_for_robot": False}]})
    s.robot.wait(2.0)
    bump = s.truth.peak_by_body().get("walker_0", 0.0)
    assert 10.0 < bump < 300.0, bump  # rated, and a person's bump, not a rigid body's 600 N
    walker, pushes = s.sim.bodies["walker_0"].id, []

    def push(dt: float) -> None:
        contacts = p.getContactPoints(walker, s.sim.robot.id, physicsClientId=s.sim.client)
        pushes.append(sum(c[9] for c in contacts))

    s.sim.on_post_step(push)
    s.robot.wait(0.8)  # their line ends at 3 s
    assert min(pushes) > 0.5 * PUSH_N  # still pressing on
    assert float(np.mean(pushes)) < 1.2 * PUSH_N, max(pushes)
    here = s.walkers[0].person.position()
    assert -0.6 < here[0] < -BODY_RADIUS_M, here  # held up at the robot's base


def test_move_base_drives_to_a_pose_and_odometry_follows(world):
    """Base motion to a pose through the interface; odometry reports where it ended."""
    from top_app.robot.types import Pose2D

    s = world([])
    assert s.robot.move_base(Pose2D(-0.4, 0.3, math.radians(120))).succeeded
    pose = s.robot.base_pose()
    assert (pose.x, pose.y) == pytest.approx((-0.4, 0.3), abs=0.003)
    assert pose.yaw == pytest.approx(math.radians(120), abs=0.005)
