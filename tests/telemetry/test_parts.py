"""The pieces behind the recorder: joint kinematics, image scaling, the cup trace, the machine."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import rerun as rr
from scipy.spatial.transform import Rotation

from top_app.perception.detector.infer import Detection
from top_app.telemetry import Recorder
from top_app.telemetry.images import KNOWN_CLASSES, ClassIds, ImageGeometry, detection_archetypes
from top_app.telemetry.robot import BASE_JOINTS, DEFAULT_URDF, RobotModel
from top_app.telemetry.scene import TRACE_SEGMENT, CupTrace

from . import inputs


def test_the_default_urdf_is_the_project_robot():
    assert DEFAULT_URDF.is_file() and DEFAULT_URDF.name == "hsr_like.urdf"
    model = RobotModel(DEFAULT_URDF)
    assert set(BASE_JOINTS) <= set(model.names)
    assert {"arm_lift_joint", "arm_flex_joint", "head_tilt_joint"} <= set(model.names)


def test_joint_transforms_agree_with_rerun_urdf_tree():
    """Our vectorised kinematics give what ``UrdfJoint.compute_transform`` gives."""
    model = RobotModel(DEFAULT_URDF)
    tree = rr.urdf.UrdfTree.from_file_path(DEFAULT_URDF)
    rng = np.random.default_rng(0)
    values = {name: float(rng.uniform(-0.8, 0.8)) for name in model.names}
    ours = model.transforms(values)
    assert ours.names == model.names
    for i, name in enumerate(ours.names):
        ref = tree.get_joint_by_name(name).compute_transform(values[name], clamp=False)
        t = np.array(ref.translation.pa_array.to_pylist()[0])
        q = np.array(ref.quaternion.pa_array.to_pylist()[0])
        np.testing.assert_allclose(ours.translations[i], t, atol=1e-6, err_msg=name)
        angle = (Rotation.from_quat(ours.quaternions[i]).inv() * Rotation.from_quat(q)).magnitude()
        assert angle < 1e-6, name
        assert ours.parents[i] == ref.parent_frame.pa_array.to_pylist()[0]
        assert ours.children[i] == ref.child_frame.pa_array.to_pylist()[0]


def test_only_joints_that_moved_are_logged_again(tmp_path):
    path = tmp_path / "robot.rrd"
    with Recorder("top_test", path=path) as rec:
        rec.log_robot({"arm_lift_joint": 0.1, "not_a_joint": 3.0}, (0.0, 0.0, 0.0))  # 1 + 3 base
        rec.set_time(0.05)
        rec.log_robot({"arm_lift_joint": 0.1}, (0.0, 0.0, 0.0))  # nothing moved
        rec.set_time(0.10)
        rec.log_robot({"arm_lift_joint": 0.2}, (0.5, 0.0, 0.0))  # lift and base x
    children = inputs.column(path, "world/robot/joints", "Transform3D:child_frame")
    assert len(children) == 6
    assert sorted(c[0] for c in children[4:]) == ["arm_lift_link", "base_x_link"]
    root = inputs.column(path, "world/robot/root", "Transform3D:parent_frame")
    assert root == [["tf#/world/robot"]]


def test_head_frames_are_logged_at_half_size_with_matching_pinhole_and_boxes(tmp_path):
    path = tmp_path / "camera.rrd"
    frame = inputs.camera_frame(np.random.default_rng(0))
    with Recorder("top_test", path=path) as rec:
        rec.log_detections("head_camera", inputs.detections(), frame)
        rec.log_detections("head_camera", [], frame)  # same frame: not logged twice; clears
    camera = "world/head_camera"
    assert inputs.column(path, camera, "Pinhole:resolution") == [[[320.0, 240.0]]]
    k = np.array(inputs.column(path, camera, "Pinhole:image_from_camera")[0]).reshape(3, 3).T
    np.testing.assert_allclose([k[0, 0], k[1, 1]], [frame.info.fx / 2, frame.info.fy / 2])
    np.testing.assert_allclose([k[0, 2], k[1, 2]], [frame.info.cx / 2, frame.info.cy / 2])
    assert inputs.rows(path, "world/head_camera/image") == 1
    assert inputs.rows(path, "world/head_camera/depth") == 1
    detections = "world/head_camera/image/detections"
    assert inputs.column(path, detections, "Boxes2D:centers")[0] == [[165.0, 150.0], [170.0, 150.0]]
    assert inputs.column(path, detections, "Boxes2D:labels")[0] == ["card 0.93", "box 0.71"]
    assert inputs.column(path, detections, "Boxes2D:class_ids")[0] == [1, 2]
    assert inputs.rows(path, detections) == 2  # the boxes, then the clear


def test_full_size_when_asked_and_dropped_frames_keep_only_the_pose(tmp_path):
    path = tmp_path / "camera.rrd"
    frame = inputs.camera_frame(np.random.default_rng(0))
    with Recorder("top_test", path=path, max_image_width=None) as rec:
        rec.log_camera("head_camera", frame)
        rec.log_camera("head_camera", replace(frame, dropped=True))
    assert inputs.column(path, "world/head_camera", "Pinhole:resolution") == [[[640.0, 480.0]]]
    assert inputs.rows(path, "world/head_camera/image") == 1
    assert len(inputs.column(path, "world/head_camera", "Transform3D:translation")) == 2


def test_class_ids_are_the_detector_order_then_new_labels():
    ids = ClassIds()
    assert [ids.id_of(c) for c in KNOWN_CLASSES] == list(range(1, len(KNOWN_CLASSES) + 1))
    ids.annotation_context()
    assert not ids.dirty
    assert ids.id_of("marker") == len(KNOWN_CLASSES) + 1 and ids.dirty


def test_masks_overlap_best_detection_wins():
    geometry = ImageGeometry.of(640, 480, 320)
    ids = ClassIds()
    dets = inputs.detections()  # the card lies on the box
    _, seg = detection_archetypes(dets, ids, geometry)
    image = np.array(seg.buffer.pa_array.to_pylist()[0], dtype=np.uint8).reshape(240, 320)
    assert image[150, 165] == ids.id_of("card") and image[135, 145] == ids.id_of("box")
    assert image[10, 10] == 0


def test_the_cup_trace_is_kept_in_bounded_segments():
    trace = CupTrace(step=0.002, segment=TRACE_SEGMENT)
    logged, frozen = [], []
    for i in range(200):
        current, done = trace.add([0.01 * i, 0.0, 0.8])
        logged.append(current)
        if done is not None:
            frozen.append(done[0])
    assert all(c is not None for c in logged)
    assert frozen == [0, 1, 2]
    assert trace.add([1.99, 0.0, 0.8001]) == (None, None)  # did not move far enough


def test_cup_trace_entities(tmp_path):
    path = tmp_path / "trace.rrd"
    with Recorder("top_test", path=path) as rec:
        for i in range(TRACE_SEGMENT + 5):
            rec.set_time(i * 0.05)
            rec.log_cup([0.01 * i, 0.0, 0.8])
            rec.log_cup([0.01 * i, 0.0, 0.8])  # standing still: nothing new
    assert inputs.rows(path, "world/cup_trace") == TRACE_SEGMENT + 5
    assert inputs.rows(path, "world/cup_trace/0") == 1
    strips = inputs.column(path, "world/cup_trace", "LineStrips3D:strips")
    assert max(len(s[0]) for s in strips) <= TRACE_SEGMENT


def test_the_machine_structure_once_and_the_active_state_on_change(tmp_path):
    path = tmp_path / "machine.rrd"
    machine = inputs.machine()
    with Recorder("top_test", path=path) as rec:
        for t, active in enumerate(["MISSION/TASK/FIND_OBJECT"] * 3 + ["MISSION/TASK/PICK", None]):
            rec.set_time(float(t))
            rec.log_machine(machine.structure(), active)
        rec.log_machine(machine, "MISSION/TASK/PICK")  # a container is accepted too
        rec.log_machine({}, "MISSION/TASK/PICK")  # no structure: the logged one stays
    text = inputs.column(path, "machine/structure", "TextDocument:text")
    assert len(text) == 1 and "stateDiagram-v2" in text[0][0] and "FIND_OBJECT" in text[0][0]
    states = inputs.column(path, "machine/active", "StateChange:state")
    assert states == [
        ["MISSION/TASK/FIND_OBJECT"],
        ["MISSION/TASK/PICK"],
        [],
        ["MISSION/TASK/PICK"],
    ]
    assert len(inputs.column(path, "machine/active", "TextLog:text")) == 4


def test_names_with_a_slash_are_refused(tmp_path):
    with Recorder("top_test", path=tmp_path / "x.rrd") as rec, pytest.raises(ValueError):
        rec.log_path("a/b", np.zeros((2, 3)))


def test_unknown_detection_labels_and_missing_masks(tmp_path):
    path = tmp_path / "det.rrd"
    odd = Detection("marker", 0.5, (10.0, 10.0, 20.0, 20.0), None)  # type: ignore[arg-type]
    with Recorder("top_test", path=path) as rec:
        rec.log_detections("hand_camera", [odd])  # no camera logged: boxes as given
    boxes = "world/hand_camera/image/detections"
    assert inputs.column(path, boxes, "Boxes2D:class_ids")[0] == [len(KNOWN_CLASSES) + 1]
    assert inputs.column(path, boxes, "Boxes2D:centers")[0] == [[15.0, 15.0]]
    assert inputs.rows(path, boxes + "/masks") == 0


def test_known_classes_are_the_detectors():
    from top_app.perception.detector.model import CLASSES

    assert KNOWN_CLASSES == CLASSES


def test_telemetry_never_imports_the_simulator_torch_or_pybullet():
    """Telemetry sits beside the front ends but must stay cheap and simulator-free."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "top_app" / "telemetry"
    banned = ("pybullet", "torch", "top_app.sim", "top_app.perception", "top_app.planning")
    bad = []
    for source in sorted(root.glob("*.py")):
        for node in ast.walk(ast.parse(source.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            bad += [f"{source.name}: {n}" for n in names if n.startswith(banned)]
    assert bad == []


def test_spawn_viewer_starts_one_and_streams_to_it(tmp_path, monkeypatch):
    """``rr.spawn`` is replaced (no display here); a gRPC server on the port plays the viewer,
    and ``connect`` naming the same viewer adds no second sink."""
    import socket

    from top_app.telemetry import sinks

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    spawned = []
    monkeypatch.setattr(sinks.rr, "spawn", lambda **kw: spawned.append(kw))
    host = rr.RecordingStream("viewer_stand_in")
    rr.serve_grpc(grpc_port=port, recording=host)
    path = tmp_path / "spawned.rrd"
    try:
        url = sinks.viewer_url(port)
        with Recorder(
            "top_test", path=path, spawn_viewer=True, connect=url, viewer_port=port
        ) as rec:
            rec.log_text("hello viewer")
    finally:
        host.disconnect()
    assert len(spawned) == 1 and spawned[0]["port"] == port and spawned[0]["connect"] is False
    assert inputs.rows(path, "log") == 1
    assert len(sinks.make_sinks(None, False, url)) == 1


def test_the_recording_carries_a_default_blueprint(tmp_path):
    path = tmp_path / "bp.rrd"
    with Recorder("top_test", path=path) as rec:
        rec.log_text("x")
    reader = rr.chunk.RrdReader(path)
    assert len(reader.blueprints()) == 1 and len(reader.recordings()) == 1


def test_a_work_table_scan_its_regions_counts_and_path_graph(tmp_path):
    from top_app.telemetry.paths import (
        WORK_TABLE_AFTER,
        WORK_TABLE_BEFORE,
        WORK_TABLE_DIFFERENCE,
        WORK_TABLE_GRAPH,
        WORK_TABLE_PATH,
        WORK_TABLE_REGIONS,
    )

    path = tmp_path / "table.rrd"
    bare = np.full((48, 64, 3), 200, np.uint8)
    after = bare.copy()
    after[10:20, 10:20] = 40
    labels = np.zeros((48, 64), np.uint16)
    labels[10:20, 10:20] = 1
    centres = np.array([[0.6, 0.0, 0.5], [0.65, 0.0, 0.5], [0.7, 0.0, 0.5]])
    cost = np.full((3, 3), np.inf)
    cost[0, 1] = cost[1, 0] = cost[1, 2] = cost[2, 1] = 0.05  # 0-2 blocked by region 1
    with Recorder("top_test", path=path) as rec:
        rec.set_time(1.0)
        rec.log_table_scan(bare, after, labels)
        rec.log_table_regions(centres, [1, 2, 1], [0.013, 0.02, 0.013], cost)
        rec.log_table_path(centres[:2])
    paths = inputs.entity_paths(path)
    for p in (WORK_TABLE_BEFORE, WORK_TABLE_AFTER, WORK_TABLE_DIFFERENCE, WORK_TABLE_REGIONS,
              WORK_TABLE_GRAPH, WORK_TABLE_PATH):  # fmt: skip
        assert p in paths, p
    (names,) = inputs.column(path, WORK_TABLE_REGIONS, "Points3D:labels")
    assert list(names) == ["1 part", "2 parts", "1 part"]
    (edges,) = inputs.column(path, WORK_TABLE_GRAPH, "LineStrips3D:strips")
    assert len(edges) == 2  # the open edges, each once
