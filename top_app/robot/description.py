"""The robot's description: one place for its joints, links, cup and carrying pose.

The simulator loads the body, the planner builds its collision model and the workers command
joints and read links, all by these names; a real HSR behind the same interface is described
by the same module (its URDF path aside). Numbers that come from the URDF itself (limits,
geometry) are read from it where they are needed, not restated here.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import MappingProxyType

URDF = Path(__file__).resolve().parents[2] / "models" / "robot" / "hsr_like.urdf"

# -- joints --------------------------------------------------------------------------------------
BASE_X, BASE_Y, BASE_YAW = "base_x_joint", "base_y_joint", "base_yaw_joint"
ARM_LIFT, ARM_FLEX, ARM_ROLL = "arm_lift_joint", "arm_flex_joint", "arm_roll_joint"
WRIST_FLEX, WRIST_ROLL = "wrist_flex_joint", "wrist_roll_joint"
HEAD_PAN, HEAD_TILT = "head_pan_joint", "head_tilt_joint"
#: the base's three virtual joints (the omnidirectional base as x, y and yaw)
BASE_JOINTS: tuple[str, ...] = (BASE_X, BASE_Y, BASE_YAW)
ARM_JOINTS: tuple[str, ...] = (ARM_LIFT, ARM_FLEX, ARM_ROLL, WRIST_FLEX, WRIST_ROLL)
HEAD_JOINTS: tuple[str, ...] = (HEAD_PAN, HEAD_TILT)
#: every controlled joint, in the one order used everywhere: base, arm, head
CONTROLLED: tuple[str, ...] = (*BASE_JOINTS, *ARM_JOINTS, *HEAD_JOINTS)
#: the joints the planner moves (base and arm); the head is held where it is
MOVING: tuple[str, ...] = (*BASE_JOINTS, *ARM_JOINTS)
#: the torso rises with the arm lift at half its travel (the HSR's telescopic mast)
TORSO, MIMIC_OF, MIMIC_RATIO = "torso_lift_joint", ARM_LIFT, 0.5

# -- links ---------------------------------------------------------------------------------------
CUP_LINK = "suction_cup_link"
HEAD_CAMERA_LINK = "head_rgbd_sensor_link"
HEAD_OPTICAL_FRAME = "head_rgbd_sensor_optical_frame"
HAND_CAMERA_FRAME = "hand_camera_frame"
BASE_LINK = "base_link"  # the base's body
#: the mobile base's links below the torso (a base may reach under a table's top; the torso not)
BASE_LINKS: tuple[str, ...] = (BASE_LINK, "base_range_sensor_link")
#: the links at the cup's end that may touch the surface it descends onto (the arm may not)
HAND_LINKS: tuple[str, ...] = (
    "wrist_roll_link",
    "wrist_ft_sensor_frame",
    "hand_palm_link",
    HAND_CAMERA_FRAME,
    "hand_l_finger_link",
    "hand_r_finger_link",
    "hand_suction_link",
    CUP_LINK,
)
#: link pairs that cannot meet on the robot although their boxes in the model do: the head
#: tilted all the way down (-1.2 rad looks at a storage box by the base) swings the model's
#: head box into the torso's top plate, which the real head's shape clears (MoveIt's SRDF
#: lists such pairs as "disable_collisions")
NEVER_TOUCHING: frozenset[frozenset[str]] = frozenset(
    {frozenset(("torso_lift_link", "head_tilt_link"))}
)

# -- poses ---------------------------------------------------------------------------------------
#: the empty-handed pose of the arm (the HSR's "neutral": arm up, the hand folded across the
#: body beside it, the cup's face turned sideways)
NEUTRAL_ARM = MappingProxyType(
    {ARM_LIFT: 0.0, ARM_FLEX: 0.0, ARM_ROLL: -1.57, WRIST_FLEX: -1.57, WRIST_ROLL: 0.0}
)
NEUTRAL_HEAD = MappingProxyType({HEAD_PAN: 0.0, HEAD_TILT: 0.0})
#: the carrying (transport) pose before the wrist is turned for what the cup holds
#: (:mod:`top_app.planning.carry`): the arm leaning forward and down as far as it goes, the hand
#: pointing down beside the base's front, the cup's face down and 0.3 m over the floor. A cup
#: whose face stands upright (neutral) peels the load's weight off through its thickness; one
#: facing down only pulls, and the fold out of a pick keeps the face down all the way
TRANSPORT_ARM = MappingProxyType(
    {ARM_LIFT: 0.45, ARM_FLEX: -2.6, ARM_ROLL: 0.0, WRIST_FLEX: 2.6 - math.pi, WRIST_ROLL: 0.0}
)
#: the whole robot at neutral (arm folded, head level), as it starts
NEUTRAL = MappingProxyType({**NEUTRAL_ARM, **NEUTRAL_HEAD})
