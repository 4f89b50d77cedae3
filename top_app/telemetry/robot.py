"""The robot in a recording: its URDF logged once, then one transform per moving joint.

rerun 0.41's URDF loader logs the links' geometry and every joint at zero as static transforms
between named frames (the URDF's link names). Animating the robot means logging, per time, the
parent-to-child transform of each moving joint. Those transforms are computed here with numpy
from the joints ``rr.urdf.UrdfTree`` parsed (about 40 us for all joints, against 1.7 ms through
``UrdfJoint.compute_transform`` one by one), and only for joints that moved since the last call,
so a robot standing still costs nothing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr
from scipy.spatial.transform import Rotation

from top_app.robot.description import BASE_JOINTS, URDF  # the base: three virtual joints
from top_app.telemetry.paths import ROBOT, ROBOT_JOINTS, ROBOT_ROOT, TIMELINE

#: the project's robot
DEFAULT_URDF = URDF
#: a joint whose value changed by less than this since it was last logged is not logged again
EPSILON = 1e-6

_ROTATING = ("revolute", "continuous")


@dataclass(frozen=True)
class JointTransforms:
    """Parent-to-child transforms of some joints, ready for ``Transform3D.columns``."""

    names: tuple[str, ...]
    parents: tuple[str, ...]
    children: tuple[str, ...]
    translations: np.ndarray  # (N, 3)
    quaternions: np.ndarray  # (N, 4) x, y, z, w

    def __len__(self) -> int:
        return len(self.names)


class RobotModel:
    """The moving joints of a URDF and the transforms they give at given joint values."""

    def __init__(self, urdf: Path) -> None:
        urdf = Path(urdf)
        if not urdf.is_file():
            raise FileNotFoundError(f"no robot URDF at {urdf}")
        self.urdf = urdf
        tree = rr.urdf.UrdfTree.from_file_path(urdf)
        self.name: str = tree.name
        self.root: str = tree.root_link().name
        joints = [j for j in tree.joints() if j.joint_type != "fixed"]
        self.names = tuple(j.name for j in joints)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.parents = tuple(j.parent_link for j in joints)
        self.children = tuple(j.child_link for j in joints)
        self._origin_t = np.array([j.origin_xyz for j in joints], dtype=float).reshape(-1, 3)
        rpy = np.array([j.origin_rpy for j in joints], dtype=float).reshape(-1, 3)
        self._origin_r = Rotation.from_euler("xyz", rpy)  # URDF rpy: fixed axes x, y, z
        axes = np.array([j.axis for j in joints], dtype=float).reshape(-1, 3)
        self._axes = axes / np.maximum(np.linalg.norm(axes, axis=1, keepdims=True), 1e-12)
        self._rotating = np.array([j.joint_type in _ROTATING for j in joints], dtype=bool)
        self._prismatic = np.array([j.joint_type == "prismatic" for j in joints], dtype=bool)

    def transforms(self, values: Mapping[str, float]) -> JointTransforms:
        """Transforms of the joints named in ``values`` (names the URDF lacks are ignored)."""
        names = [n for n in values if n in self.index]
        if not names:
            return JointTransforms((), (), (), np.zeros((0, 3)), np.zeros((0, 4)))
        idx = np.array([self.index[n] for n in names], dtype=int)
        q = np.array([float(values[n]) for n in names], dtype=float)
        axes, origin_r = self._axes[idx], self._origin_r[idx]
        slide = axes * (q * self._prismatic[idx])[:, None]
        turn = Rotation.from_rotvec(axes * (q * self._rotating[idx])[:, None])
        translations = self._origin_t[idx] + origin_r.apply(slide)
        quaternions = (origin_r * turn).as_quat()
        return JointTransforms(
            tuple(self.names[i] for i in idx),
            tuple(self.parents[i] for i in idx),
            tuple(self.children[i] for i in idx),
            translations.reshape(-1, 3),
            quaternions.reshape(-1, 4),
        )


class RobotLogger:
    """Logs one robot into one recording: the model once, then the joints that moved."""

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        self._last: dict[str, float] = {}

    def log_model(self, rec: rr.RecordingStream) -> None:
        """Geometry and fixed joints (static), and the root frame tied to ``world/robot``."""
        rec.log_file_from_path(self.model.urdf, entity_path_prefix=ROBOT, static=True)
        rec.log(
            ROBOT_ROOT,
            rr.Transform3D(parent_frame=f"tf#/{ROBOT}", child_frame=self.model.root),
            static=True,
        )

    def changed(self, values: Mapping[str, float]) -> dict[str, float]:
        """The joints of ``values`` that moved since they were last logged (all, at first)."""
        out = {}
        for name, value in values.items():
            if name in self.model.index:
                last = self._last.get(name)
                if last is None or abs(float(value) - last) > EPSILON:
                    out[name] = float(value)
        return out

    def log_joints(
        self, rec: rr.RecordingStream, sim_time: float, values: Mapping[str, float]
    ) -> int:
        """One row per moved joint at ``sim_time``; returns how many were logged."""
        moved = self.changed(values)
        if not moved:
            return 0
        tf = self.model.transforms(moved)
        n = len(tf)
        rec.send_columns(
            ROBOT_JOINTS,
            indexes=[rr.TimeColumn(TIMELINE, duration=np.full(n, sim_time))],
            columns=rr.Transform3D.columns(
                translation=tf.translations,
                quaternion=tf.quaternions,
                parent_frame=list(tf.parents),
                child_frame=list(tf.children),
            ),
        )
        self._last.update(moved)
        return n


def joint_values(
    joint_positions: Mapping[str, float], base: tuple[float, float, float]
) -> dict[str, float]:
    """Joint positions with the base pose (x, y, yaw in the map) as the three base joints."""
    values = {str(k): float(v) for k, v in joint_positions.items()}
    values.update(zip(BASE_JOINTS, (float(b) for b in base), strict=True))
    return values
