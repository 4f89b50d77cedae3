"""``top run MISSION.yaml`` and ``top validate FILE...``.

Exit codes: 0 when every task succeeded, 1 when a task failed or the run was interrupted once
it started (Ctrl-C, SIGTERM or SIGHUP, once or twice: the report and the recording are
written whole), 2 for bad input (a mission or map that does not load, with the file, key and
value named; an output path that cannot be written), 130 for a signal before the run started.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from top_app import interrupts
from top_app.commands.common import BadInput, check_seed
from top_app.commands.paths import output_dir, output_file
from top_app.run_dir import RUNS_ROOT, make_run_dir


def validate(args: argparse.Namespace) -> int:
    """Each file read and parsed once: a map if it has waypoints and no tasks, else a mission."""
    from top_app.missions.checks import warnings as mission_warnings
    from top_app.missions.loader import load_map, load_mission, load_yaml

    for name in args.files:
        path = Path(name)
        data = load_yaml(path)
        if isinstance(data, dict) and "waypoints" in data and "tasks" not in data:
            load_map(path, data)
            print(f"{name}: a valid map")
        else:
            mission = load_mission(path, data)
            tasks = len(mission.spec.tasks)
            nothing = ": nothing for top run to do, a world for top menu and top scene"
            print(f"{name}: a valid mission ({tasks} tasks{nothing if not tasks else ''})")
            for warning in mission_warnings(mission.spec):
                print(f"{name}: warning: {warning}")
    return 0


def _outputs(args: argparse.Namespace) -> None:
    """Every output path checked before anything runs (see :mod:`top_app.commands.paths`)."""
    if args.out:
        output_dir(args.out, "--out")
    elif args.report is None or (args.record is None and not args.no_record):
        output_dir(RUNS_ROOT, "the default output folder")
    if args.report:
        output_file(args.report, "--report")
    if args.record and not args.no_record:
        output_file(args.record, "--record")
        if args.report and os.path.abspath(args.report) == os.path.abspath(args.record):
            raise BadInput(f"--report and --record name the same file: {args.report}")


def _viewer(args: argparse.Namespace) -> str | None:
    """The ``--connect`` URL, or None when the viewer there does not answer (said once)."""
    from top_app.telemetry.viewer_address import reachable, viewer_url

    if not args.connect:
        return None
    try:
        url = viewer_url(args.connect)
    except ValueError as exc:
        raise BadInput(f"--connect: {exc}") from None
    if not reachable(url):
        print(
            f"top run: warning: no viewer answers at {url}; recording to the file only",
            file=sys.stderr,
        )
        return None
    return url


def run(args: argparse.Namespace) -> int:
    from top_app.missions.loader import load_mission

    check_seed(args.seed)
    repeat = getattr(args, "repeat", 1)
    if repeat < 1:
        raise BadInput(f"--repeat must be at least 1, got {repeat}")
    if getattr(args, "gui", False) and sys.platform.startswith("linux"):
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise BadInput("--gui opens a window and needs a display: DISPLAY is not set")
    _outputs(args)
    mission = load_mission(Path(args.mission))
    if not mission.spec.tasks and not args.quiet:
        print(f"{args.mission}: no tasks: the robot starts and there is nothing to do")
    args.connect = _viewer(args)
    out = None
    if args.report is None or args.record is None:
        out = make_run_dir(mission.spec.name, args.out, RUNS_ROOT)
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
        from top_app.robot.tools import tool

        urdf = tool(mission.spec.tool).urdf
        recorder = RunRecorder(mission.spec.name, record, args.viewer, args.connect, urdf)
    options = RunOptions(
        args.seed,
        report,
        None if args.no_record else record,
        quiet=args.quiet,
        gui=getattr(args, "gui", False),
    )
    result = MissionRun(mission, options, recorder).run()
    with interrupts.winding_down():  # the run is over: a late signal does not cut the result
        _print_result(result, report, record if recorder is not None else None, args.quiet)
    return result


def _print_result(result: dict, report: Path, record: Path | None, quiet: bool) -> None:
    """The result: with ``quiet`` one line, else every task's line and the files too."""
    if not quiet:
        for i, task in enumerate(result["tasks"]):
            scores = (task["score"] or {}).items()
            score = " ".join(f"{k}={v}" for k, v in scores if v is not None)
            why = f"  ({task['failure']})" if task["failure"] else ""
            print(f"task {i + 1} {task['task']}: {task['outcome']}  {score}{why}")
    ended = f" (interrupted by {result['interrupted_by']})" if "interrupted_by" in result else ""
    print(
        f"mission {result['mission']}: {result['outcome']}{ended} in "
        f"{result['wall_time_s']:.1f} s wall, {result['sim_time_s']:.1f} s robot time "
        f"({result.get('time', {}).get('thinking_s', 0.0):.1f} s of it thinking)"
    )
    if not quiet:
        print(f"report: {report}")
        if record is not None:
            print(f"recording: {record}")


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
