"""``top demo``: what ``make demo`` runs: the default mission, headless.

The robot picks the ID card from the desk and lays it into the storage box
(``missions/demo.yaml``); the report, the rerun recording and the machine's graph go to
``runs/demo-<time>/`` (or ``--out``). Both files are written however the run ends.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from top_app.commands.paths import output_dir
from top_app.run_dir import RUNS_ROOT, make_run_dir

DEMO_MISSION = Path(__file__).resolve().parents[2] / "missions" / "demo.yaml"


def demo(args: argparse.Namespace) -> int:
    from top_app.commands.common import check_seed
    from top_app.commands.run import run

    check_seed(args.seed)
    output_dir(args.out or RUNS_ROOT, "--out" if args.out else "the default output folder")
    out = make_run_dir("demo", args.out)
    run_args = argparse.Namespace(
        mission=str(DEMO_MISSION),
        seed=args.seed,
        report=str(out / "report.json"),
        record=str(out / "recording.rrd"),
        no_record=False,
        viewer=False,
        connect=None,
        out=str(out),
        quiet=args.quiet,
    )
    print(f"TOP demo: {DEMO_MISSION.name}, headless; writing to {out}/")
    code = run(run_args)
    from top_app.commands.graph import write_graph

    write_graph("mission", "mermaid", out / "machine.mmd")
    return code
