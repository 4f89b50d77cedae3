"""A table top's inliers are one patch on the floor plan, not whatever touches in the image:
coplanar points metres apart (a tilted top's plane carried on to a person's arm behind it)
are split off; a far top's sparse rows, a few centimetres apart along the view, stay one."""

from __future__ import annotations

import numpy as np

from top_app.perception.table_plane import CLUSTER_CELL_M, _largest_cluster


def _patch(x0: float, y0: float, sx: float, sy: float, step: tuple[float, float]) -> np.ndarray:
    xs, ys = np.meshgrid(np.arange(x0, x0 + sx, step[0]), np.arange(y0, y0 + sy, step[1]))
    return np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.8)])


def test_a_coplanar_patch_far_behind_the_top_is_not_part_of_it():
    top = _patch(0.9, 0.4, 0.7, 1.2, (0.01, 0.01))
    arm = _patch(-1.0, 0.6, 0.15, 0.3, (0.01, 0.01))  # 1.75 m away, in the same plane
    keep = _largest_cluster(np.vstack([top, arm]))
    assert keep[: len(top)].all() and not keep[len(top) :].any()


def test_a_far_top_seen_at_a_grazing_angle_stays_one_patch():
    # rows 1.2 cell apart along the view (x), points 1 cm apart across it
    rows = _patch(2.0, 0.0, 0.5, 0.8, (1.2 * CLUSTER_CELL_M, 0.01))
    assert _largest_cluster(rows).all()


def test_inliers_that_scatter_into_specks_are_no_top_and_no_crash(monkeypatch):
    """A fit on two points crashed the placement's look at a table (random bin try)."""
    from drawn import INFO, looking_down

    from top_app.perception import table_plane
    from top_app.robot.types import CameraFrame

    depth = np.full((INFO.height, INFO.width), 0.75)  # a top 0.75 m below a camera at 1.5 m
    frame = CameraFrame(np.zeros((INFO.height, INFO.width, 3), np.uint8), depth, INFO,
                        looking_down(1.5), 0.0)  # fmt: skip
    assert len(table_plane.find_tables(frame)) == 1

    def two(pts):
        keep = np.zeros(len(pts), bool)
        keep[:2] = True
        return keep

    monkeypatch.setattr(table_plane, "_largest_cluster", two)
    assert table_plane.find_tables(frame) == []
