"""Finding a box by its marker, the head swept round where it is expected; else by its shape.

The storage box of the lay-down and the bins of the bin tasks are both open boxes the robot
knows like CAD models (:class:`StorageBoxModel`): one search serves both. A marker turned away
is not a lost box: the frames of the sweep are also searched for the box's shape in depth.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from actions.thinking import charge_perception
from top_app.perception.box_shape import find_box_by_shape
from top_app.perception.markers import MarkerPose, box_pose_from_marker, detect_markers
from top_app.planning.fixture_model import FixtureModel
from top_app.planning.scene import StorageBoxModel
from top_app.robot.description import HEAD_PAN, HEAD_TILT
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought
from top_app.robot.types import CameraFrame, Pose


def locate_marked(
    robot: Robot, model: StorageBoxModel | FixtureModel, look_at, cancel=None
) -> Pose | None:
    """A box's or a fixture's pose by its marker (None: not seen): what a first scan locates
    while the arm is folded, before the arm over the table hides it."""
    if isinstance(model, FixtureModel):
        found = locate_box(robot, model, look_at, cancel=cancel, by_shape=False,
                           pose_of=model.pose_from_marker)  # type: ignore[arg-type]  # fmt: skip
    else:
        found = locate_box(robot, model, look_at, cancel=cancel)
    return None if found is None else found[0]


SEARCH_PAN_RAD = (0.0, 0.45, -0.45, 0.9, -0.9)  # the head's sweep for the marker
SHAPE_WITHIN_M = 0.8  # a box-shaped cluster this near the expected place is the box


def locate_box(
    robot: Robot,
    box: StorageBoxModel,
    look_at: np.ndarray | None,
    pans: tuple[float, ...] = SEARCH_PAN_RAD,
    cancel: threading.Event | None = None,
    by_shape: bool = True,
    pose_of: Callable[[MarkerPose], Pose] | None = None,
) -> tuple[Pose, CameraFrame, str] | None:
    """The box's pose, the frame it was seen in and how (``marker`` or ``shape``); None if
    neither. ``look_at``: the map point where the box is expected (the head looks there
    first, and a shape counts only within ``SHAPE_WITHIN_M`` of it). ``pose_of``: the pose
    from the marker for a thing whose marker is not on a box's front wall (a fixture's
    model's ``pose_from_marker``)."""
    if look_at is not None:
        robot.gaze_at(np.asarray(look_at, float), cancel=cancel)
    tilt = robot.joint_state()[HEAD_TILT]
    pan0 = robot.joint_state()[HEAD_PAN]
    shaped: tuple[Pose, CameraFrame, str] | None = None
    near = None if look_at is None else np.asarray(look_at, float)[:2]
    for pan in pans:
        if cancel is not None and cancel.is_set():
            return shaped
        if pan:
            robot.move_joints({HEAD_PAN: pan0 + pan, HEAD_TILT: tilt}, cancel=cancel)
        frame = robot.head_rgbd()
        found = detect_markers(frame, box.marker_side_m, ids={box.marker_id})
        charge_perception(robot, Thought.MARKER)
        if found:
            pose = pose_of(found[0]) if pose_of else box_pose_from_marker(found[0], box.size)
            return pose, frame, "marker"
        if shaped is None and by_shape:
            pose = find_box_by_shape(frame, box.size, near, SHAPE_WITHIN_M)
            charge_perception(robot, Thought.BOX_SHAPE)
            shaped = None if pose is None else (pose, frame, "shape")
    return shaped
