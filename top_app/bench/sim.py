"""Simulator speed: physics steps per second with the robot and ten objects, and camera renders.

Side by side: bare physics steps, and the robot holding its pose through its control loop
(suction model, controllers and ground-truth bookkeeping included); renders of the head camera
at 640x480 and 320x240, exact and with depth realism.

Renders go through the robot's own path (``cameras.render`` from the head's optical frame, with
the segmentation mask exactly when ``head_rgbd`` asks for one: coins in view of a realistic
depth sensor). Targets are checked on wall-clock medians; the process CPU time of the same
renders is reported beside them (``render_cpu_ms_*``), since the renderer is single-threaded
and CPU time does not grow when other processes share the machine.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

TARGET_STEPS_PER_S = 10_000
TARGET_RENDER_MS = {"640x480": 60.0, "320x240": 30.0}

_TEN_OBJECTS = [
    {"type": "card", "on": "desk", "at": [-0.1, 0.25]},
    {"type": "card", "on": "desk", "at": [0.1, 0.25], "side": "back"},
    {"type": "box", "on": "desk", "at": [-0.1, 0.05]},
    {"type": "box", "on": "desk", "at": [0.1, 0.05]},
    {"type": "coin", "on": "desk", "at": [0.0, -0.1]},
    {"type": "coin", "on": "desk", "at": [0.05, -0.1], "surface": "smooth"},
    {"type": "spam", "on": "desk", "at": [-0.12, -0.25]},
    {"type": "mustard", "on": "desk", "at": [0.12, -0.25]},
    {"type": "card", "on": "box", "at": [0.0, 0.0]},
    {"type": "coin", "on": "box_2", "at": [0.0, 0.0]},
]


def bench_mission(root: Path, width: int = 640, height: int = 480) -> Path:
    data = {
        "name": "bench-ten-objects",
        "map": {
            "waypoints": {"start": {"x": 0.0, "y": 0.0, "gaze": [1.0, 0.0, 0.3]}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {
            "tables": [{"name": "desk", "x": 0.60, "y": 0.0, "size": [0.4, 0.8, 0.72]}],
            "objects": _TEN_OBJECTS,
        },
        "sim": {"head_camera": [width, height]},
    }
    path = root / f"bench-{width}x{height}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _median_ms(fn, n: int) -> float:
    return _timed_ms(fn, n)[0]


def _timed_ms(fn, n: int) -> tuple[float, float]:
    """Median wall-clock and median process CPU milliseconds of ``n`` calls."""
    wall, cpu = [], []
    for _ in range(n):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append((time.perf_counter() - start) * 1000)
        cpu.append((time.process_time() - start_cpu) * 1000)
    return statistics.median(wall), statistics.median(cpu)


def measure(quick: bool = False) -> dict[str, Any]:
    from top_app.missions.loader import load_mission
    from top_app.robot.description import HEAD_OPTICAL_FRAME
    from top_app.sim.cameras import render
    from top_app.sim.session import start_session

    steps = 2_400 if quick else 12_000
    renders = 5 if quick else 15
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        session = start_session(load_mission(bench_mission(Path(tmp))))
        try:
            sim, robot = session.sim, session.robot
            start = time.perf_counter()
            sim.step(steps)
            bare = steps / (time.perf_counter() - start)  # stepping alone, robot idle
            start = time.perf_counter()
            robot.wait(steps * sim.dt)
            held = steps / (time.perf_counter() - start)
            out["steps_per_s"] = round(held)
            out["steps_per_s_without_control"] = round(bare)
            out["real_time_factor"] = round(held * sim.dt, 1)
            out["bodies"] = len(sim.bodies) + 1
            pose = robot.link_pose(HEAD_OPTICAL_FRAME)
            # as head_rgbd renders: with the mask when coins need it for their depth dropout
            seg = robot.realism.enabled and any(b.type == "coin" for b in sim.objects())
            for info in (robot.head_info, robot.head_info.scaled(320, 240)):
                key = f"{info.width}x{info.height}"
                wall, cpu = _timed_ms(
                    lambda i=info: render(
                        sim.client, i, pose.position, pose.quaternion, segmentation=seg
                    ),
                    renders,
                )
                out[f"render_ms_{key}"] = round(wall, 1)
                out[f"render_cpu_ms_{key}"] = round(cpu, 1)
            out["head_rgbd_ms_640x480_with_depth_realism"] = round(
                _median_ms(robot.head_rgbd, renders), 1
            )
        finally:
            session.close()
    out["targets"] = {
        "steps_per_s": TARGET_STEPS_PER_S,
        **{f"render_ms_{k}": v for k, v in TARGET_RENDER_MS.items()},
    }
    out["meets_targets"] = out["steps_per_s"] >= TARGET_STEPS_PER_S and all(
        out[f"render_ms_{k}"] <= v for k, v in TARGET_RENDER_MS.items()
    )
    return out
