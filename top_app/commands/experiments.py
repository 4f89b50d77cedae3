"""``top experiments``: the thesis's chapter 5 experiments, and more, in the simulator.

Writes results.json after every try, and report.md and the chart when the run ends, however
it ends: Ctrl-C, SIGTERM or SIGHUP stops the tries and still writes both for the tries that
finished. Exit codes: 0 when every try ran (failed tries are results, not errors), 2 for bad
options, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from top_app import interrupts
from top_app.commands.common import BadInput
from top_app.commands.paths import output_dir
from top_app.run_dir import make_run_dir


def _names(only: str | None) -> list[str] | None:
    from top_app.experiments.catalog import EXPERIMENTS, known

    if only is None:
        return None
    names = [n.strip() for n in only.split(",") if n.strip()]
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown or not names:
        raise BadInput(f"unknown experiment {', '.join(unknown) or repr(only)}; known: {known()}")
    return names


def _check(args: argparse.Namespace) -> None:
    from top_app.missions.schema import MAX_SEED

    for key in ("trials", "random", "seed"):
        if getattr(args, key) < 0:
            raise BadInput(f"--{key} must be a non-negative integer, got {getattr(args, key)}")
    if args.seed > MAX_SEED:
        raise BadInput(f"--seed must be at most {MAX_SEED}, got {args.seed}")
    if args.workers < 1:
        raise BadInput(f"--workers must be at least 1, got {args.workers}")
    if args.trials == 0 and args.random == 0:
        raise BadInput("nothing to run: --trials 0 and --random 0")
    if args.address is not None and args.backend != "ray":
        raise BadInput(f"--address {args.address} needs --backend ray")


def experiments(args: argparse.Namespace) -> int:
    from top_app.experiments.catalog import build_tries, builtin_variants
    from top_app.experiments.chart import draw_chart
    from top_app.experiments.ray_backend import RayUnavailable
    from top_app.experiments.report_md import CHART, write_report
    from top_app.experiments.runner import run_tries
    from top_app.experiments.store import ResultsFile
    from top_app.experiments.variants import with_variants

    _check(args)
    if args.out:
        output_dir(args.out, "--out")
    variants = _variants(args.variant)
    tries = with_variants(build_tries(_names(args.only), args.trials, args.random, args.seed),
                          variants)  # fmt: skip
    out = make_run_dir("experiments", args.out)
    keys = ("trials", "random", "seed", "workers", "only", "backend", "address")
    options = {k: getattr(args, k) for k in keys}
    options["variants"] = {v.name: {"file": str(v.path), "settings": v.settings} for v in variants}
    store = ResultsFile(out / "results.json", options, len(tries))
    finished: list[dict] = []

    def keep(results: list[dict]) -> None:
        finished[:] = results
        store.write(results)

    wall0, complete = time.perf_counter(), False
    where = f"ray at {args.address}" if args.address else f"{args.workers} worker(s)"
    if args.backend == "ray" and not args.address:
        where += " on a local ray instance"
    print(f"{len(tries)} tries, {where}; writing to {out}", file=sys.stderr)
    try:
        run_tries(tries, args.workers, on_result=keep, backend=args.backend,
                  address=args.address)  # fmt: skip
        complete = True
    except KeyboardInterrupt:
        print("interrupted: writing the report of the finished tries", file=sys.stderr)
    except RayUnavailable as exc:
        raise BadInput(str(exc)) from exc
    finally:
        with interrupts.winding_down():  # a second signal does not cut the files short
            store.write(finished, complete, last=True)
            files = {**builtin_variants(tries), **{v.name: f"{v.path}: {v.settings}"
                                                    for v in variants}}  # fmt: skip
            meta = {"options": options, "started": store.started, "planned_tries": len(tries),
                    "complete": complete, "wall_s": time.perf_counter() - wall0,
                    "variants": files}  # fmt: skip
            write_report(out / "report.md", finished, meta)
            draw_chart(out / CHART, [r for r in finished if not r.get("variant")])
    _print_summary(out, finished)
    return 0 if complete else 130


def _variants(args: list[str] | None):
    from top_app.experiments.variants import BadVariant, parse_variants

    try:
        return parse_variants(args or [])
    except BadVariant as exc:
        raise BadInput(str(exc)) from exc


def _print_summary(out: Path, every: list[dict]) -> None:
    from top_app.experiments.series import group
    from top_app.experiments.variant_report import HEAD as VHEAD
    from top_app.experiments.variant_report import variant_rows

    results = [r for r in every if not r.get("variant")]

    for g in group(results):
        cells = " ".join(f"{c}={t.fraction()}" for c, t in g.totals.items())
        print(f"{g.experiment:18s} {g.series:6s} {len(g.results):3d} tries  {cells}")
    from top_app.experiments.bin_report import HEAD, experiment_row, is_bin

    bins = [r for r in results if is_bin(r)]
    for name in dict.fromkeys(r["experiment"] for r in bins):
        row = experiment_row(name, [r for r in bins if r["experiment"] == name])
        cells = "  ".join(f"{h}={v}" for h, v in zip(HEAD[2:], row[2:], strict=True))
        print(f"{name:18s} random {int(row[1]):3d} tries  {cells}")
    from top_app.experiments import two_stage_report as ts

    two = [r for r in results if ts.is_two_stage(r)]
    for name in dict.fromkeys(r["experiment"] for r in two):
        row = ts.experiment_row(name, [r for r in two if r["experiment"] == name])
        cells = "  ".join(f"{h}={v}" for h, v in zip(ts.HEAD[2:], row[2:], strict=True))
        print(f"{name:18s} random {int(row[1]):3d} tries  {cells}")
    for row in variant_rows(every):
        cells = "  ".join(f"{h}={v}" for h, v in zip(VHEAD[2:], row[2:], strict=True))
        print(f"{row[0]:18s} @{row[1]}  {cells}")
    print(f"report: {out / 'report.md'}\nresults: {out / 'results.json'}")
