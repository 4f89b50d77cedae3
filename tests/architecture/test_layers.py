"""The layer rules of docs/architecture.md, checked on the source: who may import what.

The robot decides from its sensors and its map only; simulator truth reaches scoring through
the ground-truth module alone. These checks make that separation a test, not a promise.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def sources(*folders: str, exclude: tuple[str, ...] = ()) -> list[Path]:
    files = []
    for folder in folders:
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if not any(rel.startswith(e) for e in exclude):
                files.append(path)
    assert files, folders
    return files


def offenders(files: list[Path], banned) -> list[str]:
    return [
        f"{p.relative_to(ROOT)} imports {name}"
        for p in files
        for name in imports_of(p)
        if banned(name)
    ]


def test_the_engine_uses_the_standard_library_only():
    """No ROS, no simulator, no third-party package inside the state-machine engine."""
    stdlib = set(sys.stdlib_module_names)
    bad = offenders(
        sources("top_app/engine"),
        lambda n: n.split(".")[0] not in stdlib and not n.startswith("top_app.engine"),
    )
    assert bad == []


def test_states_workers_perception_and_the_robot_interface_never_touch_the_simulator():
    """pybullet and top_app.sim stay behind the robot interface (data-set rendering aside)."""
    files = sources(
        "states",
        "actions",
        "top_app/perception",
        "top_app/robot",
        exclude=("top_app/perception/dataset",),
    )
    bad = offenders(files, lambda n: n.split(".")[0] == "pybullet" or n.startswith("top_app.sim"))
    assert bad == []


def test_planning_never_reads_the_simulation():
    """The planner checks collisions in its own pybullet client, filled from perception."""
    bad = offenders(sources("top_app/planning"), lambda n: n.startswith("top_app.sim"))
    assert bad == []


def test_ground_truth_is_read_only_where_outcomes_are_scored():
    """Only the session (which hands it over) and the scoring module import ground truth."""
    allowed = {"top_app/sim/session.py", "top_app/sim/ground_truth.py", "top_app/scoring.py"}
    files = [
        p
        for p in sources("top_app", "actions", "states")
        if p.relative_to(ROOT).as_posix() not in allowed
    ]
    bad = offenders(files, lambda n: n == "top_app.sim.ground_truth")
    assert bad == []


def test_the_robot_software_never_holds_the_truth():
    """No state, worker, perception or planning module so much as names the session's truth."""
    files = sources("states", "actions", "top_app/perception", "top_app/planning")
    bad = [
        str(p.relative_to(ROOT))
        for p in files
        if ".truth" in p.read_text(encoding="utf-8") or "GroundTruth" in p.read_text("utf-8")
    ]
    assert bad == []
