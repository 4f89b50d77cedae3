"""``top tour``: the state-machine engine on its own, without a robot.

A small machine that exercises every container (see ``top_app/engine_tour.py``): a quick way to
see the engine's transitions, hooks and preemption. Its report and transition log are written
even when the run fails or is interrupted.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from top_app.commands.paths import output_dir
from top_app.engine import EventLog, MachineEvent, UserData, to_mermaid
from top_app.output_files import write_json, write_text_atomic
from top_app.run_dir import make_run_dir


def _printer(t0: float):
    def hook(event: MachineEvent) -> None:
        if event.kind == "transition":
            print(
                f"  t={event.time - t0:6.3f}s  {event.state_path} --{event.outcome}--> "
                f"{event.target}"
            )

    return hook


def tour(args: argparse.Namespace) -> int:
    from top_app.engine_tour import build_tour

    if args.out:
        output_dir(args.out, "--out")
    out = make_run_dir("tour", args.out)
    tour = build_tour()
    log = EventLog()
    tour.add_hook(log)
    t0 = tour.clock.now()
    if not args.quiet:
        tour.add_transition_hook(_printer(t0))
    print(
        "TOP engine tour: nested machines, an Iterator, workers with feedback, a watchdog "
        "Concurrence (no robot)."
    )
    write_text_atomic(out / "machine.mmd", to_mermaid(tour))
    ud = UserData(deadline_s=0.2)
    report: dict[str, Any] = {"tour": "engine-tour", "outcome": "error"}
    started = time.perf_counter()
    try:
        report["outcome"] = tour.execute(ud)
        report["counted"] = ud.get("counted")
    except KeyboardInterrupt:
        report["outcome"] = "interrupted"
        raise
    finally:
        report["wall_time_s"] = round(time.perf_counter() - started, 4)
        report["transitions"] = [
            {
                "time_s": round(e.time - t0, 4),
                "state": e.state_path,
                "outcome": e.outcome,
                "to": e.target,
            }
            for e in log.events
            if e.kind == "transition"
        ]
        write_json(out / "report.json", report)
        log.write_jsonl(out / "events.jsonl")
        print(
            f"outcome: {report['outcome']}; report: {out / 'report.json'}; events: "
            f"{out / 'events.jsonl'}; graph: {out / 'machine.mmd'}"
        )
    return 0 if report["outcome"] == "succeeded" else 1
