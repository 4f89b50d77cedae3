"""A drive whose goal stands in the unseen space behind what was seen clears that space round
its ends only: the unseen back of a person beside the way stays in the planning scene."""

from __future__ import annotations

import numpy as np

from top_app.perception.obstacles import VoxelMap
from top_app.perception.scene import PerceivedScene
from top_app.planning.scene import PlanningScene
from top_app.robot.description import CONTROLLED, NEUTRAL


def _column(x: float, y: float, radius: float) -> np.ndarray:
    """Points of an upright column (0.1-1.5 m high) at (x, y)."""
    a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    z = np.arange(0.1, 1.5, 0.05)
    ring = np.column_stack([x + radius * np.cos(a), y + radius * np.sin(a)])
    return np.array([[px, py, pz] for px, py in ring for pz in z])


def test_the_hidden_space_is_cleared_round_the_ends_and_kept_elsewhere():
    person = _column(1.0, -0.8, 0.15)  # its back, unseen
    behind_box = _column(2.3, -0.6, 0.1)  # beyond the box, where the drop point is
    hidden = VoxelMap.from_points(np.vstack([person, behind_box]))
    seen = VoxelMap.from_points(_column(1.0, -0.6, 0.05))  # its front
    scene = PlanningScene()
    try:
        scene.update(PerceivedScene(None, seen.merge(hidden), 0.0, seen=seen))
        q = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
        at_drop, at_person = q.copy(), q.copy()
        at_drop[:2] = (2.3, -0.6)
        at_person[:2] = (1.0, -0.85)
        goal = at_drop.copy()
        assert scene.world.in_collision(at_drop) and scene.world.in_collision(at_person)
        with scene.hidden_cleared([goal], 0.35):
            assert not scene.world.in_collision(at_drop)
            assert any(c.other == "voxels_hidden" for c in scene.world.contacts(at_person))
        assert scene.world.in_collision(at_drop)  # as it was after
        with scene.hidden_cleared([], 0.35):
            assert scene.world.in_collision(at_drop)
    finally:
        scene.close()
