"""ArUco markers in the head camera image, and the storage box they are printed on.

The robot knows the storage box's marker (its dictionary and the printed edge length) the way
it knows its map; where the box stands it finds out by looking. A marker's pose comes from its
four corners by ``cv2.solvePnP`` with ``SOLVEPNP_IPPE_SQUARE`` (OpenCV 5 dropped
``estimatePoseSingleMarkers``) and the camera intrinsics, then through the camera pose into
the map frame. Where the frame has depth, the marker's position is then taken from the depth
inside it: a 12 cm marker a metre away spans some 60 pixels, so half a pixel of corner error
moves the PnP range by a centimetre, while a plane fitted to a thousand depth pixels on the
marker fixes the range to a few millimetres (the rotation stays PnP's).

Marker frame (what IPPE_SQUARE's object points define): origin at the centre of the black
square, x to the marker's right, y to its top (as the printed image is read), z out of the
printed face towards the viewer. The detector's corners are top-left, top-right,
bottom-right, bottom-left, i.e. (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.pointcloud import points_in_camera
from top_app.robot.types import CameraFrame, Pose

#: outward normal of each wall in the box frame (x forward/back, y left/right)
WALLS = {
    "front": np.array([-1.0, 0.0, 0.0]),
    "back": np.array([1.0, 0.0, 0.0]),
    "left": np.array([0.0, 1.0, 0.0]),
    "right": np.array([0.0, -1.0, 0.0]),
}


@dataclass(frozen=True)
class MarkerPose:
    """One detected marker: ``corners`` (4, 2) pixels in the detector's order, ``pose`` the
    marker frame in the map frame, ``in_camera`` the same in the optical frame, and the mean
    reprojection error of the corners in pixels. ``depth_points`` is how many depth pixels
    placed it (0: PnP alone)."""

    id: int
    corners: np.ndarray
    pose: Pose
    in_camera: Pose
    reprojection_px: float
    depth_points: int = 0

    @property
    def normal(self) -> np.ndarray:
        """The marker's z (out of the face) in the map frame."""
        return self.pose.rotation.apply([0.0, 0.0, 1.0])


#: a marker seen more slanted than this (its normal to the line of sight) is passed over: its
#: two poses fit the corners alike and the depth plane cannot say which side it faces (a box
#: placed from one stood 30 cm off, on the far side of its marker)
MAX_SLANT_DEG = 70.0


def marker_object_points(side: float) -> np.ndarray:
    """The square's corners in the marker frame, in the detector's corner order."""
    h = side / 2
    return np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]], dtype=np.float64)


def _centre_px(corners: np.ndarray) -> np.ndarray:
    """Where the square's diagonals cross: the image of its centre under perspective."""
    p1, p2, p3, p4 = corners
    a = np.column_stack([p3 - p1, p2 - p4])
    t = np.linalg.solve(a, p2 - p1)[0]
    return p1 + t * (p3 - p1)


def _depth_position(
    frame: CameraFrame, corners: np.ndarray, min_points: int
) -> tuple[np.ndarray, int, np.ndarray] | None:
    """The marker centre in the optical frame from a plane fitted to the depth inside it (the
    quad shrunk by a fifth, clear of the edges), on the ray through the image of the centre;
    the depth pixels used, and the plane's normal (towards the camera)."""
    if frame.depth is None:
        return None
    centre = corners.mean(axis=0)
    quad = np.round(centre + 0.8 * (corners - centre)).astype(np.int32)
    mask = np.zeros(frame.depth.shape, np.uint8)
    cv2.fillConvexPoly(mask, quad, 1)
    pts = points_in_camera(frame, mask=mask.astype(bool))
    if len(pts) < min_points:
        return None
    for rounds in range(3):  # fit, drop outliers (edges, anything in front), refit
        c = pts.mean(axis=0)
        n = np.linalg.svd(pts - c, full_matrices=False)[2][2]
        if rounds == 2:
            break
        r = np.abs((pts - c) @ n)
        keep = r <= max(3.0 * float(np.median(r)) * 1.4826, 0.003)
        if keep.sum() < min_points:
            return None
        pts = pts[keep]
    u, v = _centre_px(corners)
    info = frame.info
    ray = np.array([(u - info.cx) / info.fx, (v - info.cy) / info.fy, 1.0])
    if abs(n @ ray) < 1e-3:
        return None
    facing = n if n @ ray < 0 else -n  # towards the camera, along the line of sight to it
    return ray * float(n @ c) / float(n @ ray), len(pts), facing


def _detector(dictionary: int) -> cv2.aruco.ArucoDetector:
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX  # sub-pixel corners: pose
    return cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(dictionary), params)


def detect_markers(
    frame: CameraFrame,
    marker_side_m: float,
    dictionary: int = cv2.aruco.DICT_4X4_50,
    ids: set[int] | None = None,
    use_depth: bool = True,
    min_depth_points: int = 30,
) -> list[MarkerPose]:
    """All markers of ``dictionary`` in the frame's RGB image (only ``ids`` if given), sorted
    by id, with their poses for a printed black-square edge of ``marker_side_m``. With
    ``use_depth`` the position comes from the depth on the marker where it has at least
    ``min_depth_points`` returns, from PnP otherwise."""
    if frame.dropped:
        return []
    gray = cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2GRAY)
    corners, found, _ = _detector(dictionary).detectMarkers(gray)
    if found is None:
        return []
    k = frame.info.matrix()
    dist = np.zeros(5)
    obj = marker_object_points(marker_side_m)
    cam_to_map = frame.pose.matrix()
    out: list[MarkerPose] = []
    for c, marker_id in zip(corners, found.ravel(), strict=True):
        if ids is not None and int(marker_id) not in ids:
            continue
        img = c.reshape(4, 2).astype(np.float64)
        count, rvecs, tvecs, _ = cv2.solvePnPGeneric(
            obj, img, k, dist, flags=cv2.SOLVEPNP_IPPE_SQUARE
        )
        if not count:
            continue
        placed = _depth_position(frame, img, min_depth_points) if use_depth else None
        t0 = tvecs[0].ravel()
        # depth that disagrees grossly with PnP is not the marker's (an occluder, a hole)
        if placed is not None and np.linalg.norm(placed[0] - t0) >= 0.15 * t0[2]:
            placed = None
        # a square seen at a slant has two poses that fit its corners alike, their normals
        # mirrored about the line of sight; the depth plane tells them apart
        if placed is not None:
            sight = placed[0] / np.linalg.norm(placed[0])
            if abs(float(placed[2] @ sight)) < math.cos(math.radians(MAX_SLANT_DEG)):
                continue  # all but edge on: neither pose, nor the side it faces, is sure
        best = 0
        if placed is not None and count > 1:
            ups = [Rotation.from_rotvec(r.ravel()).apply([0.0, 0.0, 1.0]) for r in rvecs]
            best = int(np.argmax([u @ placed[2] for u in ups]))
        rvec, tvec = rvecs[best], tvecs[best]
        proj, _ = cv2.projectPoints(obj, rvec, tvec, k, dist)
        err = float(np.linalg.norm(proj.reshape(4, 2) - img, axis=1).mean())
        m = np.eye(4)
        m[:3, :3] = Rotation.from_rotvec(rvec.ravel()).as_matrix()
        m[:3, 3] = tvec.ravel()
        used = 0
        if placed is not None:
            m[:3, 3], used = placed[0], placed[1]
        cam = Pose.from_matrix(m)
        world = Pose.from_matrix(cam_to_map @ m)
        out.append(MarkerPose(int(marker_id), img, world, cam, err, used))
    return sorted(out, key=lambda mp: mp.id)


def box_pose_from_marker(
    marker: MarkerPose,
    box_size: tuple[float, float, float] | np.ndarray,
    marker_on: str = "front",
    plate_offset: float = 0.001,
) -> Pose:
    """The storage box's centre and heading in the map frame from its marker.

    Geometry (``build_storage_box``): the box is ``box_size`` = (lx, ly, h) with its frame on
    the floor, x forward and yaw about z; the marker is printed centred on the outside of one
    wall (by default the front, the box's -x side) at half height ``h / 2``, facing out of the
    wall, ``plate_offset`` in front of its outer face. So the box centre, at (x, y, h / 2),
    lies behind the marker's centre by half the box depth across that wall plus the offset.
    The box is taken upright: its heading comes from the marker's normal made horizontal, so
    the marker's own rotation about its normal (how the texture was put on) does not matter.

    Returns the pose of the box centre whose x, y, z axes are the box's (z up).
    """
    if marker_on not in WALLS:
        raise ValueError(f"marker_on must be one of {', '.join(WALLS)}, got {marker_on!r}")
    size = np.asarray(box_size, dtype=float)
    out_box = WALLS[marker_on]
    depth = float(np.abs(out_box) @ size) / 2 + plate_offset
    n = marker.normal.copy()
    n[2] = 0.0
    if np.linalg.norm(n) < 1e-6:
        raise ValueError("the marker faces straight up or down: not on an upright box wall")
    n /= np.linalg.norm(n)
    centre = marker.pose.position - depth * n
    # the box yaw that turns the wall's outward normal (box frame) onto the seen normal
    yaw = np.arctan2(n[1], n[0]) - np.arctan2(out_box[1], out_box[0])
    return Pose(centre, Rotation.from_euler("z", yaw).as_quat())
