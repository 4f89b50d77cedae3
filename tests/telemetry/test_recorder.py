"""The recorder end to end: every method into an .rrd file, read back with ``RrdReader``.

What the states, the mission runner and the viewer rely on: the entity paths, the timeline, a
recording that survives exceptions, a size that fits a mission, and a null recorder that costs
nothing.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
from datetime import timedelta

import numpy as np
import pytest
import rerun as rr

from top_app import telemetry
from top_app.telemetry import ALL_PATHS, NullRecorder, Recorder, Telemetry, open_recorder

from . import inputs


def log_everything(rec: Telemetry, rng: np.random.Generator) -> None:
    """One call of every method, as a pick would make them."""
    machine = inputs.machine()
    frame = inputs.camera_frame(rng)
    rec.set_time(1.0)
    rec.log_machine(machine.structure(), "MISSION/TASK/FIND_OBJECT")
    rec.log_robot({"arm_lift_joint": 0.1, "head_tilt_joint": -0.5}, (1.0, 0.5, 0.3))
    rec.log_camera("head_camera", frame)
    rec.log_detections("head_camera", inputs.detections(), frame)
    rec.log_estimate(inputs.estimate())
    rec.log_table(inputs.table())
    rec.log_voxels(inputs.voxels())
    rec.set_time(2.0)
    rec.log_machine(machine.structure(), "MISSION/TASK/PICK")
    rec.log_path("pregrasp", np.linspace([0.8, 0.0, 1.0], [1.2, 0.05, 0.8], 20))
    for i in range(5):
        rec.log_cup([1.2, 0.05, 0.8 - 0.01 * i])
    rec.log_suction(True, True, 0.85)
    rec.log_text("picked the card", "INFO")
    rec.flush()


def test_every_entity_path_is_in_the_recording(tmp_path):
    path = tmp_path / "run.rrd"
    with Recorder("top_test", path=path) as rec:
        assert isinstance(rec, Telemetry)
        log_everything(rec, np.random.default_rng(0))
    paths = inputs.entity_paths(path)
    missing = [p for p in ALL_PATHS if not inputs.has_entity(paths, p)]
    assert missing == []
    for exact in (
        "world/robot/joints",
        "world/robot/root",
        "world/robot/hsr_like/visual_geometries/base_link/visual_0",
        "world/plan/pregrasp",
        "world/head_camera/image/detections/masks",
    ):
        assert exact in paths, exact


def test_temporal_data_is_on_the_sim_time_timeline(tmp_path):
    path = tmp_path / "run.rrd"
    with Recorder("top_test", path=path) as rec:
        for i, t in enumerate((0.5, 1.0, 1.5)):
            rec.set_time(t)
            rec.log_suction(i > 0, i > 1, 0.4 * i)
    times = inputs.column(path, "suction/vacuum", "sim_time")
    assert times == [timedelta(seconds=t) for t in (0.5, 1.0, 1.5)]
    assert inputs.column(path, "suction/pressure_ok", "Scalars:scalars") == [[0.0], [0.0], [1.0]]
    assert inputs.column(path, "suction/commanded", "Scalars:scalars") == [[0.0], [1.0], [1.0]]


def test_a_worker_thread_logs_at_the_time_the_runner_set(tmp_path):
    """rerun's time is per thread; the recorder re-applies its own on the logging thread."""
    path = tmp_path / "run.rrd"
    with Recorder("top_test", path=path) as rec:
        rec.set_time(4.25)
        worker = threading.Thread(target=rec.log_text, args=("from a worker",))
        worker.start()
        worker.join()
    assert inputs.column(path, "log", "sim_time") == [timedelta(seconds=4.25)]


def test_a_recording_inside_a_failing_with_block_is_complete(tmp_path):
    path = tmp_path / "crash.rrd"
    with (
        pytest.raises(RuntimeError, match="planner exploded"),
        Recorder("top_test", path=path) as rec,
    ):
        for i in range(50):
            rec.set_time(i * 0.1)
            rec.log_text(f"step {i}")
        raise RuntimeError("planner exploded")
    assert rec.closed
    assert inputs.rows(path, "log") == 50
    assert inputs.has_entity(inputs.entity_paths(path), "world/robot")


def test_a_recorder_never_closed_is_flushed_at_exit(tmp_path):
    path = tmp_path / "forgotten.rrd"
    code = (
        "from top_app.telemetry import Recorder\n"
        f"rec = Recorder('top_test', path={str(path)!r})\n"
        "for i in range(10):\n"
        "    rec.set_time(i)\n"
        "    rec.log_text(f'line {i}')\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    assert inputs.rows(path, "log") == 10


def test_close_is_idempotent_and_later_calls_are_ignored(tmp_path):
    path = tmp_path / "run.rrd"
    rec = Recorder("top_test", path=path)
    rec.set_time(1.0)
    rec.log_text("before")
    rec.close()
    rec.close()
    size = path.stat().st_size
    log_everything(rec, np.random.default_rng(1))  # after close: no-ops, no errors
    rec.close()
    assert path.stat().st_size == size
    assert inputs.rows(path, "log") == 1


def test_two_recorders_in_one_process_keep_their_own_data(tmp_path):
    a_path, b_path = tmp_path / "a.rrd", tmp_path / "b.rrd"
    with Recorder("top_a", path=a_path) as a, Recorder("top_b", path=b_path) as b:
        a.set_time(1.0)
        b.set_time(2.0)
        a.log_text("only in a")
        b.log_suction(False, False, 0.0)
    assert inputs.rows(a_path, "log") == 1 and inputs.rows(b_path, "log") == 0
    assert inputs.rows(b_path, "suction/vacuum") == 1 and inputs.rows(a_path, "suction/vacuum") == 0
    assert inputs.column(b_path, "suction/vacuum", "sim_time") == [timedelta(seconds=2.0)]


def test_a_file_and_a_live_viewer_at_once(tmp_path):
    """Two sinks: a gRPC server in this process stands in for the viewer."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    host = rr.RecordingStream("viewer_stand_in")
    url = rr.serve_grpc(grpc_port=port, recording=host)
    path = tmp_path / "both.rrd"
    try:
        with Recorder("top_test", path=path, connect=url) as rec:
            rec.set_time(1.0)
            rec.log_text("to both")
    finally:
        host.disconnect()
    assert inputs.rows(path, "log") == 1


def test_a_recorder_needs_somewhere_to_record():
    with pytest.raises(ValueError, match="NullRecorder"):
        Recorder("top_test")
    assert isinstance(open_recorder("top_test"), NullRecorder)


def test_the_null_recorder_does_nothing_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    null = NullRecorder("top_test")
    assert isinstance(null, Telemetry)
    with null as rec:
        log_everything(rec, np.random.default_rng(2))
    null.close()
    null.close()
    assert list(tmp_path.iterdir()) == []


def test_the_null_recorder_does_not_load_rerun():
    code = (
        "import sys\n"
        "from top_app.telemetry import NullRecorder\n"
        "NullRecorder('x').log_text('nothing')\n"
        "print('rerun' in sys.modules, 'numpy' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_recorder_is_exported_lazily():
    assert telemetry.Recorder is Recorder
    with pytest.raises(AttributeError):
        _ = telemetry.NoSuchThing


def test_a_60_s_mission_fits_in_20_mb(tmp_path):
    """Head RGB-D at 2 Hz (640x480, sensor-like depth noise) with detections, robot state,
    suction and cup at 20 Hz, state changes and log lines: the shape of a real pick."""
    rng = np.random.default_rng(7)
    path = tmp_path / "mission.rrd"
    machine = inputs.machine().structure()
    states = ("MISSION/TASK/FIND_OBJECT", "MISSION/TASK/PICK")
    with Recorder("top_size", path=path) as rec:
        for tick in range(60 * 20):
            t = tick / 20
            rec.set_time(t)
            arm = 0.3 * np.sin(t / 3)
            joints = {"arm_lift_joint": 0.2 + arm, "arm_flex_joint": -1.0 + arm,
                      "wrist_flex_joint": -0.5 - arm, "head_pan_joint": 0.1 * np.sin(t),
                      "head_tilt_joint": -0.6}  # fmt: skip
            rec.log_robot(joints, (0.05 * t, 0.0, 0.01 * t))
            rec.log_suction(t > 30, t > 31, min(1.0, max(0.0, t - 30)))
            rec.log_cup([1.0 + 0.2 * np.cos(t), 0.2 * np.sin(t), 0.8 + 0.05 * np.sin(3 * t)])
            rec.log_machine(machine, states[int(t // 15) % 2])
            if tick % 10 == 0:
                shift = tick % 40
                frame = inputs.camera_frame(rng, t, shift)
                rec.log_detections("head_camera", inputs.detections(shift), frame)
                rec.log_text(f"frame at {t:.1f} s")
            if tick % 200 == 0:
                rec.log_estimate(inputs.estimate())
                rec.log_table(inputs.table())
                rec.log_voxels(inputs.voxels())
                rec.log_path(f"plan_{tick}", rng.uniform(0.5, 1.2, (40, 3)))
    size_mb = path.stat().st_size / 1e6
    print(f"synthetic 60 s mission: {size_mb:.2f} MB")
    assert size_mb < 20.0
    assert inputs.rows(path, "world/head_camera/depth") == 120
