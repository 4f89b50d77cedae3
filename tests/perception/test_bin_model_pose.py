"""Objects' poses in a real pile from their models (seed 001): the detector classifies the
slices' regions, each classified one is registered against its class's model, and what the
mismatch filter accepts lies where the box lies."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest
import yaml
from scipy.spatial.transform import Rotation

from actions.find import LIFT_MAX_M
from top_app.perception.bin.blobs import blobs
from top_app.perception.bin.detector_split import classes, split_by_detections
from top_app.perception.bin.height_map import BinView, height_map
from top_app.perception.bin.model_pose import BinCloud, model_pose, size_of
from top_app.perception.bin.pick_points import pick_points
from top_app.perception.bin.slices import slice_segments
from top_app.perception.detector.infer import Detector
from top_app.robot.description import ARM_LIFT
from top_app.robot.types import Pose


def _shot(tmp_path_factory, fill: list[dict], seed: int, kind: str):
    """A pile of ``fill`` on a bench as the bin look sees it, and each object's centre, long
    top side's yaw and whether its +z faces up, in the floor's frame (the scoring's truth)."""
    from top_app.missions.loader import load_mission
    from top_app.sim.session import start_session

    data = {  # the bin on a bench, as in missions/bin_pick.yaml
        "name": "pile",
        "seed": seed,
        "map": {
            "waypoints": {"start": {"x": 0.0, "y": 0.0, "gaze": [0.64, 0.0, 0.45]}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {
            "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.4, 0.45]}],
            "bins": [
                {
                    "name": "bin_a",
                    "on": "bench",
                    "at": [-0.06, 0.0],
                    "inner_size": [0.3, 0.36, 0.1],
                    "fill": fill,
                }
            ],
        },
    }
    path = tmp_path_factory.mktemp("pile") / "pile.yaml"
    path.write_text(yaml.safe_dump(data))
    mission = load_mission(path)
    s = start_session(mission)
    try:
        spec = mission.spec.world.bins[0]
        frame = s.sim.bodies["bin_a"].info["frame"]
        floor = Pose(frame.apply(np.array([0.0, 0.0, spec.wall_m])), frame.rotation.as_quat())
        # as the bin look sees it: the torso raised, the head turned into the bin
        s.robot.move_joints({ARM_LIFT: LIFT_MAX_M})
        s.robot.gaze_at(floor.position)
        shot = s.robot.head_rgbd()
        truth = []
        size = np.array(size_of(kind))
        for body in s.sim.objects():
            pos, quat = p.getBasePositionAndOrientation(body.id, physicsClientId=s.sim.client)
            r = (frame.rotation.inv() * Rotation.from_quat(quat)).as_matrix()
            up = int(np.argmax(np.abs(r[2])))
            a, b = (i for i in range(3) if i != up)
            d = r[:, a if size[a] >= size[b] else b]
            truth.append((frame.rotation.inv().apply(np.array(pos) - floor.position),
                          math.atan2(d[1], d[0]), r[2, 2] > 0))  # fmt: skip
        return shot, BinView(floor, spec.inner_size), truth
    finally:
        s.close()


@pytest.fixture(scope="module")
def pile(tmp_path_factory):
    return _shot(tmp_path_factory, [{"type": "box", "count": 5}], 11, "box")


def test_accepted_model_poses_lie_where_the_boxes_lie(pile):
    shot, view, truth = pile
    hm = height_map(shot, view)
    detections = Detector().detect(shot.rgb, threshold=0.5)
    labels = split_by_detections(slice_segments(hm.heights), hm, shot, detections)
    kinds = classes(labels, hm, shot, detections)
    cloud = BinCloud(shot, hm)
    found = blobs(labels, hm, 4e-4)
    tops = {pp.label: pp for pp in reversed(pick_points(labels, hm, found))}  # the best each
    poses = [model_pose(cloud, labels, b, kinds[b.label], tops.get(b.label)) for b in found
             if b.label in kinds]  # fmt: skip
    accepted = [m for m in poses if m.accepted]
    assert accepted, [m.summary() for m in poses]
    for m in accepted:
        centre, yaw, _ = min(truth, key=lambda t: np.linalg.norm(t[0][:2] - m.centre))
        assert np.linalg.norm(centre[:2] - m.centre) < 0.004, m.summary()
        # the face it rests on and so its thickness below the top: its centre's height
        assert m.top_m - m.height_m / 2 == pytest.approx(centre[2], abs=0.004)
        err = abs(math.remainder(yaw - m.yaw, math.pi))
        assert math.degrees(err) < 3.0, (m.summary(), math.degrees(yaw))


def test_a_class_without_a_box_model_is_not_registered(pile):
    shot, view, _ = pile
    hm = height_map(shot, view)
    labels = slice_segments(hm.heights)
    blob = blobs(labels, hm, 4e-4)[0]
    m = model_pose(BinCloud(shot, hm), labels, blob, "coin")
    assert not m.accepted and "no box model" in m.reason
