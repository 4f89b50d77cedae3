"""A look that refreshes the planning scene keeps what an earlier frame saw where the new
frame saw no free space (out of its view): the fold's look just ahead of the base must not
forget a bottle the find's frame showed beside the target. What it sees free is gone."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.obstacles import VoxelMap
from top_app.perception.scene import PerceivedScene
from top_app.planning.scene import PlanningScene
from top_app.robot.types import CameraFrame, CameraInfo, Pose


def _column(x: float, y: float) -> np.ndarray:
    """Points of a bottle-like column (0.3-1.4 m high, 4 cm across) at (x, y)."""
    a = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    z = np.arange(0.3, 1.4, 0.02)
    return np.array([[x + 0.02 * np.cos(t), y + 0.02 * np.sin(t), h] for t in a for h in z])


def _looking_ahead() -> CameraFrame:
    """A camera 1 m up at the origin looking along +x, seeing a wall 3 m away everywhere."""
    info = CameraInfo(64, 48, 50.0, 52.0, 31.5, 23.5, 0.2, 5.0)
    to_map = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # columns: x, y, z
    pose = Pose(np.array([0.0, 0.0, 1.0]), Rotation.from_matrix(to_map).as_quat())
    depth = np.full((48, 64), 3.0, np.float32)
    return CameraFrame(np.zeros((48, 64, 3), np.uint8), depth, info, pose, 0.0)


def _near(scene: PlanningScene, x: float, y: float, z: tuple[float, float]) -> int:
    c = scene.seen_voxels.centres()
    at = np.linalg.norm(c[:, :2] - (x, y), axis=1) < 0.05
    return int((at & (c[:, 2] > z[0]) & (c[:, 2] < z[1])).sum())


def _refresh(keep_unseen: bool) -> PlanningScene:
    scene = PlanningScene()
    before = VoxelMap.from_points(np.vstack([_column(0.5, 0.8), _column(1.0, 0.0)]))
    scene.update(PerceivedScene(None, before, 0.0, seen=before))
    nothing = VoxelMap(np.zeros(0, np.int64), before.voxel)
    scene.update(
        PerceivedScene(None, nothing, 1.0, _looking_ahead(), nothing), keep_unseen=keep_unseen
    )
    return scene


def test_what_the_new_frame_did_not_see_stays_and_what_it_saw_free_goes():
    scene = _refresh(keep_unseen=True)
    try:
        assert _near(scene, 0.5, 0.8, (0.3, 1.4)) > 0  # 58 degrees aside: out of view
        assert _near(scene, 1.0, 0.0, (0.7, 1.3)) == 0  # straight ahead, the wall behind it
        assert _near(scene, 1.0, 0.0, (0.3, 0.45)) > 0  # below the view's lower edge
    finally:
        scene.close()


def test_without_it_a_look_replaces_the_voxels():
    scene = _refresh(keep_unseen=False)
    try:
        assert _near(scene, 0.5, 0.8, (0.3, 1.4)) == 0
    finally:
        scene.close()
