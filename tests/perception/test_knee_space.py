"""Knee space under a coffee table, carved from depth, and the table boxes the planner builds
from it: free under the near edge where the rays went, occupied at the legs and deep under
the top, and nothing freed from a look at the top alone."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from desks import desk_session
from scipy.spatial.transform import Rotation

from actions.knee_look import aim_under_edge, step_back
from top_app.perception import knee_space
from top_app.perception.table_plane import UP, TablePlane, find_table, merge_tables, plane_frame
from top_app.planning.table_model import footprint_distance, table_boxes
from top_app.robot.description import HEAD_CAMERA_LINK

# the front edge 0.6 m ahead of the robot: far enough for the look to see 15 cm under it
TABLE = {"name": "desk", "x": 1.025, "y": 0.0, "size": [0.85, 1.2, 0.47]}
EDGE_X, LEG_Y = 0.6, 0.6 - 0.04  # legs 4 cm in from the corners


@pytest.fixture(scope="module")
def looks(tmp_path_factory):
    """(the table from a look at its top, the same table after a look under its edge)."""
    s = desk_session(
        tmp_path_factory.mktemp("knee") / "m.yaml", [], desk=TABLE, gaze=(1.0, 0, 0.47)
    )
    try:
        at_top = s.robot.head_rgbd()
        table = find_table(at_top)
        assert table is not None and len(table.knee) == 0  # a table fit carves nothing
        s.robot.gaze_at(np.array([EDGE_X + 0.1, 0.0, 0.12]))
        under = s.robot.head_rgbd()
        top_only = replace(table, knee=knee_space.carve(at_top, table))
        yield top_only, replace(table, knee=knee_space.carve(under, table))
    finally:
        s.close()


def _free(table, x, y) -> bool:
    return bool(knee_space.free_at(table.knee, np.array([[x, y]]))[0])


def test_a_look_at_the_top_alone_frees_nothing_deep_under_it(looks):
    top_only, _ = looks
    assert not any(_free(top_only, EDGE_X + d, 0.0) for d in (0.08, 0.12))


def test_the_look_under_the_edge_frees_the_knee_space_but_not_the_legs_or_the_interior(looks):
    _, carved = looks
    for d in (0.03, 0.08, 0.12):
        assert _free(carved, EDGE_X + d, 0.0), d
        assert _free(carved, EDGE_X + d, 0.3), d
    assert not _free(carved, EDGE_X + 0.04, LEG_Y)  # the near right leg
    assert not _free(carved, EDGE_X + 0.04, -LEG_Y)
    assert not _free(carved, EDGE_X + 0.45, 0.0)  # the middle, far beyond the band


def _inside(boxes, point) -> bool:
    for centre, half, quat in boxes:
        local = Rotation.from_quat(quat).inv().apply(np.asarray(point) - centre)
        if np.all(np.abs(local) <= half + 1e-9):
            return True
    return False


def test_the_planner_leaves_the_base_room_under_the_edge_and_keeps_the_top(looks):
    top_only, carved = looks
    assert len(table_boxes(replace(top_only, knee=knee_space.EMPTY))) == 1  # a box to the floor
    boxes = table_boxes(carved)
    assert not _inside(boxes, [EDGE_X + 0.08, 0.0, 0.15])  # where the base's front goes
    assert _inside(boxes, [EDGE_X + 0.08, 0.0, knee_space.KNEE_TOP_M + 0.05])  # above it
    assert _inside(boxes, [EDGE_X + 0.04, LEG_Y, 0.15])  # a leg
    assert _inside(boxes, [EDGE_X + 0.45, 0.0, 0.15])  # deep under the top


def test_views_of_one_table_merge_their_knee_space(looks):
    top_only, carved = looks
    merged = merge_tables(carved, top_only)
    assert _free(merged, EDGE_X + 0.08, 0.0)
    assert len(merged.knee) >= len(carved.knee)


def test_footprint_distance_is_negative_inside_and_metres_outside(looks):
    table, _ = looks
    assert footprint_distance(table, np.array([EDGE_X - 0.3, 0.0])) == pytest.approx(0.3, abs=0.02)
    assert footprint_distance(table, np.array([EDGE_X + 0.2, 0.0])) < 0


def _look_under_from(path, edge_x: float):
    """(the top, the eye, its knee space) looking under the near edge ``edge_x`` ahead of the
    base. The top is given as it is (from this close its near edge is inside the camera's
    minimum range; a pick knows it from the find's views)."""
    size = np.array([0.85, 1.2])
    centre = np.array([edge_x + size[0] / 2, 0.0, 0.7])
    hull = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * size / 2
    table = TablePlane(UP, 0.7, plane_frame(UP, centre), size, hull, 1000, 0.0)
    desk = {**TABLE, "x": float(centre[0]), "size": [0.85, 1.2, 0.7]}
    s = desk_session(path, [], desk=desk, gaze=(edge_x + 0.3, 0, 0.7))
    try:
        s.robot.gaze_at(aim_under_edge(table, np.zeros(2)))
        eye = s.robot.link_pose(HEAD_CAMERA_LINK).position
        return table, eye, replace(table, knee=knee_space.carve(s.robot.head_rgbd(), table))
    finally:
        s.close()


def test_from_close_by_the_look_sees_only_a_sliver_under_the_edge_until_it_steps_back(tmp_path):
    """From 0.25 m off a 0.7 m counter the top hides all but a few centimetres under its edge;
    ``step_back`` says how far back the look shows the knee space 15 cm in."""
    table, eye, close = _look_under_from(tmp_path / "close.yaml", 0.25)
    assert not _free(close, 0.25 + 0.12, 0.0)
    back = step_back(table, eye, np.zeros(2))
    assert 0.03 < back < 0.15
    _, _, stepped = _look_under_from(tmp_path / "back.yaml", 0.25 + back)
    assert all(_free(stepped, 0.25 + back + d, 0.0) for d in (0.01, 0.05, 0.1, 0.14))


def test_a_head_looking_down_past_the_bases_front_asks_for_a_step_back():
    """The base's front hides the floor just under an edge 0.30 m off from a head 8 cm ahead
    of the base's centre, 0.95 m up (a 0.78 m counter in a wild layout), not from one 23 cm
    ahead: only the first asks to step back, a few centimetres."""
    size, height = np.array([0.85, 1.6]), 0.78
    centre = np.array([0.30 + size[0] / 2, 0.0, height])
    hull = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * size / 2
    counter = TablePlane(UP, height, plane_frame(UP, centre), size, hull, 1000, 0.0)
    behind = step_back(counter, np.array([0.08, 0.0, 0.95]), np.zeros(2))
    ahead = step_back(counter, np.array([0.23, 0.0, 0.95]), np.zeros(2))
    assert 0.03 < behind < 0.12
    assert ahead < 0.02  # only the sight line over the edge asks a little of it


def test_the_rim_cells_are_free_where_the_cells_inside_them_are(looks):
    """The rays that cross the lowest levels at the very rim end on the floor right under it,
    which the base's own front often hides: a rim cell counts free where the one inside is
    (the legs, further in, keep theirs occupied)."""
    _, carved = looks
    inside = knee_space.cell_keys(np.array([[EDGE_X + d, y] for d in np.arange(0.015, 0.1, 0.005)
                                            for y in np.arange(-0.3, 0.3, 0.005)]))  # fmt: skip
    rim_hidden = replace(carved, knee=np.intersect1d(carved.knee, np.unique(inside)))
    assert not _free(rim_hidden, EDGE_X + 0.01, 0.0)  # the carving never saw the rim
    boxes = table_boxes(rim_hidden)
    assert not _inside(boxes, [EDGE_X + 0.01, 0.0, 0.15])  # yet the base may reach over it
    assert _inside(boxes, [EDGE_X + 0.01, LEG_Y, 0.15])  # but not where a leg stands inside
