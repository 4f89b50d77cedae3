"""Write ``hsr_like.urdf``, an HSR-B-like robot built from primitive shapes only.

Why a generator: every dimension lives in one place, masses are split over shapes by volume and
inertias are computed from the same sizes that draw the shapes, so geometry, collision and
dynamics cannot drift apart. The generated URDF is committed beside this script and a test checks
that it equals this script's output (run ``python models/robot/build_urdf.py`` after an edit).

Kinematics, limits and speeds follow the HSR-B (hsrb4s) description as listed in
``shared/notes/hsr-facts.md``; the real meshes are CC BY-NC-ND and are not used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

URDF_PATH = Path(__file__).with_name("hsr_like.urdf")
#: the same robot with seed 001's small nozzle on the hand in place of the cup
#: (``top_app/robot/tools.py``: a mission's ``tool: nozzle``)
NOZZLE_URDF_PATH = Path(__file__).with_name("hsr_like_nozzle.urdf")
#: and with seed 002's electromagnet (``tool: magnet``)
MAGNET_URDF_PATH = Path(__file__).with_name("hsr_like_magnet.urdf")

Vec3 = tuple[float, float, float]
HALF_PI = math.pi / 2

# Materials: white/gray body, dark hand, black sensors.
MATERIALS: dict[str, tuple[float, float, float, float]] = {
    "white": (0.92, 0.92, 0.92, 1.0),
    "gray": (0.55, 0.56, 0.58, 1.0),
    "dark": (0.16, 0.16, 0.18, 1.0),
    "black": (0.05, 0.05, 0.05, 1.0),
}


@dataclass(frozen=True)
class Box:
    """Axis-aligned box (in its own frame) of full edge lengths ``size``."""

    size: Vec3
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        """Volume, used to split a link's mass over its shapes."""
        return self.size[0] * self.size[1] * self.size[2]

    def unit_inertia(self) -> np.ndarray:
        """Diagonal inertia per kg about the box centre, in the box frame."""
        x, y, z = self.size
        return np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12.0

    def geometry_xml(self) -> str:
        """URDF ``<geometry>`` body."""
        return f'<box size="{_v(self.size)}"/>'


@dataclass(frozen=True)
class Cylinder:
    """Cylinder along its own z axis."""

    radius: float
    length: float
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        """Volume, used to split a link's mass over its shapes."""
        return math.pi * self.radius**2 * self.length

    def unit_inertia(self) -> np.ndarray:
        """Diagonal inertia per kg about the cylinder centre, in the cylinder frame."""
        r, h = self.radius, self.length
        side = (3 * r * r + h * h) / 12.0
        return np.diag([side, side, r * r / 2.0])

    def geometry_xml(self) -> str:
        """URDF ``<geometry>`` body."""
        return f'<cylinder radius="{_f(self.radius)}" length="{_f(self.length)}"/>'


Shape = Box | Cylinder


@dataclass(frozen=True)
class Link:
    """A link: shapes used for both visual and collision, and a total mass (0 for frames)."""

    name: str
    shapes: tuple[Shape, ...] = ()
    mass: float = 0.0
    material: str = "white"
    comment: str = ""


@dataclass(frozen=True)
class Joint:
    """A URDF joint; ``limit`` is (lower, upper) and ignored for fixed/continuous joints."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    axis: Vec3 = (0.0, 0.0, 1.0)
    limit: tuple[float, float] = (0.0, 0.0)
    velocity: float = 0.0
    effort: float = 0.0
    mimic: tuple[str, float] | None = None
    comment: str = ""


@dataclass
class Robot:
    """Ordered links and joints; order is kept so the output is byte-for-byte reproducible."""

    name: str
    links: list[Link] = field(default_factory=list)
    joints: list[Joint] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# Dimensions (metres). Joint origins are the HSR-B ones; shapes are chosen around them so that
# non-adjacent links are apart at the zero and neutral poses.
# ---------------------------------------------------------------------------------------------
BASE_RADIUS = 0.21
BASE_BOTTOM, BASE_TOP = 0.01, 0.29  # ground clearance so the body never rubs a floor plane
COLUMN_X = (-0.12, 0.07)  # fixed torso column on the base, behind the arm carriage
COLUMN_TOP = 0.70
ARM_LIFT_Z = 0.340
TORSO_LIFT_Z = 0.752
SHOULDER = (0.141, 0.078, 0.0)
ARM_ROLL = (0.005, 0.0, 0.345)
PALM = (0.012, 0.0, 0.1405)  # hand_palm_link from wrist_roll_link, along the wrist axis
FINGER_Y = 0.015  # finger centres at +-FINGER_Y in the palm frame
FINGER_SIZE = (0.02, 0.01, 0.04)  # x, y (thickness), z (length along approach)
CUP_RADIUS, CUP_LENGTH = 0.009, 0.020
CUP_Y = FINGER_Y + FINGER_SIZE[1] / 2 + CUP_RADIUS  # touching the finger's outer face
CUP_RIM_Z = FINGER_SIZE[2] + 0.010  # the rim stands 1 cm beyond the fingertips
# The nozzle: a tube at the cup's place, its lip where the cup's rim is (the same kinematics),
# the cup's body behind it. Its bore is deeper than a pushpin's 8 mm needle, which it takes.
NOZZLE_OUTER, NOZZLE_BORE, NOZZLE_LENGTH = 0.0035, 0.002, 0.012
NOZZLE_WALLS = 8  # the tube's wall as flat boards around the bore (primitive shapes only)
# The electromagnet of seed 002 (25 mm across, 20 mm long) in the cup's place, its face where
# the cup's rim is: its axis stays the cup's (the same kinematics), so it reaches 3.5 mm into
# the finger beside it, the two one rigid hand that nothing checks against each other.
MAGNET_RADIUS = 0.0125
HEAD_CAMERA = (0.026, 0.0, 0.215)  # head_rgbd_sensor_link from head_tilt_link

# Optical frame from a body frame (x forward, z up): z forward, x right, y down.
OPTICAL_RPY: Vec3 = (-HALF_PI, 0.0, -HALF_PI)


def _f(x: float) -> str:
    """Format a number compactly and reproducibly (rounding noise of sums that cancel, below a
    nanometre, is zero: its last digits differ between maths libraries)."""
    s = f"{0.0 if abs(x) < 1e-12 else x:.7g}"
    return "0" if s in ("-0", "0") else s


def _v(v: Vec3) -> str:
    """Format a 3-vector."""
    return " ".join(_f(x) for x in v)


def _rotation(rpy: Vec3) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw to a rotation matrix (R = Rz(y) Ry(p) Rx(r))."""
    r, p, y = rpy
    cr, sr = math.cos(r), math.sin(r)
    cp, sp = math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def mass_properties(link: Link) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass and inertia tensor (about the COM, link axes) of a uniform-density link.

    The mass is split over the shapes by volume; each shape's inertia is rotated into the link
    frame and moved to the common COM with the parallel-axis theorem.
    """
    volumes = np.array([s.volume() for s in link.shapes])
    masses = link.mass * volumes / volumes.sum()
    centres = np.array([s.xyz for s in link.shapes], dtype=float)
    com = (masses[:, None] * centres).sum(axis=0) / link.mass
    inertia = np.zeros((3, 3))
    for shape, m, c in zip(link.shapes, masses, centres, strict=True):
        rot = _rotation(shape.rpy)
        inertia += m * rot @ shape.unit_inertia() @ rot.T
        d = c - com
        inertia += m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return com, inertia


def _tool_shapes(tool: str) -> tuple[tuple[Shape, ...], str]:
    """The shapes of ``hand_suction_link`` (centred on the cup's body) and their comment."""
    if tool == "suction":
        cup = Cylinder(CUP_RADIUS, CUP_LENGTH)
        return (cup,), "suction cup body on the outside of the left finger"
    if tool == "magnet":
        magnet = Cylinder(MAGNET_RADIUS, CUP_LENGTH)
        return (magnet,), "electromagnet (seed 002) on the outside of the left finger"
    if tool != "nozzle":
        raise ValueError(f"unknown tool {tool!r}")
    body = CUP_LENGTH - NOZZLE_LENGTH
    centre = CUP_LENGTH / 2 - NOZZLE_LENGTH / 2  # the tube's middle, its end at the lip
    thickness = NOZZLE_OUTER - NOZZLE_BORE
    width = 2 * NOZZLE_OUTER * math.tan(math.pi / NOZZLE_WALLS)  # the outer polygon's side
    walls = []
    for k in range(NOZZLE_WALLS):
        a = 2 * math.pi * k / NOZZLE_WALLS
        r = NOZZLE_BORE + thickness / 2
        at = (r * math.cos(a), r * math.sin(a), centre)
        walls.append(Box((thickness, width, NOZZLE_LENGTH), at, (0.0, 0.0, a)))
    shapes = (Cylinder(CUP_RADIUS, body, (0.0, 0.0, -CUP_LENGTH / 2 + body / 2)), *walls)
    return shapes, "small-nozzle vacuum tool (seed 001) on the outside of the left finger"


def build_robot(tool: str = "suction") -> Robot:
    """The HSR-like robot: virtual holonomic base, lift, 5-DOF arm, hand with cup (or nozzle,
    or magnet),
    pan-tilt head."""
    tool_shapes, tool_comment = _tool_shapes(tool)
    y_axis_cyl = (HALF_PI, 0.0, 0.0)  # rotates a cylinder's axis onto the link's y axis
    links = [
        Link("base_footprint_root", comment="odom-fixed root of the virtual holonomic base"),
        Link("base_x_link", comment="virtual"),
        Link("base_y_link", comment="virtual"),
        Link(
            "base_link",
            (
                Cylinder(BASE_RADIUS, BASE_TOP - BASE_BOTTOM, (0, 0, (BASE_TOP + BASE_BOTTOM) / 2)),
                Box(
                    (COLUMN_X[1] - COLUMN_X[0], 0.22, COLUMN_TOP - BASE_TOP),
                    ((COLUMN_X[0] + COLUMN_X[1]) / 2, 0.0, (COLUMN_TOP + BASE_TOP) / 2),
                ),
                Cylinder(0.03, 0.05, (0.20, 0.0, 0.1844)),  # laser range sensor bump
            ),
            mass=25.0,
            comment="mobile base (drive unit) with the fixed torso column; frame on the floor",
        ),
        Link("base_range_sensor_link", comment="laser scanner frame (frame only)"),
        Link(
            "arm_lift_link",
            (Box((0.05, 0.16, 0.08), (0.095, 0.04, 0.0)),),
            mass=1.5,
            material="gray",
            comment="carriage sliding up the column, carries the shoulder",
        ),
        Link(
            "arm_flex_link",
            (
                Cylinder(0.04, 0.09, (0, 0, 0), y_axis_cyl),
                Box((0.08, 0.08, 0.16), (0.0, 0.0, 0.08)),
            ),
            mass=2.0,
            comment="shoulder and upper arm; vertical at arm_flex = 0",
        ),
        Link(
            "arm_roll_link",
            (Cylinder(0.04, 0.135, (0, 0, -0.1225)),),
            mass=1.2,
            comment="forearm; its frame is at the wrist, the body hangs below it",
        ),
        Link(
            "wrist_flex_link",
            (Cylinder(0.04, 0.08, (0, 0, 0), y_axis_cyl),),
            mass=0.3,
            material="gray",
        ),
        Link(
            "wrist_roll_link",
            (Cylinder(0.035, 0.045, (0, 0, 0.0675)),),
            mass=0.3,
            material="dark",
        ),
        Link("wrist_ft_sensor_frame", comment="force/torque sensor frame (frame only)"),
        Link(
            "hand_palm_link",
            (Box((0.06, 0.08, 0.05), (0, 0, -0.025)),),
            mass=0.3,
            material="dark",
            comment="frame at the palm face centre, z = approach direction",
        ),
        Link("hand_camera_frame", comment="hand camera, optical convention (z forward)"),
        Link(
            "hand_l_finger_link",
            (Box(FINGER_SIZE, (0, 0, FINGER_SIZE[2] / 2)),),
            mass=0.04,
            material="dark",
        ),
        Link(
            "hand_r_finger_link",
            (Box(FINGER_SIZE, (0, 0, FINGER_SIZE[2] / 2)),),
            mass=0.04,
            material="dark",
        ),
        Link(
            "hand_suction_link",
            tool_shapes,
            mass=0.02,
            material="black",
            comment=tool_comment,
        ),
        Link("suction_cup_link", comment="cup rim centre, z out of the cup along its axis"),
        Link(
            "torso_lift_link",
            (
                Box((0.16, 0.20, 0.04), (-0.04, 0.0, -0.02)),
                Box((0.12, 0.16, 0.35), (-0.04, 0.0, -0.215)),  # stem inside the column
            ),
            mass=3.3,
            comment="upper torso / neck, rises at half the arm lift",
        ),
        Link(
            "head_pan_link",
            (Cylinder(0.04, 0.02, (0, 0, 0.01)),),
            mass=0.5,
            material="gray",
        ),
        Link(
            "head_tilt_link",
            (
                Box((0.12, 0.20, 0.22), (-0.04, 0.0, 0.14)),
                Box((0.005, 0.18, 0.03), (0.0225, 0.0, HEAD_CAMERA[2])),  # RGB-D camera face
            ),
            mass=2.5,
            comment="head; tilt axis at its bottom",
        ),
        Link("head_rgbd_sensor_link", comment="RGB-D camera body frame (x forward, z up)"),
        Link("head_rgbd_sensor_optical_frame", comment="optical: z forward, x right, y down"),
    ]
    joints = [
        Joint(
            "base_x_joint",
            "prismatic",
            "base_footprint_root",
            "base_x_link",
            axis=(1, 0, 0),
            limit=(-10.0, 10.0),
            velocity=0.3,
            effort=200.0,
            comment="virtual holonomic base: x, y, yaw in the odom frame",
        ),
        Joint(
            "base_y_joint",
            "prismatic",
            "base_x_link",
            "base_y_link",
            axis=(0, 1, 0),
            limit=(-10.0, 10.0),
            velocity=0.3,
            effort=200.0,
        ),
        Joint(
            "base_yaw_joint",
            "continuous",
            "base_y_link",
            "base_link",
            velocity=1.5,
            effort=100.0,
        ),
        Joint(
            "base_range_sensor_joint",
            "fixed",
            "base_link",
            "base_range_sensor_link",
            xyz=(0.20, 0.0, 0.1844),
        ),
        Joint(
            "arm_lift_joint",
            "prismatic",
            "base_link",
            "arm_lift_link",
            xyz=(0, 0, ARM_LIFT_Z),
            limit=(0.0, 0.69),
            velocity=0.2,
            effort=300.0,
        ),
        Joint(
            "arm_flex_joint",
            "revolute",
            "arm_lift_link",
            "arm_flex_link",
            xyz=SHOULDER,
            axis=(0, -1, 0),
            limit=(-2.62, 0.0),
            velocity=1.2,
            effort=40.0,
        ),
        Joint(
            "arm_roll_joint",
            "revolute",
            "arm_flex_link",
            "arm_roll_link",
            xyz=ARM_ROLL,
            limit=(-2.09, 3.84),
            velocity=2.0,
            effort=10.0,
        ),
        Joint(
            "wrist_flex_joint",
            "revolute",
            "arm_roll_link",
            "wrist_flex_link",
            axis=(0, -1, 0),
            limit=(-1.92, 1.22),
            velocity=1.5,
            effort=10.0,
        ),
        Joint(
            "wrist_roll_joint",
            "revolute",
            "wrist_flex_link",
            "wrist_roll_link",
            limit=(-1.92, 3.67),
            velocity=1.5,
            effort=10.0,
        ),
        Joint(
            "wrist_ft_sensor_frame_joint",
            "fixed",
            "wrist_roll_link",
            "wrist_ft_sensor_frame",
            xyz=(0, 0, 0.09),
        ),
        Joint(
            "hand_palm_joint",
            "fixed",
            "wrist_roll_link",
            "hand_palm_link",
            xyz=PALM,
            rpy=(0, 0, math.pi),
        ),
        Joint(
            "hand_camera_frame_joint",
            "fixed",
            "hand_palm_link",
            "hand_camera_frame",
            xyz=(0.02, 0.0, 0.0),
        ),
        Joint(
            "hand_l_finger_joint",
            "fixed",
            "hand_palm_link",
            "hand_l_finger_link",
            xyz=(0, FINGER_Y, 0),
            comment="fingers are fixed: TOP grasps by suction only",
        ),
        Joint(
            "hand_r_finger_joint",
            "fixed",
            "hand_palm_link",
            "hand_r_finger_link",
            xyz=(0, -FINGER_Y, 0),
        ),
        Joint(
            "hand_suction_joint",
            "fixed",
            "hand_l_finger_link",
            "hand_suction_link",
            xyz=(0, CUP_Y - FINGER_Y, CUP_RIM_Z - CUP_LENGTH / 2),
        ),
        Joint(
            "suction_cup_joint",
            "fixed",
            "hand_suction_link",
            "suction_cup_link",
            xyz=(0, 0, CUP_LENGTH / 2),
        ),
        Joint(
            "torso_lift_joint",
            "prismatic",
            "base_link",
            "torso_lift_link",
            xyz=(0, 0, TORSO_LIFT_Z),
            limit=(0.0, 0.345),
            velocity=0.1,
            effort=300.0,
            mimic=("arm_lift_joint", 0.5),
            comment=(
                "follows 0.5 x arm_lift_joint. pybullet ignores <mimic>: the robot interface "
                "must command this joint itself"
            ),
        ),
        Joint(
            "head_pan_joint",
            "revolute",
            "torso_lift_link",
            "head_pan_link",
            limit=(-3.84, 1.75),
            velocity=1.0,
            effort=10.0,
        ),
        Joint(
            "head_tilt_joint",
            "revolute",
            "head_pan_link",
            "head_tilt_link",
            xyz=(0.02, 0, 0),
            axis=(0, -1, 0),
            limit=(-1.57, 0.52),
            velocity=1.0,
            effort=10.0,
        ),
        Joint(
            "head_rgbd_sensor_joint",
            "fixed",
            "head_tilt_link",
            "head_rgbd_sensor_link",
            xyz=HEAD_CAMERA,
        ),
        Joint(
            "head_rgbd_sensor_optical_joint",
            "fixed",
            "head_rgbd_sensor_link",
            "head_rgbd_sensor_optical_frame",
            rpy=OPTICAL_RPY,
        ),
    ]
    return Robot("hsr_like", links, joints)


def _link_xml(link: Link) -> list[str]:
    """URDF lines for one link: inertial, then a visual and a collision per shape."""
    out = []
    if link.comment:
        out.append(f"  <!-- {link.comment} -->")
    if not link.shapes:
        # An explicit zero mass: without <inertial> pybullet gives a link 1 kg and unit inertia.
        out += [
            f'  <link name="{link.name}">',
            "    <inertial>",
            '      <mass value="0"/>',
            '      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>',
            "    </inertial>",
            "  </link>",
        ]
        return out
    com, inertia = mass_properties(link)
    # pybullet reads only the diagonal; off-diagonal terms of these near-symmetric links are
    # small and dropped.
    ixx, iyy, izz = (float(inertia[i, i]) for i in range(3))
    out += [
        f'  <link name="{link.name}">',
        "    <inertial>",
        f'      <origin xyz="{_v(tuple(com))}" rpy="0 0 0"/>',
        f'      <mass value="{_f(link.mass)}"/>',
        f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>',
        "    </inertial>",
    ]
    for shape in link.shapes:
        origin = f'<origin xyz="{_v(shape.xyz)}" rpy="{_v(shape.rpy)}"/>'
        geometry = f"<geometry>{shape.geometry_xml()}</geometry>"
        out += [
            "    <visual>",
            f"      {origin}",
            f"      {geometry}",
            f'      <material name="{link.material}"/>',
            "    </visual>",
            "    <collision>",
            f"      {origin}",
            f"      {geometry}",
            "    </collision>",
        ]
    out.append("  </link>")
    return out


def _joint_xml(joint: Joint) -> list[str]:
    """URDF lines for one joint."""
    out = []
    if joint.comment:
        out.append(f"  <!-- {joint.comment} -->")
    out += [
        f'  <joint name="{joint.name}" type="{joint.kind}">',
        f'    <parent link="{joint.parent}"/>',
        f'    <child link="{joint.child}"/>',
        f'    <origin xyz="{_v(joint.xyz)}" rpy="{_v(joint.rpy)}"/>',
    ]
    if joint.kind != "fixed":
        out.append(f'    <axis xyz="{_v(joint.axis)}"/>')
    if joint.kind in ("prismatic", "revolute"):
        lo, hi = joint.limit
        out.append(
            f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" '
            f'effort="{_f(joint.effort)}" velocity="{_f(joint.velocity)}"/>'
        )
    elif joint.kind == "continuous":
        out.append(f'    <limit effort="{_f(joint.effort)}" velocity="{_f(joint.velocity)}"/>')
    if joint.mimic is not None:
        master, multiplier = joint.mimic
        out.append(f'    <mimic joint="{master}" multiplier="{_f(multiplier)}" offset="0"/>')
    out.append("  </joint>")
    return out


def build_urdf(tool: str = "suction") -> str:
    """The complete URDF text, with ``tool`` on the hand."""
    robot = build_robot(tool)
    lines = [
        '<?xml version="1.0"?>',
        "<!-- GENERATED by models/robot/build_urdf.py: edit that script, not this file. -->",
        "<!-- HSR-B-like robot from primitive shapes; kinematics and limits of hsrb4s. -->",
        f'<robot name="{robot.name}">',
    ]
    for name, rgba in MATERIALS.items():
        color = " ".join(_f(c) for c in rgba)
        lines.append(f'  <material name="{name}"><color rgba="{color}"/></material>')
    for link in robot.links:
        lines += _link_xml(link)
    for joint in robot.joints:
        lines += _joint_xml(joint)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def main() -> None:
    """Regenerate the committed URDFs."""
    tools = (("suction", URDF_PATH), ("nozzle", NOZZLE_URDF_PATH), ("magnet", MAGNET_URDF_PATH))
    for tool, path in tools:
        path.write_text(build_urdf(tool))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
