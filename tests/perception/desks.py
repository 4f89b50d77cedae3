"""The thesis's desk scene for perception tests: the robot at the origin, 40 cm from the desk's
front edge, gazing at the thesis's point (1 m ahead, 0.3 m up); the five card positions."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from top_app.missions.loader import load_mission
from top_app.sim.session import SimSession, start_session

DESK = {"name": "desk", "x": 0.60, "y": 0.0, "size": [0.4, 0.8, 0.72]}
# 1 and 2: vertical and horizontal; 3 and 4: near the desk's front edge; 5: far
THESIS_POSITIONS = [
    ([-0.05, 0.1], 0),
    ([-0.05, 0.1], 90),
    ([-0.15, -0.15], 0),
    ([-0.15, 0.15], 45),
    ([0.14, 0.0], 0),
]


def desk_session(
    path: Path, objects: list[dict[str, Any]], desk=DESK, gaze=(1.0, 0.0, 0.3)
) -> SimSession:
    """Write a mission with ``objects`` on ``desk`` to ``path`` and start it, the head aimed
    at ``gaze`` (the thesis's point by default; base frame)."""
    data = {
        "name": "desk-scene",
        "map": {
            "waypoints": {"start": {"x": 0, "y": 0, "yaw_deg": 0, "gaze": list(gaze)}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {"tables": [desk], "objects": objects},
    }
    path.write_text(yaml.safe_dump(data))
    return start_session(load_mission(path))
