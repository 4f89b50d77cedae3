"""Where a find that did not see the whole top asks to stand: facing the largest part it has
not seen, not the mean of every part (on a long table seen in its middle, both ends are left,
and their mean is the middle itself)."""

from __future__ import annotations

import numpy as np

from top_app.perception.coverage import TopCoverage
from top_app.perception.table_plane import UP, TablePlane, plane_frame
from top_app.robot.types import Pose2D

DEEP, LONG, HEIGHT = 0.4, 1.4, 0.78  # a table 1.4 m long along y, in front of the robot


def coverage_seen_within(seen_y: float, larger_end: float = 0.0) -> TopCoverage:
    """The top's cells seen between ``-seen_y`` and ``seen_y`` (+``larger_end`` on +y)."""
    centre = np.array([1.0, 0.0, HEIGHT])
    half = np.array([DEEP, LONG]) / 2
    hull = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    table = TablePlane(UP, HEIGHT, plane_frame(UP, centre), np.array([DEEP, LONG]), hull, 1000, 0.0)
    cover = TopCoverage(table, table)
    keys, centres = cover.unseen()
    local = table.to_plane(centres)[:, 1]
    for key, y in zip(keys, local, strict=True):
        if -seen_y <= y <= seen_y + larger_end:
            cover.seen.add(tuple(int(v) for v in key))
    return cover


def test_a_long_table_seen_in_its_middle_sends_the_robot_to_an_end() -> None:
    pose, target = coverage_seen_within(0.4).standpoint(Pose2D(0.0, 0.0, 0.0))
    assert abs(target[1]) > 0.45  # on an end of the top, not its seen middle
    assert np.sign(pose.y) == np.sign(target[1]) and abs(pose.y) > abs(target[1])  # off it


def test_the_larger_unseen_end_is_the_one_looked_at() -> None:
    """Seen from y = -0.4 to +0.55: the -y end (0.3 m) is larger than the +y one (0.15 m)."""
    _, target = coverage_seen_within(0.4, larger_end=0.15).standpoint(Pose2D(0.0, 0.0, 0.0))
    assert target[1] < -0.45


def test_a_top_seen_whole_asks_for_no_standpoint() -> None:
    assert coverage_seen_within(1.0).standpoint(Pose2D(0.0, 0.0, 0.0)) is None
