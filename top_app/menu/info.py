"""INFO: what the robot knows about itself and the session, as its sensors report it.

Everything here comes from the robot interface and the menu's own records (the last find, the
last outcome), never from simulator truth, so it reads the same on a real robot.
"""

from __future__ import annotations

import math

from top_app.menu.session import MenuSession


def info_lines(s: MenuSession) -> list[str]:
    robot = s.robot
    pose = robot.base_pose()
    joints = robot.joint_state()
    names = (*robot.ARM_JOINTS, *robot.HEAD_JOINTS)
    reading = robot.suction()
    lines = [
        "INFO",
        f"  robot time: {robot.now():.2f} s",
        f"  base pose: x={_n(pose.x)} m  y={_n(pose.y)} m  yaw={_n(math.degrees(pose.yaw), 1)} deg",
        "  joints: " + "  ".join(f"{n.removesuffix('_joint')}={_n(joints[n])}" for n in names),
        f"  suction: commanded {'on' if reading.commanded else 'off'}, "
        f"pressure sensor {'true' if reading.sucked else 'false'}, vacuum {reading.vacuum:.2f}",
        f"  map: {s.draft.summary()}",
        f"  task: target {s.task.target}, after pick {s.task.then}",
        *find_lines(s),
        f"  last outcome: {s.last_outcome or 'none yet'}",
    ]
    return lines


def _n(value: float, digits: int = 3) -> str:
    """A number rounded for reading, without the "-0.000" of sensor noise around zero."""
    return f"{round(value, digits) + 0.0:.{digits}f}"


def find_lines(s: MenuSession) -> list[str]:
    """The last find: what each look saw, and the chosen object's estimate."""
    find = s.task.get("find")
    if find is None:
        return ["  last detections: none (no FIND_OBJECT yet)"]
    looks = "; ".join(
        f"look {fb['look']}: "
        + (
            "dropped frame"
            if fb.get("dropped_frame")
            else ", ".join(fb.get("seen", [])) or "nothing"
        )
        for fb in s.last_looks
    )
    lines = [f"  last detections: {looks or 'none recorded'}"]
    lines.append("  last find: " + describe_find(find))
    return lines


def describe_find(find) -> str:
    if not find.found or find.estimate is None:
        seen = f" (saw {', '.join(find.instead)})" if find.instead else ""
        return f"{find.label} not found after {find.looks} look(s){seen}"
    est = find.estimate
    x, y, z = (float(v) for v in est.position)
    score = find.detection.score if find.detection is not None else est.score
    return (
        f"found {find.label} at x={x:.3f} y={y:.3f} z={z:.3f} m, yaw "
        f"{math.degrees(est.yaw):.1f} deg (score {score:.2f}, {est.method}, "
        f"{find.looks} look(s))"
    )
