"""Model-based pose registration for bin picking (seed 001's CAD-based pose estimation).

How a caller uses it, per blob the bin pipeline found (as ``perception.bin.model_pose`` does):

1. ``model = model_of(t.name, t.shape, t.size_m)`` for the catalog type ``t`` of the class
   the detector claims (or ``workpiece_cloud()``); build it once per class, it does not
   depend on the scene.
2. ``observed``: the blob's points cut from the bin cloud, (N, 3) in the bin or map frame
   (z up); the registration works in whatever frame they are given in.
3. ``starts = hypotheses(top_point, normal, yaw, model)``: ``top_point`` the blob's centroid
   on its top face's plane, ``normal`` that plane's normal, ``yaw`` the blob's top-face
   angle (``Blob.angle``), all in the same frame.
4. ``reg = register(observed, model, starts, towards_camera)``: ``towards_camera`` the unit
   direction from the blob to the camera in that frame (camera position minus centroid).
   ``reg.pose`` is the 4x4 model-to-frame pose.
5. ``verdict = accept(reg, claimed_front_up)``: use ``reg.pose`` only where
   ``verdict.accepted``; otherwise log ``verdict.reason``.
"""

from top_app.perception.registration.align import Registration, Trial, register
from top_app.perception.registration.hypotheses import front_up, hypotheses
from top_app.perception.registration.mismatch import Verdict, accept
from top_app.perception.registration.model_cloud import (
    Box,
    ModelCloud,
    box_cloud,
    boxes_cloud,
    cylinder_cloud,
    model_of,
    visible,
)
from top_app.perception.registration.workpiece import WORKPIECE_BOXES, workpiece_cloud

__all__ = [
    "WORKPIECE_BOXES",
    "Box",
    "ModelCloud",
    "Registration",
    "Trial",
    "Verdict",
    "accept",
    "box_cloud",
    "boxes_cloud",
    "cylinder_cloud",
    "front_up",
    "hypotheses",
    "model_of",
    "register",
    "visible",
    "workpiece_cloud",
]
