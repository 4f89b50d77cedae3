"""Where a fixture's marker is (seed 002's fixture, ``world.fixtures``): on a post beside the
block's +y side, facing -x. One place for it, read by the simulator that builds the post, the
checks that keep it on its table, and the robot's model of the fixture that finds the holes
from the marker (as a box's model finds the box from its wall's marker).
"""

from __future__ import annotations

import numpy as np

from top_app.missions.schema import FixtureSpec

POST_M = (0.01, 0.06, 0.07)  # the marker's post: thickness (x), width, height
POST_GAP_M = 0.02  # between the block's side and the post
PLATE_PROUD_M = 0.001  # the printed plate stands this far off the post's -x face
MARKER_HEIGHT_SHARE = 0.6  # the marker's centre up the post


def post_centre_y(f: FixtureSpec) -> float:
    """The post's centre across the block (its frame's y)."""
    return f.block_size()[1] / 2 + POST_GAP_M + POST_M[1] / 2


def post_box(f: FixtureSpec) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The post's centre and half extents in the block's frame."""
    t, w, h = POST_M
    return (0.0, post_centre_y(f), h / 2), (t / 2, w / 2, h / 2)


def post_reach_m() -> float:
    """How far past the block's +y side the post reaches."""
    return POST_GAP_M + POST_M[1]


def marker_side(f: FixtureSpec) -> float:
    """Side of the marker's black square on the post: known to the robot."""
    return 0.6 * POST_M[1]


def marker_face_centre(f: FixtureSpec) -> np.ndarray:
    """The centre of the post's -x face where the marker is printed, in the block's frame
    (origin at the centre of its underside, x along its rows)."""
    return np.array([-POST_M[0] / 2, post_centre_y(f), MARKER_HEIGHT_SHARE * POST_M[2]])


def marker_centre(f: FixtureSpec) -> np.ndarray:
    """The printed marker's centre in the block's frame."""
    return marker_face_centre(f) - np.array([PLATE_PROUD_M, 0.0, 0.0])
