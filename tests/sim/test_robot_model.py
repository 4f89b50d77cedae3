"""Checks of the HSR-like robot model (models/robot/hsr_like.urdf) in pybullet.

The expected numbers are copied from shared/notes/hsr-facts.md, not from the generator, so a
wrong edit to the generator fails here instead of silently moving the robot.
"""

from __future__ import annotations

import importlib.util
import itertools
import math
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
import pybullet as p
import pytest

from top_app.robot.tools import MAGNET, NOZZLE, Tool

ROBOT_DIR = Path(__file__).resolve().parents[2] / "models" / "robot"
URDF = ROBOT_DIR / "hsr_like.urdf"
LOAD_FLAGS = p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER

# name: (pybullet joint type, axis in the joint frame, lower, upper, max speed); hsr-facts.md.
EXPECTED_JOINTS: dict[str, tuple[int, tuple[float, float, float], float, float, float]] = {
    "base_x_joint": (p.JOINT_PRISMATIC, (1, 0, 0), -10.0, 10.0, 0.3),
    "base_y_joint": (p.JOINT_PRISMATIC, (0, 1, 0), -10.0, 10.0, 0.3),
    "arm_lift_joint": (p.JOINT_PRISMATIC, (0, 0, 1), 0.0, 0.69, 0.2),
    "torso_lift_joint": (p.JOINT_PRISMATIC, (0, 0, 1), 0.0, 0.345, 0.1),
    "arm_flex_joint": (p.JOINT_REVOLUTE, (0, -1, 0), -2.62, 0.0, 1.2),
    "arm_roll_joint": (p.JOINT_REVOLUTE, (0, 0, 1), -2.09, 3.84, 2.0),
    "wrist_flex_joint": (p.JOINT_REVOLUTE, (0, -1, 0), -1.92, 1.22, 1.5),
    "wrist_roll_joint": (p.JOINT_REVOLUTE, (0, 0, 1), -1.92, 3.67, 1.5),
    "head_pan_joint": (p.JOINT_REVOLUTE, (0, 0, 1), -3.84, 1.75, 1.0),
    "head_tilt_joint": (p.JOINT_REVOLUTE, (0, -1, 0), -1.57, 0.52, 1.0),
}
PALM_AT_ZERO = np.array([0.158, 0.078, 0.826])  # in base_link, hsr-facts.md

NEUTRAL = {"arm_lift_joint": 0.0, "arm_flex_joint": 0.0, "wrist_flex_joint": -1.57}
# HSR's own "go" pose: hand tucked across the front of the torso; and that pose looking at a desk.
HSR_GO = {"arm_roll_joint": -1.57, "wrist_flex_joint": -1.57}
HSR_GO_LOOKING_DOWN = {**HSR_GO, "head_tilt_joint": -0.9}


class Robot:
    """A loaded robot with name lookups, on its own pybullet DIRECT client."""

    def __init__(self) -> None:
        self.client = p.connect(p.DIRECT)
        self.body = p.loadURDF(
            str(URDF), useFixedBase=True, flags=LOAD_FLAGS, physicsClientId=self.client
        )
        self.num_joints = p.getNumJoints(self.body, physicsClientId=self.client)
        self.joint_info = [
            p.getJointInfo(self.body, i, physicsClientId=self.client)
            for i in range(self.num_joints)
        ]
        self.joint = {info[1].decode(): info[0] for info in self.joint_info}
        self.link = {info[12].decode(): info[0] for info in self.joint_info}
        self.parent = {info[0]: info[16] for info in self.joint_info}

    def set_pose(self, q: dict[str, float]) -> None:
        """Zero every joint, then set the given ones."""
        for i in range(self.num_joints):
            p.resetJointState(self.body, i, 0.0, physicsClientId=self.client)
        for name, value in q.items():
            p.resetJointState(self.body, self.joint[name], value, physicsClientId=self.client)

    def frame(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """Position and rotation matrix of a link's URDF frame relative to base_link."""

        def world(index: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
            state = p.getLinkState(
                self.body, index, computeForwardKinematics=True, physicsClientId=self.client
            )
            return state[4], state[5]

        inv = p.invertTransform(*world(self.link["base_link"]))
        pos, orn = p.multiplyTransforms(*inv, *world(self.link[link]))
        return np.array(pos), np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)

    def has_collision(self, index: int) -> bool:
        """Whether the link has at least one collision shape."""
        return bool(p.getCollisionShapeData(self.body, index, physicsClientId=self.client))

    def self_collisions(self, clearance: float = 0.001) -> list[tuple[str, str, float]]:
        """Non-adjacent link pairs closer than ``clearance`` (parent-child pairs always touch)."""
        names = {v: k for k, v in self.link.items()}
        solid = [i for i in range(self.num_joints) if self.has_collision(i)]
        hits = []
        for a, b in itertools.combinations(solid, 2):
            if self.parent[a] == b or self.parent[b] == a:
                continue
            points = p.getClosestPoints(
                self.body,
                self.body,
                clearance,
                linkIndexA=a,
                linkIndexB=b,
                physicsClientId=self.client,
            )
            if points:
                hits.append((names[a], names[b], min(pt[8] for pt in points)))
        return hits


@pytest.fixture(scope="module")
def robot() -> Iterator[Robot]:
    """One loaded robot for the module; loading takes milliseconds but keeps the tests terse."""
    r = Robot()
    yield r
    p.disconnect(r.client)


@pytest.fixture()
def zero(robot: Robot) -> Robot:
    """The robot at the all-zero configuration."""
    robot.set_pose({})
    return robot


def _load_generator() -> ModuleType:
    """Import models/robot/build_urdf.py by path (models/ is not a package)."""
    spec = importlib.util.spec_from_file_location("build_urdf", ROBOT_DIR / "build_urdf.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while building classes
    spec.loader.exec_module(module)
    return module


def test_committed_urdf_matches_generator() -> None:
    """The committed URDF is exactly what build_urdf.py writes (no hand edits, no stale file)."""
    assert URDF.read_text() == _load_generator().build_urdf()


@pytest.mark.parametrize("tool", [NOZZLE, MAGNET], ids=lambda t: t.name)
def test_a_tool_s_urdf_is_the_generator_s_and_the_tool_s_dimensions(tool: Tool) -> None:
    """The robot with seed 001's small nozzle or seed 002's magnet: generated like the other,
    the same robot but for the hand's tool, whose lip (face) and bore are the ones the seal,
    the magnet and the look assume."""
    generator = _load_generator()
    text = tool.urdf.read_text()
    assert text == generator.build_urdf(tool.name)
    expected = {
        "nozzle": (generator.NOZZLE_OUTER, generator.NOZZLE_BORE),
        "magnet": (generator.MAGNET_RADIUS, 0.0),
    }[tool.name]
    assert (tool.rim_radius_m, tool.bore_radius_m) == expected

    def parts(text: str) -> dict[str, bytes]:
        root = ET.fromstring(text)
        return {f"{e.tag} {e.get('name')}": ET.tostring(e) for e in root}

    cup, other = parts(URDF.read_text()), parts(text)
    assert cup.keys() == other.keys()
    assert [k for k in cup if cup[k] != other[k]] == ["link hand_suction_link"]


def test_urdf_uses_primitives_only_and_declares_mimic() -> None:
    """No meshes (HSR meshes are CC BY-NC-ND); the torso is declared to follow the arm lift."""
    root = ET.parse(URDF).getroot()
    assert root.findall(".//mesh") == []
    torso = root.find("./joint[@name='torso_lift_joint']")
    assert torso is not None
    mimic = torso.find("mimic")
    assert mimic is not None
    assert mimic.get("joint") == "arm_lift_joint"
    assert float(mimic.get("multiplier", "nan")) == pytest.approx(0.5)


@pytest.mark.parametrize("name", sorted(EXPECTED_JOINTS))
def test_joint_type_axis_limits_and_speed(robot: Robot, name: str) -> None:
    """Every HSR joint exists with the hsrb4s axis, limits and max speed."""
    kind, axis, lower, upper, speed = EXPECTED_JOINTS[name]
    info = robot.joint_info[robot.joint[name]]
    assert info[2] == kind
    assert info[13] == pytest.approx(axis, abs=1e-6)
    assert (info[8], info[9]) == pytest.approx((lower, upper), abs=1e-6)
    assert info[11] == pytest.approx(speed, abs=1e-6)
    assert info[10] > 0, "effort limit must be set so motors can be commanded with force="


def test_base_yaw_is_unbounded_vertical_and_leads_to_base_link(robot: Robot) -> None:
    """The virtual base is x -> y -> yaw, ending at base_link, with the navigation speed limit."""
    info = robot.joint_info[robot.joint["base_yaw_joint"]]
    assert info[2] == p.JOINT_REVOLUTE  # pybullet loads URDF "continuous" as revolute
    assert info[8] > info[9], "continuous joint: pybullet marks no limit with lower > upper"
    assert info[13] == pytest.approx((0, 0, 1))
    assert info[11] == pytest.approx(1.5)
    assert info[12].decode() == "base_link"
    chain = [robot.joint["base_x_joint"], robot.joint["base_y_joint"], info[0]]
    assert [robot.parent[j] for j in chain] == [-1, chain[0], chain[1]]


def test_palm_at_zero_configuration(zero: Robot) -> None:
    """With all joints at zero the palm is where the HSR's is and the arm points up."""
    pos, rot = zero.frame("hand_palm_link")
    assert np.linalg.norm(pos - PALM_AT_ZERO) < 0.01, pos
    assert rot[:, 2] @ np.array([0, 0, 1]) > 0.999, "approach axis should point up at zero"


def test_arm_flex_minus_half_pi_points_arm_forward(robot: Robot) -> None:
    """The -y flex axis means negative arm_flex swings the arm forward, as on the HSR."""
    robot.set_pose({"arm_flex_joint": -math.pi / 2})
    pos, rot = robot.frame("hand_palm_link")
    assert rot[:, 2] @ np.array([1, 0, 0]) > 0.999
    assert pos[0] > 0.6


def test_suction_cup_frame_offset_and_axis(zero: Robot) -> None:
    """The cup rim is a few cm off the palm, points along the approach and leads the fingers."""
    palm, palm_rot = zero.frame("hand_palm_link")
    cup, cup_rot = zero.frame("suction_cup_link")
    offset = palm_rot.T @ (cup - palm)  # in the palm frame
    assert 0.02 <= np.linalg.norm(offset) <= 0.06, offset
    assert 0.02 <= math.hypot(offset[0], offset[1]) <= 0.06, "cup must sit beside the palm centre"
    assert cup_rot[:, 2] @ palm_rot[:, 2] > 0.999, "cup axis along the hand's approach direction"
    # At zero the approach is +z: the rim must be the highest point of the hand so that it, not
    # a fingertip, touches a surface first.
    for name in ("hand_l_finger_link", "hand_r_finger_link", "hand_palm_link"):
        top = p.getAABB(zero.body, zero.link[name], physicsClientId=zero.client)[1][2]
        assert cup[2] > top + 0.005, name


@pytest.mark.parametrize(
    "link", ["hand_palm_link", "hand_l_finger_link", "hand_r_finger_link", "hand_suction_link"]
)
def test_hand_parts_have_collision_shapes(robot: Robot, link: str) -> None:
    """The hand, both fingers and the cup collide, so planning keeps them off the desk."""
    assert robot.has_collision(robot.link[link])


def test_every_body_link_has_mass_and_collision_and_frames_are_massless(robot: Robot) -> None:
    """Links with shapes have positive mass and inertia; pure frames weigh nothing."""
    frames = {
        "base_x_link",
        "base_y_link",
        "base_range_sensor_link",
        "wrist_ft_sensor_frame",
        "hand_camera_frame",
        "suction_cup_link",
        "head_rgbd_sensor_link",
        "head_rgbd_sensor_optical_frame",
    }
    for name, index in robot.link.items():
        mass, _, inertia = p.getDynamicsInfo(robot.body, index, physicsClientId=robot.client)[:3]
        if name in frames:
            assert mass == 0.0 and not robot.has_collision(index), name
        else:
            assert mass > 0 and min(inertia) > 0 and robot.has_collision(index), name


def test_total_and_hand_mass(robot: Robot) -> None:
    """About the HSR's 37 kg in total, with a light hand (payload is only 1.2 kg)."""

    def mass(index: int) -> float:
        return p.getDynamicsInfo(robot.body, index, physicsClientId=robot.client)[0]

    total = sum(mass(i) for i in range(-1, robot.num_joints))
    assert 33.0 <= total <= 41.0, total
    hand = ["hand_palm_link", "hand_l_finger_link", "hand_r_finger_link", "hand_suction_link"]
    assert sum(mass(robot.link[n]) for n in hand) < 0.6


@pytest.mark.parametrize(
    "pose",
    [{}, NEUTRAL, HSR_GO, HSR_GO_LOOKING_DOWN],
    ids=["zero", "neutral", "hsr_go", "hsr_go_looking_down"],
)
def test_no_self_collision(robot: Robot, pose: dict[str, float]) -> None:
    """The resting poses are free, with 1 mm to spare, between all non-adjacent link pairs."""
    robot.set_pose(pose)
    assert robot.self_collisions() == []


def test_self_collision_is_detected(robot: Robot) -> None:
    """The check above can fail: the arm folded down at the lowest lift hits the base."""
    robot.set_pose({"arm_flex_joint": -2.62})
    pairs = {(a, b) for a, b, _ in robot.self_collisions(clearance=0.0)}
    assert ("base_link", "arm_flex_link") in pairs
    # and pybullet's own contact pipeline sees it, i.e. URDF_USE_SELF_COLLISION took effect
    p.performCollisionDetection(physicsClientId=robot.client)
    contacts = p.getContactPoints(robot.body, robot.body, physicsClientId=robot.client)
    assert any(c[8] < 0 for c in contacts)


def test_head_camera_optical_frame(zero: Robot) -> None:
    """The head optical frame looks forward (+x of base), x right, y down, about 1 m high.

    0.752 (torso) + 0.215 (camera above the tilt link) puts it at 0.967 m, so the band
    starts a little below 1.0 m.
    """
    pos, rot = zero.frame("head_rgbd_sensor_optical_frame")
    assert 0.95 <= pos[2] <= 1.10, pos
    assert rot[:, 2] @ np.array([1, 0, 0]) > 0.999, "z forward"
    assert rot[:, 0] @ np.array([0, -1, 0]) > 0.999, "x right"
    assert rot[:, 1] @ np.array([0, 0, -1]) > 0.999, "y down"
    tilt, _ = zero.frame("head_tilt_link")
    body, _ = zero.frame("head_rgbd_sensor_link")
    assert body[2] - tilt[2] == pytest.approx(0.215, abs=0.005)


def test_hand_camera_and_wrist_sensor_frames(zero: Robot) -> None:
    """Hand camera in the palm looking along the approach; F/T frame on the wrist axis."""
    palm, palm_rot = zero.frame("hand_palm_link")
    cam, cam_rot = zero.frame("hand_camera_frame")
    assert np.linalg.norm(cam - palm) < 0.05
    assert cam_rot[:, 2] @ palm_rot[:, 2] > 0.999
    wrist, _ = zero.frame("wrist_roll_link")
    ft, _ = zero.frame("wrist_ft_sensor_frame")
    assert np.linalg.norm((ft - wrist)[:2]) < 1e-6
    assert 0.0 < ft[2] - wrist[2] < 0.1405


def test_holds_a_pose_under_gravity(robot: Robot) -> None:
    """Position motors at the URDF efforts hold the go pose stably for 2 simulated seconds."""
    c = robot.client
    robot.set_pose(HSR_GO_LOOKING_DOWN)
    p.setGravity(0, 0, -9.81, physicsClientId=c)
    movable = [i for i, info in enumerate(robot.joint_info) if info[2] != p.JOINT_FIXED]
    target = [p.getJointState(robot.body, i, physicsClientId=c)[0] for i in movable]
    forces = [robot.joint_info[i][10] for i in movable]
    p.setJointMotorControlArray(
        robot.body,
        movable,
        p.POSITION_CONTROL,
        targetPositions=target,
        forces=forces,
        physicsClientId=c,
    )
    try:
        for _ in range(480):
            p.stepSimulation(physicsClientId=c)
        states = p.getJointStates(robot.body, movable, physicsClientId=c)
        positions = np.array([s[0] for s in states])
        velocities = np.array([s[1] for s in states])
        assert np.all(np.isfinite(positions))
        assert np.max(np.abs(positions - target)) < 0.01
        assert np.max(np.abs(velocities)) < 0.01
    finally:
        p.setJointMotorControlArray(
            robot.body,
            movable,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(movable),
            forces=[0.0] * len(movable),
            physicsClientId=c,
        )
        p.setGravity(0, 0, 0, physicsClientId=c)


def test_the_robot_description_names_what_the_urdf_has():
    """The simulator, the planner and the workers all go by the description's names: every
    one of them is a joint or link of the URDF, and neutral lies within the joint limits."""
    import xml.etree.ElementTree as ET

    from top_app.robot import description as d

    urdf = ET.parse(d.URDF).getroot()
    links = {e.get("name") for e in urdf.iter("link")}
    joints = {e.get("name"): e for e in urdf.iter("joint")}
    named_links = {d.CUP_LINK, d.HEAD_CAMERA_LINK, d.HEAD_OPTICAL_FRAME, d.HAND_CAMERA_FRAME}
    named_links |= {*d.BASE_LINKS, *d.HAND_LINKS, *(n for pair in d.NEVER_TOUCHING for n in pair)}
    assert named_links <= links
    assert {*d.CONTROLLED, d.TORSO} <= joints.keys()
    for name, value in d.NEUTRAL.items():
        limit = joints[name].find("limit")
        assert float(limit.get("lower")) <= value <= float(limit.get("upper")), name
