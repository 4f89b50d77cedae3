"""A texture-less flat metal workpiece whose front and back look alike but differ in shape.

Seed 001's experiment D places metal workpieces in a required pose; their two sides look the
same in an image, so only the shape tells front from back. TOP's catalog has no such object;
this registration-side model (a plate with an off-centre boss on its front) is what the
mismatch filter is tested on. It is not in the simulator's catalog: a test that needs it in a
scene builds it from ``WORKPIECE_BOXES`` (two box shapes in one pybullet body).

Frame: origin at the plate's centre, ``+z`` the front (the boss side). The boss is off centre
along x, so the half turn about z is not a symmetry either.
"""

from __future__ import annotations

from top_app.perception.registration.model_cloud import SPACING_M, Box, ModelCloud, boxes_cloud

PLATE = Box((0.080, 0.050, 0.006))
BOSS = Box((0.030, 0.030, 0.008), (0.018, 0.0, 0.003 + 0.004))
WORKPIECE_BOXES = (PLATE, BOSS)


def workpiece_cloud(spacing: float = SPACING_M) -> ModelCloud:
    """The workpiece's surface: the plate less what the boss covers, and the boss."""
    return boxes_cloud("workpiece", WORKPIECE_BOXES, spacing, sides_differ=True)
