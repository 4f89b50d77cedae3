"""The demo mission's wall time and robot time, against a lower bound on the robot's time.

The robot's time includes its thinking (charged from the work done, :mod:`top_app.robot.thinking`),
and so does the lower bound. Its motion: every motion the task needs, as a straight
joint-space line between the configurations the run actually reached (start, pre-grasp, down
to the card and back, the carrying pose, the drop point, above the box, into it and back), each
taken at the HSR's joint speed limits with no acceleration phase. Its thinking: the least any
run needs, at the rates the run is charged at: one detector frame and one localisation for the
card, one marker frame for the box, and the collision checks that show those straight lines
free at the planners' coarsest step. No real robot can beat it; the ratio of the robot's time
to it says how much the pipeline's caution (slow descent, settling, planning detours, looks)
costs.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from actions.lay_down import BELOW_RIM_M, CLEARANCE_M, LayDownResult
from actions.neutral import neutral_configuration
from actions.pick import PickResult
from top_app.perception.latency import latency_s
from top_app.planning.planner import MAX_RESOLUTION
from top_app.planning.robot_model import weighted_distance
from top_app.planning.work import CHECKS_PER_S
from top_app.robot.description import ARM_LIFT, CONTROLLED
from top_app.robot.thinking import Thought

DEMO = Path(__file__).resolve().parents[2] / "missions" / "demo.yaml"
#: the speed issue's: the mission in 8 s of wall time, and robot time (thinking included) at
#: most 1.5 times its lower bound
TARGET_WALL_S, TARGET_OVER_BOUND = 8.0, 1.5


class _Observer:
    """Collects what the lower bound needs; plugs in where a recorder would."""

    def __init__(self) -> None:
        self.pick: PickResult | None = None
        self.lay_down: LayDownResult | None = None
        self.start: np.ndarray | None = None
        self.velocity: np.ndarray | None = None

    def attach(self, ctx, tools) -> None:
        js = tools.robot.joint_state()
        self.start = np.array([js[n] for n in CONTROLLED], dtype=float)
        self.velocity = tools.scene.world.limits.velocity.copy()

        def note(source: str, data: dict, payload: Any = None) -> None:
            if isinstance(payload, PickResult) and payload.path:
                self.pick = payload
            if isinstance(payload, LayDownResult) and payload.path:
                self.lay_down = payload

        ctx.on_note = note

    def watch_machine(self, machine) -> None:
        pass

    def close(self) -> None:
        pass


def _leg(a: np.ndarray, b: np.ndarray, velocity: np.ndarray) -> float:
    moving = slice(0, 8)  # base and arm; the head moves alongside
    d = np.abs(b[moving] - a[moving])
    return float(np.max(d / velocity[moving]))


def _checks(a: np.ndarray, b: np.ndarray) -> int:
    """Collision checks that show the straight line from ``a`` to ``b`` free: both ends and
    every planners' coarsest step between."""
    return int(np.ceil(weighted_distance(a[:8], b[:8]) / MAX_RESOLUTION)) + 1


#: the least perception a pick-and-place needs: the card found and located, the box's marker
LEAST_PERCEPTION = (Thought.DETECTION, Thought.LOCALISATION, Thought.MARKER)


def lower_bound(obs: _Observer, approach_offset_m: float) -> tuple[float, float] | None:
    """(motion, thinking) of the lower bound, robot seconds; None if the run did not reach
    the box."""
    if obs.pick is None or obs.lay_down is None or obs.start is None:
        return None
    v = obs.velocity
    assert v is not None
    lift_v = float(v[CONTROLLED.index(ARM_LIFT)])
    pre = np.asarray(obs.pick.path[-1], dtype=float)
    carry = neutral_configuration(pre)
    above = np.asarray(obs.lay_down.path[-1], dtype=float)
    drop = neutral_configuration(np.asarray(obs.lay_down.path[0], dtype=float))
    legs = [(obs.start, pre), (pre, carry), (carry, drop), (drop, above)]
    motion = (
        sum(_leg(a, b, v) for a, b in legs)
        + 2 * approach_offset_m / lift_v  # down to the card and back up
        + 2 * (CLEARANCE_M + BELOW_RIM_M) / lift_v  # into the box and out
    )
    checks = sum(_checks(a, b) for a, b in legs)
    thinking = checks / CHECKS_PER_S + sum(latency_s(k) for k in LEAST_PERCEPTION)
    return motion, thinking


def measure(quick: bool = False) -> dict[str, Any]:
    """One run of the demo mission (two without ``quick``: the median wall time)."""
    from top_app.mission_run.runner import MissionRun, RunOptions
    from top_app.missions.loader import load_mission

    mission = load_mission(DEMO)
    walls, report, obs = [], None, _Observer()
    for _ in range(1 if quick else 2):
        obs = _Observer()
        started = time.perf_counter()
        report = MissionRun(mission, RunOptions(quiet=True), obs).run()
        walls.append(time.perf_counter() - started)
    assert report is not None
    parts = lower_bound(obs, mission.spec.settings.approach_offset_m)
    bound = None if parts is None else sum(parts)
    robot = float(report["sim_time_s"])
    thinking = float(report.get("time", {}).get("thinking_s", 0.0))
    wall = float(np.median(walls))
    return {
        "mission": report["mission"],
        "outcome": report["outcome"],
        "wall_s": round(wall, 2),
        "wall_s_in_report": round(float(report["wall_time_s"]), 2),
        "robot_s": round(robot, 2),
        "robot_thinking_s": round(thinking, 2),
        "lower_bound_s": None if bound is None else round(bound, 2),
        "lower_bound_thinking_s": None if parts is None else round(parts[1], 3),
        "robot_over_lower_bound": None if not bound else round(robot / bound, 2),
        "targets": {"wall_s": TARGET_WALL_S, "robot_over_lower_bound": TARGET_OVER_BOUND},
        "meets_targets": report["outcome"] == "succeeded"
        and wall <= TARGET_WALL_S
        and bool(bound)
        and robot / bound <= TARGET_OVER_BOUND,
    }


def markdown(m: dict[str, Any]) -> list[str]:
    verdict = "meets" if m["meets_targets"] else "MISSES"
    t = m["targets"]
    return [
        f"## The demo mission ({m['mission']}, {m['outcome']}; targets: {verdict})",
        "",
        "| measure | value | target |",
        "|---|---:|---:|",
        f"| wall time, headless (s) | {m['wall_s']} | <= {t['wall_s']} |",
        f"| robot (simulated) time, thinking included (s) | {m['robot_s']} | |",
        f"| of it thinking (s) | {m['robot_thinking_s']} | |",
        f"| lower bound on robot time, thinking included (s) | {m['lower_bound_s']} | |",
        f"| of it thinking (s) | {m['lower_bound_thinking_s']} | |",
        f"| robot time / lower bound | {m['robot_over_lower_bound']} "
        f"| <= {t['robot_over_lower_bound']} |",
        "",
        "The lower bound: straight joint-space lines between the configurations the run "
        "reached, at the joint speed limits, with no acceleration; and the least thinking any "
        "run needs, at the rates the run is charged at (one detector frame, one localisation, "
        f"one marker frame, and {CHECKS_PER_S:,} collision checks a second to show those "
        f"lines free at a {100 * MAX_RESOLUTION:.0f} cm step).",
        "",
    ]
