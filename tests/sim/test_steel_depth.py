"""The depth camera on bare steel (seeds 000 and 002): most of a nut's or bolt's pixels return
nothing and many of the rest a depth that is too far (a second reflection), seeded, so a pile
of them cannot be picked from its depth; the coin's caps keep their own, milder dropout."""

from __future__ import annotations

import numpy as np

from tests.sim.worlds import mission, session
from top_app.sim.cameras import HEAD_CAMERA, DepthRealism, realistic_depth, render


def _steel_frame(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    depth = np.full((HEAD_CAMERA.height, HEAD_CAMERA.width), 1.0, np.float32)
    steel = np.zeros(depth.shape, bool)
    steel[200:280, 280:360] = True
    out = realistic_depth(depth, HEAD_CAMERA, np.random.default_rng(seed), DepthRealism(),
                          steel_mask=steel)  # fmt: skip
    return depth, steel, out


def test_steel_pixels_mostly_return_nothing_and_many_of_the_rest_too_far():
    realism = DepthRealism()
    depth, steel, out = _steel_frame(3)
    returned = np.isfinite(out[steel])
    assert abs(returned.mean() - (1 - realism.steel_dropout)) < 0.02
    error = out[steel][returned] - depth[steel][returned]
    too_far = error > 0.008  # beyond the sensor's noise at 1 m (about 3 mm)
    assert abs(too_far.mean() - realism.steel_wrong) < 0.05
    assert error.max() <= realism.steel_wrong_m[1] + 0.01
    plain = out[~steel]
    assert np.isfinite(plain).mean() > 0.99  # the rest of the frame as before
    again = _steel_frame(3)[2]
    assert np.array_equal(np.isnan(out), np.isnan(again))  # seeded
    assert np.allclose(np.nan_to_num(out), np.nan_to_num(again))


def test_the_head_camera_loses_most_of_a_nut_on_the_desk(tmp_path):
    s = session(tmp_path, mission([{"type": "nut", "on": "desk", "at": [-0.05, 0.0]}]))
    try:
        nut = s.sim.objects()[0]
        frame = s.robot.head_rgbd()
        exact = render(s.sim.client, frame.info, frame.pose.position, frame.pose.quaternion,
                       segmentation=True)  # fmt: skip
        on_nut = exact.segmentation == nut.id
        assert on_nut.sum() > 50
        assert np.isfinite(frame.depth[on_nut]).mean() < 0.6
    finally:
        s.close()
