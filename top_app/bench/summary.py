"""The bench's headline: each target figure beside its target and the previous bench run's.

Why: a speed claim needs the machine that made it and a baseline measured the same way. The
machine (CPU model, cores, load average at the start) and the commit are recorded in every
``bench.json``; the previous run is the newest ``bench.json`` under the runs folder made at
another commit, when there is one (a fresh clone has none, and says so).
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Figure:
    label: str
    path: tuple[str, ...]  # keys into bench.json
    target: float
    higher_is_better: bool
    unit: str = ""
    percent: bool = False  # a share, shown as a percentage

    def value(self, results: dict[str, Any]) -> float | None:
        node: Any = results
        for key in self.path:
            if not isinstance(node, dict) or key not in node:
                return None
            node = node[key]
        return None if node is None else float(node)

    def meets(self, value: float | None) -> bool | None:
        if value is None:
            return None
        return value >= self.target if self.higher_is_better else value <= self.target


#: the speed issue's targets (its table; all on the machine the bench runs on)
FIGURES = (
    Figure("engine transitions/s", ("engine", "transitions_per_s"), 50_000, True),
    Figure("physics steps/s, robot + 10 objects", ("sim", "steps_per_s"), 10_000, True),
    Figure("head render 640x480", ("sim", "render_ms_640x480"), 60.0, False, " ms"),
    Figure("head render 320x240", ("sim", "render_ms_320x240"), 30.0, False, " ms"),
    Figure("detector per 640x480 frame", ("detector", "ms_per_frame"), 30.0, False, " ms"),
    Figure(
        "planning: success within budget",
        ("planning", "variants", "informed-RRTstar", "success_within_budget"),
        1.0,
        True,
        percent=True,
    ),
    Figure(
        "planning: median",
        ("planning", "variants", "informed-RRTstar", "median_planning_s"),
        0.05,
        False,
        " s",
    ),
    Figure(
        "planning: p95",
        ("planning", "variants", "informed-RRTstar", "p95_planning_s"),
        0.3,
        False,
        " s",
    ),
    Figure("demo mission wall time", ("mission", "wall_s"), 8.0, False, " s"),
    Figure("demo robot time / lower bound", ("mission", "robot_over_lower_bound"), 1.5, False),
)


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args], capture_output=True, text=True, timeout=10, check=True
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()


def commit() -> str | None:
    """The checkout's commit, with ``+changes`` when the tree differs from it."""
    head = _git("rev-parse", "--short", "HEAD")
    if head is None:
        return None
    return head + ("+changes" if _git("status", "--porcelain", "--untracked-files=no") else "")


def cpu_model() -> str | None:
    """The CPU's model name, where the system says it (Linux's /proc/cpuinfo)."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def machine() -> dict[str, Any]:
    model = cpu_model()
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {
        "python": platform.python_version(),
        "processor": platform.machine(),
        "cpu": model or platform.processor() or None,
        "cores": os.cpu_count(),
        "load_average_at_start": None if load is None else [round(v, 2) for v in load],
    }


def previous(runs_root: Path, out: Path, this_commit: str | None) -> dict[str, Any] | None:
    """The headline figures of the newest other bench run under ``runs_root`` made at another
    commit: its path, commit, kind of run, machine, and each figure's value."""
    found = []
    for path in runs_root.glob("*/bench.json"):
        if path.parent.resolve() == out.resolve():
            continue
        try:
            results = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if results.get("commit") and results.get("commit") != this_commit:
            found.append((path.stat().st_mtime, path, results))
    if not found:
        return None
    _, path, results = max(found, key=lambda f: f[0])
    return {
        "path": str(path),
        "commit": results["commit"],
        "quick": results.get("quick"),
        "cpu": (results.get("machine") or {}).get("cpu"),
        "figures": {f.label: f.value(results) for f in FIGURES},
    }


def _fmt(value: float | None, unit: str, percent: bool = False) -> str:
    if value is None:
        return "-"
    if percent:
        return f"{100 * value:.0f} %"
    if abs(value) >= 1000:
        return f"{value:,.0f}{unit}"
    return f"{value:g}{unit}"


def markdown(results: dict[str, Any]) -> list[str]:
    m, before = results["machine"], results.get("previous")
    lines = [
        f"Machine: {m.get('cpu') or m['processor']}, {m.get('cores')} logical cores, Python "
        f"{m['python']}; load average at the start {m.get('load_average_at_start')}; commit "
        f"{results.get('commit') or 'unknown'}.",
        "",
    ]
    if before is None:
        lines += ["No earlier bench run at another commit in this runs folder.", ""]
        head = "| figure | this run | target | |"
        rule = "|---|---:|---:|---|"
    else:
        lines += [
            f"Previous: commit {before['commit']} ({before['path']}, "
            f"{'quick' if before['quick'] else 'full'} run; machine {before['cpu']}).",
            "",
        ]
        head = "| figure | this run | target | | previous |"
        rule = "|---|---:|---:|---|---:|"
    lines += [head, rule]
    for f in FIGURES:
        value = f.value(results)
        verdict = {True: "meets", False: "MISSES", None: "-"}[f.meets(value)]
        sign = ">=" if f.higher_is_better else "<="
        shown, target = _fmt(value, f.unit, f.percent), _fmt(f.target, f.unit, f.percent)
        row = f"| {f.label} | {shown} | {sign} {target} | {verdict} |"
        if before is not None:
            row += f" {_fmt(before['figures'].get(f.label), f.unit, f.percent)} |"
        lines.append(row)
    return [*lines, ""]
