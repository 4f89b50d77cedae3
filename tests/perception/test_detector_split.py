"""The detector's instances split a slice region of flat tops side by side at one height
(seed 001's segmentation by the detector on top of seed 003's slices); drawn scenes."""

from __future__ import annotations

import numpy as np
import pytest

from tests.perception.test_bin_perception import INFO, LEVEL, _looking_down
from top_app.perception.bin.blobs import blobs
from top_app.perception.bin.detector_split import split_by_detections, wholes
from top_app.perception.bin.height_map import height_map
from top_app.perception.bin.slices import slice_segments
from top_app.perception.detector.infer import Detection

TOP = 0.028  # a gelatin box lying flat
EYE_Z = 0.8
BOX = (0.085, 0.073)


def _rect(cx, cy, size):
    return lambda x, y: (np.abs(x - cx) < size[0] / 2) & (np.abs(y - cy) < size[1] / 2)


def _pixel(x: float, y: float) -> tuple[float, float]:
    """The pixel the camera of ``_looking_down`` sees the point (x, y, TOP) at."""
    z = EYE_Z - TOP
    return INFO.cx + INFO.fx * x / z, INFO.cy - INFO.fy * y / z


def _instance(x: float, y: float, size=BOX, label: str = "box", score: float = 0.9) -> Detection:
    """A detection whose image box is the top's footprint (its mask is not used for seeds)."""
    u0, v1 = _pixel(x - size[0] / 2, y - size[1] / 2)
    u1, v0 = _pixel(x + size[0] / 2, y + size[1] / 2)
    mask = np.zeros((INFO.height, INFO.width), bool)
    mask[int(v0) : int(v1), int(u0) : int(u1)] = True
    return Detection(label, score, (u0, v0, u1, v1), mask)


# three boxes touching in an L: one region of one height, no rectangle
CENTRES = [(-0.0425, 0.0), (0.0425, 0.0), (0.0425, 0.073)]


@pytest.fixture(scope="module")
def ell():
    frame = _looking_down({"tops": [(TOP, _rect(x, y, BOX)) for x, y in CENTRES]})
    heights = height_map(frame, LEVEL)
    return frame, heights, slice_segments(heights.heights)


def test_the_slices_alone_see_one_object(ell):
    _, heights, labels = ell
    assert len(blobs(labels, heights, 4e-4)) == 1


def test_each_instance_gets_its_own_box_back(ell):
    frame, heights, labels = ell
    dets = [_instance(x, y) for x, y in CENTRES]
    split = split_by_detections(labels, heights, frame, dets)
    found = blobs(split, heights, 4e-4)
    assert len(found) == 3
    for x, y in CENTRES:
        nearest = min(found, key=lambda b: np.hypot(*(b.centroid - (x, y))))
        assert np.hypot(*(nearest.centroid - (x, y))) < 0.004
        assert nearest.area_m2 == pytest.approx(BOX[0] * BOX[1], rel=0.1)


def test_a_false_instance_inside_another_cuts_nothing(ell):
    """The detector took a box's printed label for a card: its image box lies inside the box's."""
    frame, heights, labels = ell
    x, y = CENTRES[0]
    label = _instance(x + 0.015, y, size=(0.03, 0.02), label="card", score=0.7)
    dets = [_instance(*c) for c in CENTRES] + [label]
    assert label not in wholes(dets)
    assert len(blobs(split_by_detections(labels, heights, frame, dets), heights, 4e-4)) == 3


def test_one_instance_or_none_leaves_the_region_whole(ell):
    frame, heights, labels = ell
    for dets in ([], [_instance(*CENTRES[1])]):
        assert np.array_equal(split_by_detections(labels, heights, frame, dets), labels)


def test_two_boxes_end_to_end_are_two_though_together_a_rectangle():
    centres = [(-0.0425, 0.0), (0.0425, 0.0)]
    frame = _looking_down({"tops": [(TOP, _rect(x, y, BOX)) for x, y in centres]})
    heights = height_map(frame, LEVEL)
    labels = slice_segments(heights.heights)
    (whole,) = blobs(labels, heights, 4e-4)
    assert whole.face_m == pytest.approx((2 * BOX[0], BOX[1]), abs=0.006)
    split = blobs(split_by_detections(labels, heights, frame, [_instance(*c) for c in centres]),
                  heights, 4e-4)  # fmt: skip
    assert sorted(round(b.centroid[0], 2) for b in split) == [-0.04, 0.04]
    assert all(b.face_m == pytest.approx(BOX, abs=0.006) for b in split)
