"""The bin look from a stand close to the bin: raised, the head tilts into the folded hand
and stops short of the bin's floor, so the look is taken again from the torso's rest (a
frame of the bench beyond the bin took a bin with two packets in it for empty)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from actions.bin_look import GAZE_MISS_RAD, BinLookGoal, off_axis
from actions.client import run_worker
from actions.toolbox import Toolbox
from top_app.mission_run.setup import bin_models
from top_app.missions.loader import load_mission
from top_app.perception.detector.infer import BIN_MODEL_DIR, Detector
from top_app.robot.description import BASE_X
from top_app.settings import Settings
from top_app.sim.session import start_session

#: seed 79's random bin_a try 1: three packets; the robot looks from its stand, then from
#: 19 cm nearer the bench, as the BIN machine does where the near wall hid the floor
MISSION = {
    "name": "close-look",
    "seed": 1,
    "map": {
        "waypoints": {"near": {"x": 0.0, "y": 0.353, "yaw_deg": 0, "gaze": [0.456, 0.0, 0.5]}},
        "start": "near",
        "viewpoints": ["near"],
    },
    "world": {
        "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.4, 0.45]}],
        "bins": [
            {
                "name": "bin_a",
                "on": "bench",
                "at": [-0.054, 0.353],
                "inner_size": [0.308, 0.365, 0.112],
                "fill": [{"type": "sauce_egg", "count": 1}, {"type": "sauce_pepper", "count": 2}],
            }
        ],
    },
    "tasks": [{"pick_from": "bin_a", "stand_at": "near", "count": "all",
               "place_at": {"table": "bench", "stand_at": "near",
                            "grid": {"origin": [0.56, -0.4], "columns": 3, "rows": 3}}}],
}  # fmt: skip


def test_a_look_from_close_to_the_bin_sees_its_floor_and_the_packets_on_it(tmp_path: Path):
    path = tmp_path / "close.yaml"
    path.write_text(yaml.safe_dump(MISSION, sort_keys=False))
    mission = load_mission(path)
    session = start_session(mission)
    tools = Toolbox(session.robot, Detector(), Settings(), bin_detector=Detector(BIN_MODEL_DIR))
    try:
        model = bin_models(mission.spec)["bin_a"]
        goal = BinLookGoal("bin_a", model, np.array([0.646, 0.353, 0.5]))
        assert run_worker(tools.bin_look, goal).succeeded  # the bin is found by its marker
        session.robot.move_joints({BASE_X: 0.19})
        look = run_worker(tools.bin_look, goal)
        assert look.succeeded, look.reason
        result = look.value
        assert result.pose is not None and result.frame is not None
        floor = result.heights.view.floor.position
        assert off_axis(result.frame, floor) < GAZE_MISS_RAD
        assert len(result.objects) >= 2, result.summary()
    finally:
        tools.close()
        session.close()
