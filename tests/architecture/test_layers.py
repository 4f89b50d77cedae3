"""The layer rules of docs/architecture.md, checked on the source: who may import what.

The robot decides from its sensors and its map only; simulator truth reaches scoring through
the ground-truth module alone. These checks make that separation a test, not a promise.
"""

from __future__ import annotations

import ast
import re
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


DOC = ROOT / "docs" / "architecture.md"
TOP_PACKAGES = ("top_app", "states", "actions")


def layer_table() -> dict[str, tuple[str, ...] | None]:
    """docs/architecture.md's import table: package -> what it may import from TOP (None:
    everything)."""
    text = DOC.read_text(encoding="utf-8")
    rows = text[text.index("| layer | package |") :].split("\n\n", 1)[0].splitlines()[2:]
    table: dict[str, tuple[str, ...] | None] = {}
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        allowed = tuple(re.findall(r"`([\w.]+)`", cells[2]))
        for package in re.findall(r"`([\w.]+)`", cells[1]):
            table[package] = None if cells[2] == "everything" else allowed
    return table


def module_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def row_of(module: str, table: dict) -> str | None:
    """The most specific row whose package holds ``module``."""
    rows = [p for p in table if module == p or module.startswith(p + ".")]
    return max(rows, key=len) if rows else None


def is_module(name: str) -> bool:
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def top_imports(path: Path) -> set[str]:
    """The TOP modules ``path`` imports (``from top_app.sim import textures`` names
    ``top_app.sim.textures`` too), relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = module_of(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([*package[: len(package) - node.level + 1], *filter(None, [base])])
            modules = {f"{base}.{a.name}" for a in node.names if is_module(f"{base}.{a.name}")}
            names |= modules or {base}
    return {n for n in names if n.split(".")[0] in TOP_PACKAGES}


def test_every_package_has_a_row_in_the_layer_table():
    table = layer_table()
    missing = sorted(
        {module_of(p) for p in sources(*TOP_PACKAGES) if row_of(module_of(p), table) is None}
        - {"top_app", "states", "actions"}  # the package markers themselves
    )
    assert missing == []


def test_every_import_is_one_the_layer_table_allows():
    table = layer_table()
    bad = []
    for path in sources(*TOP_PACKAGES):
        row = row_of(module_of(path), table)
        allowed = table.get(row) if row else ()
        if allowed is None:
            continue  # a front end: everything
        for name in sorted(top_imports(path)):
            target = row_of(name, table)
            if target == row or any(name == a or name.startswith(a + ".") for a in allowed):
                continue
            if name in TOP_PACKAGES:
                continue  # the bare package (its __init__ holds no layer of its own)
            bad.append(f"{path.relative_to(ROOT)} ({row}) imports {name} ({target})")
    assert bad == []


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
    allowed = {
        "top_app/sim/session.py",
        "top_app/sim/ground_truth.py",
        "top_app/scoring/tasks.py",
        "top_app/scoring/bins.py",
        "top_app/scoring/two_stage.py",
        "top_app/scoring/fixture.py",
    }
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
