"""Scenes for the worker tests: the thesis's desk, the robot 40 cm from it, a detector that was
trained here, and every worker of the robot in one toolbox."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from actions.client import run_worker
from actions.find import FindGoal, FindResult
from actions.toolbox import Toolbox
from top_app.missions.loader import load_mission
from top_app.settings import Settings
from top_app.sim.session import SimSession, start_session

DESK = {"name": "desk", "x": 0.60, "y": 0.0, "size": [0.4, 0.8, 0.72]}
CARD = {"type": "card", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}
BOX = {"x": 0.0, "y": 1.55, "yaw_deg": 90, "size": [0.3, 0.25, 0.2], "marker_id": 7}
WAYPOINTS = {
    "start": {"x": 0.0, "y": 0.0, "yaw_deg": 0, "gaze": [1.0, 0.0, 0.3]},
    "drop": {"x": 0.0, "y": 0.9, "yaw_deg": 90, "gaze": [0.7, 0.0, 0.2]},
    "handover": {"x": -0.6, "y": 0.0, "yaw_deg": 180, "gaze": [1.0, 0.0, 1.0]},
}


@functools.cache
def detector():
    from top_app.perception.detector.infer import Detector

    return Detector()


@dataclass
class Scene:
    session: SimSession
    tools: Toolbox

    @property
    def robot(self):
        return self.session.robot

    @property
    def truth(self):
        return self.session.truth

    def find(self, label: str = "card") -> FindResult:
        result = run_worker(self.tools.find, FindGoal(label))
        assert result.succeeded, result
        assert result.value.found, result.value.summary()
        return result.value

    def run(self, worker, goal):
        result = run_worker(worker, goal)
        assert result.succeeded, f"{worker.name}: {result.status} {result.reason}"
        return result.value

    def close(self) -> None:
        self.tools.close()
        self.session.close()


def mission_data(objects: list[dict[str, Any]], desk=DESK, **world: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "name": "worker-test",
        "map": {
            "waypoints": WAYPOINTS,
            "start": "start",
            "viewpoints": ["start"],
            "drop_point": "drop",
            "handover_point": "handover",
        },
        "world": {"tables": [desk], "objects": objects, "storage_box": BOX},
    }
    faults = world.pop("faults", None)
    data["world"].update(world)
    if faults is not None:
        data["faults"] = faults
    return data


def make_scene(tmp_path: Path, data: dict[str, Any], **settings: Any) -> Scene:
    path = tmp_path / "mission.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    session = start_session(load_mission(path))
    return Scene(session, Toolbox(session.robot, detector(), Settings(**settings)))


def robot_touched(truth) -> dict[str, float]:
    """Each body the robot's own links touched, with the peak force (the held object's
    contacts aside: a card lies on its desk as the seal forms)."""
    out: dict[str, float] = {}
    for t in truth.contacts.values():
        if not t.pair.held:
            out[t.pair.other] = max(out.get(t.pair.other, 0.0), t.peak_n)
    return out
