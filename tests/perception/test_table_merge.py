"""When two fitted planes are one table top: views of a tilted top fit a few degrees apart
and must merge (apart, each stands in the other's way), while two tables side by side, or a
tray standing on a table, stay apart."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.table_plane import _table_from_inliers, merge_tables, same_table


def top(centre, size, tilt_deg=0.0, tilt_axis=(1.0, 0.0, 0.0), n=400, rms=0.002):
    """A fitted table top from points on a rectangle tilted about ``tilt_axis``."""
    rng = np.random.default_rng(0)
    local = np.column_stack(
        [rng.uniform(-size[0] / 2, size[0] / 2, n), rng.uniform(-size[1] / 2, size[1] / 2, n),
         np.zeros(n)]
    )  # fmt: skip
    turn = Rotation.from_rotvec(np.asarray(tilt_axis) * math.radians(tilt_deg))
    pts = turn.apply(local) + np.asarray(centre, float)
    normal = turn.apply([0.0, 0.0, 1.0])
    table = _table_from_inliers(pts, normal, float(normal @ pts.mean(axis=0)), rms)
    return table


def test_two_fits_of_one_tilted_top_eight_degrees_apart_are_one_table():
    whole = top((0.0, 0.0, 0.76), (0.68, 0.55), 9.0, (1.0, 0.0, 0.0), n=2000)
    part = top((0.0, -0.1, 0.76), (0.67, 0.3), 9.0, (0.6, 0.8, 0.0), n=300)
    assert not same_table(whole, part, fit_angle_deg=0.0)  # the strict rule alone: apart
    assert same_table(whole, part) and same_table(part, whole)
    merged = merge_tables(whole, part)
    assert np.allclose(merged.normal, whole.normal)  # the view with most of the top wins
    assert merged.size[0] >= 0.66 and merged.size[1] >= 0.54  # the outline around both


def test_a_grazing_strip_fit_eighteen_degrees_off_over_a_high_top_is_the_same_table():
    """A 0.85 m counter tilted 6 degrees, its near 16 cm seen from 1.3 m and fit 18 degrees
    off (wild seed 227 try 11): over the top and within 2 cm of it, it is that top."""
    whole = top((-1.64, -0.85, 0.86), (0.73, 1.39), 6.0, (1.0, 0.0, 0.0), n=2000)
    strip = top((-1.33, -0.96, 0.845), (0.16, 1.31), 18.0, (0.0, 1.0, 0.0), n=300)
    assert same_table(whole, strip) and same_table(strip, whole)
    steep = top((-1.33, -0.96, 0.845), (0.16, 1.31), 25.0, (0.0, 1.0, 0.0), n=300)
    assert not same_table(whole, steep)  # a lectern's steep top on a desk is its own


def test_tables_side_by_side_and_a_tray_on_a_table_stay_apart():
    table = top((0.0, 0.0, 0.72), (0.8, 0.6))
    beside = top((0.0, 0.8, 0.72), (0.8, 0.6))  # 20 cm gap
    tray = top((0.0, 0.0, 0.78), (0.4, 0.3))  # 6 cm above its middle
    assert not same_table(table, beside)
    assert not same_table(table, tray) and not same_table(tray, table)
    level_view = top((0.1, 0.0, 0.72), (0.6, 0.6))
    assert same_table(table, level_view)  # the usual case: parallel, same height, touching
