"""``top scene MISSION.yaml --out DIR``: pictures of a mission's world before running it.

Writes ``head_camera.png`` (what the robot's head camera sees from the start pose: colour
beside the depth the sensor reports, missing depth in black) and ``overview.png`` (the whole
world from above and behind the robot).
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from top_app.commands.paths import output_dir

if TYPE_CHECKING:  # cv2, numpy and the robot types load when a scene is drawn, not at start
    import numpy as np


def depth_colour(depth: np.ndarray, near: float = 0.2, far: float = 3.0) -> np.ndarray:
    """Depth as a colour map (BGR), NaN (no return) in black."""
    import cv2
    import numpy as np

    scaled = np.clip((np.nan_to_num(depth, nan=far) - near) / (far - near), 0, 1)
    image = cv2.applyColorMap((255 * (1 - scaled)).astype(np.uint8), cv2.COLORMAP_TURBO)
    image[np.isnan(depth)] = 0
    return image


def overview_pose(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A camera above and behind the scene's centre, looking at it (optical frame)."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    centre = points.mean(axis=0)
    span = max(float(np.ptp(points[:, 0])), float(np.ptp(points[:, 1])), 1.0)
    eye = centre + np.array([-1.2 * span, -0.9 * span, 1.6 * span])
    forward = (centre - eye) / np.linalg.norm(centre - eye)
    right = np.cross(forward, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    rot = Rotation.from_matrix(np.column_stack([right, down, forward]))
    return eye, rot.as_quat()


def scene(args: argparse.Namespace) -> int:
    import cv2
    import numpy as np

    from top_app.commands.common import check_seed
    from top_app.missions.loader import load_mission
    from top_app.robot.types import CameraInfo
    from top_app.sim.cameras import render
    from top_app.sim.session import start_session

    check_seed(args.seed)
    out = output_dir(args.out, "--out")
    mission = load_mission(args.mission)
    session = start_session(mission, seed=args.seed)
    try:
        out.mkdir(parents=True, exist_ok=True)
        frame = session.robot.head_rgbd()
        head = np.hstack([cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR), depth_colour(frame.depth)])
        cv2.imwrite(str(out / "head_camera.png"), head)
        points = [session.robot.link_pose("base_link").position]
        points += [
            np.array([b.spec.x, b.spec.y, 0.7])
            for b in session.sim.bodies.values()
            if b.kind in ("table", "storage_box")
        ]
        eye, quat = overview_pose(np.array(points))
        info = CameraInfo(960, 720, 700.0, 700.0, 480.0, 360.0, 0.05, 30.0)
        view = render(session.sim.client, info, eye, quat, clip_far=30.0)
        cv2.imwrite(str(out / "overview.png"), cv2.cvtColor(view.rgb, cv2.COLOR_RGB2BGR))
        print(f"wrote {out / 'head_camera.png'} and {out / 'overview.png'}")
    finally:
        session.close()
    return 0
