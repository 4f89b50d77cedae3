"""``top run MISSION.yaml`` and ``top validate FILE...``.

Exit codes: 0 when every task succeeded, 1 when a task failed (or the run was interrupted), 2
for bad input (a mission or map that does not load, with the file, key and value named).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from top_app.commands.common import BadInput
from top_app.run_dir import make_run_dir


def validate(args: argparse.Namespace) -> int:
    from top_app.missions.checks import warnings as mission_warnings
    from top_app.missions.loader import load_map, load_mission

    for name in args.files:
        path = Path(name)
        if not path.is_file():
            raise BadInput(f"{name}: no such file")
        text = path.read_text(encoding="utf-8", errors="replace")
        if _looks_like_map(text):
            load_map(path)
            print(f"{name}: a valid map")
        else:
            mission = load_mission(path)
            print(f"{name}: a valid mission ({len(mission.spec.tasks)} tasks)")
            for warning in mission_warnings(mission.spec):
                print(f"{name}: warning: {warning}")
    return 0


def _looks_like_map(text: str) -> bool:
    import yaml

    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        return False
    return isinstance(data, dict) and "waypoints" in data and "tasks" not in data


def run(args: argparse.Namespace) -> int:
    from top_app.missions.loader import load_mission

    path = Path(args.mission)
    if not path.is_file():
        raise BadInput(f"{args.mission}: no such mission file")
    if args.seed is not None and args.seed < 0:
        raise BadInput(f"--seed must be a non-negative integer, got {args.seed}")
    repeat = getattr(args, "repeat", 1)
    if repeat < 1:
        raise BadInput(f"--repeat must be at least 1, got {repeat}")
    if getattr(args, "gui", False) and sys.platform.startswith("linux"):
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise BadInput("--gui opens a window and needs a display: DISPLAY is not set")
    mission = load_mission(path)
    out = None
    if args.report is None or args.record is None:
        out = make_run_dir(mission.spec.name, args.out)
    report = Path(args.report) if args.report else out / "report.json"
    record = Path(args.record) if args.record else out / "recording.rrd"
    results = []
    for k in range(1, repeat + 1):
        if repeat > 1 and not args.quiet:
            print(f"run {k} of {repeat}")
        result = _run_once(mission, args, _numbered(report, k), _numbered(record, k))
        results.append(result)
        if result.get("error") == "interrupted":
            return 1
    ok = all(r["outcome"] == "succeeded" for r in results)
    reproducible = repeat == 1 or _say_whether_identical(results, report, args.quiet)
    return 0 if ok and reproducible else 1


def _numbered(path: Path, k: int) -> Path:
    """Run ``k`` of a repeat writes ``report-k.json`` beside the first run's ``report.json``."""
    return path if k == 1 else path.with_name(f"{path.stem}-{k}{path.suffix}")


def _run_once(mission, args: argparse.Namespace, report: Path, record: Path) -> dict:
    from top_app.mission_run.runner import MissionRun, RunOptions

    recorder = None
    if not args.no_record:
        from top_app.mission_run.telemetry import RunRecorder

        recorder = RunRecorder(mission.spec.name, record, args.viewer, args.connect)
    options = RunOptions(
        args.seed,
        report,
        None if args.no_record else record,
        quiet=args.quiet,
        gui=getattr(args, "gui", False),
    )
    result = MissionRun(mission, options, recorder).run()
    if not args.quiet:
        for i, task in enumerate(result["tasks"]):
            score = " ".join(f"{k}={v}" for k, v in task["score"].items() if v is not None)
            why = f"  ({task['failure']})" if task["failure"] else ""
            print(f"task {i + 1} {task['task']}: {task['outcome']}  {score}{why}")
        print(
            f"mission {result['mission']}: {result['outcome']} in {result['wall_time_s']:.1f} s "
            f"wall, {result['sim_time_s']:.1f} s robot time "
            f"({result.get('time', {}).get('thinking_s', 0.0):.1f} s of it thinking)"
        )
        print(f"report: {report}")
        if recorder is not None:
            print(f"recording: {record}")
    return result


def _say_whether_identical(results: list[dict], report: Path, quiet: bool) -> bool:
    """Whether every run's report (less its wall-clock fields) equals the first's; if not,
    says where they first differ."""
    from top_app.mission_run.compare import first_difference

    for k, result in enumerate(results[1:], start=2):
        diff = first_difference(results[0], result)
        if diff is not None:
            print(
                f"not reproducible: run {k} ({_numbered(report, k)}) differs from run 1 "
                f"({report}) at {diff}"
            )
            return False
    if not quiet:
        print(f"reproducible: all {len(results)} reports are identical (less wall-clock fields)")
    return True
