"""``top``: the command line. Each sub-command lives in its own module; this file only wires
them to argparse. Bad input exits with code 2 and a message naming what was wrong."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from top_app import commands, interrupts
from top_app.missions.errors import MissionError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="top",
        description="TOP, the Tiny Objects Program: find, pick and place tiny flat objects with "
        "a simulated HSR-like robot's suction cup.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    demo = sub.add_parser(
        "demo", help="run the default mission headless; writes a report and a rerun recording"
    )
    demo.add_argument("--out", metavar="DIR", help="output folder (default runs/demo-<time>/)")
    demo.add_argument("--seed", type=int, help="override the mission's seed")
    demo.add_argument("--quiet", action="store_true", help="do not print transitions")
    demo.set_defaults(func=commands.demo)

    tour = sub.add_parser("tour", help="tour the state-machine engine alone (no robot)")
    tour.add_argument("--out", metavar="DIR", help="output folder (default runs/tour-<time>/)")
    tour.add_argument("--quiet", action="store_true", help="do not print transitions")
    tour.set_defaults(func=commands.tour)

    bench = sub.add_parser(
        "bench", help="measure speed targets side by side; writes bench.json and bench.md"
    )
    bench.add_argument("--quick", action="store_true", help="short run for everyday use")
    bench.add_argument("--out", metavar="DIR", help="output folder (default runs/bench-<time>/)")
    bench.set_defaults(func=commands.bench)

    scene = sub.add_parser(
        "scene",
        help="write pictures of a mission's world (head camera "
        "view and overview) without running it",
    )
    scene.add_argument("mission", metavar="MISSION.yaml")
    scene.add_argument("--out", metavar="DIR", required=True, help="folder for the PNG files")
    scene.add_argument("--seed", type=int, default=None, help="override the mission's seed")
    scene.set_defaults(func=commands.scene)

    ds = sub.add_parser("dataset", help="render a labelled detection data set (COCO JSON)")
    ds.add_argument("--out", metavar="DIR", required=True)
    ds.add_argument("--images", type=int, required=True)
    ds.add_argument("--seed", type=int, default=0)
    ds.add_argument(
        "--split",
        choices=["train", "heldout"],
        default="train",
        help="heldout over-represents the hard cases, from other seeds",
    )
    ds.add_argument("--workers", type=int, default=2, help="parallel render processes")
    ds.add_argument(
        "--scenes",
        choices=["tables", "piles", "work_table"],
        default="tables",
        help="objects on tables, piles in bins settled by physics (3 views a pile), or M5 "
        "bolts dropped on a work table under the hand camera (classes bolt, bolt_head)",
    )
    ds.set_defaults(func=commands.dataset)

    tr = sub.add_parser(
        "train-detector",
        help="train the detector from scratch on the CPU, "
        "then evaluate it and write its model card",
    )
    tr.add_argument(
        "--data",
        metavar="DIR",
        nargs="+",
        required=True,
        help="one or more data sets (top dataset --out), e.g. tables and piles",
    )
    tr.add_argument("--out", metavar="DIR", default="models/detector/")
    tr.add_argument("--epochs", type=int, default=14)
    tr.add_argument("--batch", type=int, default=16)
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--width", type=int, default=32, help="TinyTOP's width (default 32)")
    tr.add_argument(
        "--crop",
        type=int,
        nargs=2,
        metavar=("H", "W"),
        default=[256, 320],
        help="training crops, multiples of 32 (default 256 320; 224 288 fits the hand camera)",
    )
    tr.add_argument(
        "--threads",
        type=int,
        default=2,
        help="torch threads (default 2; on a machine busy with other work 1 can be far faster)",
    )
    tr.set_defaults(func=commands.train_detector)

    ev = sub.add_parser(
        "eval-detector",
        help="mAP per class, centre error and latency of the detector and of the OpenCV baseline",
    )
    ev.add_argument(
        "--data",
        metavar="DIR",
        help="a data set (default: the shipped held-out set, regenerated deterministically)",
    )
    ev.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    ev.add_argument("--model", metavar="DIR", help="weights folder (default models/detector/)")
    ev.add_argument(
        "--write-card",
        action="store_true",
        help="store the held-out scores in the weights' config.json and rewrite MODEL_CARD.md",
    )
    ev.set_defaults(func=commands.eval_detector)

    cal = sub.add_parser(
        "calibrate-parts",
        help="learn the steel parts' single areas on the work table (models/two_stage/)",
    )
    cal.add_argument("--trials", type=int, default=20, help="drops per part (default 20)")
    cal.set_defaults(func=commands.calibrate_parts)

    graph = sub.add_parser("graph", help="export a state machine as Mermaid or Graphviz DOT")
    graph.add_argument(
        "--machine",
        choices=sorted(commands.MACHINES),
        default="mission",
        help="which machine to export (default: mission, the whole hierarchy)",
    )
    graph.add_argument("--format", choices=["mermaid", "dot", "png"], default="mermaid")
    graph.add_argument("--out", metavar="FILE", help="write to FILE instead of standard output")
    graph.set_defaults(func=commands.graph)

    run = sub.add_parser("run", help="run a mission file in the simulator")
    run.add_argument("mission", metavar="MISSION.yaml")
    run.add_argument("--seed", type=int, help="override the mission's seed")
    run.add_argument("--report", metavar="FILE.json", help="default: runs/<mission>-<time>/")
    run.add_argument("--record", metavar="FILE.rrd", help="default: runs/<mission>-<time>/")
    run.add_argument("--no-record", action="store_true", help="write no rerun recording")
    live = run.add_mutually_exclusive_group()
    live.add_argument("--viewer", action="store_true", help="spawn a rerun viewer, stream live")
    live.add_argument("--connect", metavar="ADDR", help="stream to a running rerun viewer")
    run.add_argument("--out", metavar="DIR", help="folder for the default report and recording")
    run.add_argument("--quiet", action="store_true", help="print only the result")
    run.add_argument("--gui", action="store_true", help="open pybullet's window (needs a display)")
    run.add_argument(
        "--repeat",
        type=int,
        default=1,
        metavar="N",
        help="run N times and say whether every report (less its wall-clock fields) is "
        "identical, naming the first difference; run k writes report-k.json",
    )
    run.set_defaults(func=commands.run)

    exp = sub.add_parser(
        "experiments",
        help="the thesis's experiments 1-5 and an extended set; writes report.md, "
        "results.json and a chart",
    )
    exp.add_argument("--out", metavar="DIR", help="default: runs/experiments-<time>/")
    exp.add_argument(
        "--trials",
        type=int,
        default=5,
        metavar="N",
        help="tries per fixed layout (default 5, as the thesis)",
    )
    exp.add_argument(
        "--random",
        type=int,
        default=0,
        metavar="N",
        help="randomised tries per experiment (default 0)",
    )
    exp.add_argument("--seed", type=int, default=0, metavar="S", help="base seed (default 0)")
    exp.add_argument("--workers", type=int, default=1, metavar="W",
                     help="processes, or a local Ray instance's CPUs (default 1)")  # fmt: skip
    exp.add_argument("--variant", action="append", metavar="NAME=FILE.yaml",
                     help="run every try again with FILE's settings over its own and compare "
                     "them pair by pair (repeatable)")  # fmt: skip
    exp.add_argument("--backend", choices=("local", "ray"), default="local",
                     help="local: this process or a pool of --workers; ray: every try a Ray "
                     "task (default local)")  # fmt: skip
    exp.add_argument("--address", metavar="auto|HOST:PORT",
                     help="with --backend ray: join this Ray cluster (default: start a local "
                     "instance of --workers CPUs)")  # fmt: skip
    exp.add_argument("--only", metavar="NAME", help="one experiment (or NAME,NAME,...)")
    exp.set_defaults(func=commands.experiments)

    menu = sub.add_parser("menu", help="the thesis's terminal menu: single states by hand")
    menu.add_argument("--mission", metavar="FILE", help="default: missions/demo.yaml")
    menu.add_argument("--seed", type=int, help="override the mission's seed")
    menu.set_defaults(func=commands.menu)

    val = sub.add_parser("validate", help="check maps and missions without running them")
    val.add_argument("files", nargs="+", metavar="FILE")
    val.set_defaults(func=commands.validate)
    return parser


def _plain_logs() -> None:
    """No terminal colour codes in what goes to a file or a pipe (rerun's Rust logger and
    anything else that honours NO_COLOR)."""
    if not sys.stderr.isatty():
        os.environ.setdefault("NO_COLOR", "1")
        os.environ.setdefault("RUST_LOG_STYLE", "never")


def main(argv: Sequence[str] | None = None) -> int:
    """Exit codes: see README ("Exit codes"); 2 for bad input, 130 when a signal came before
    any work started."""
    interrupts.reset()
    interrupts.install()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
    except KeyboardInterrupt:
        print("top: interrupted", file=sys.stderr)
        return 130
    _plain_logs()
    code = _run(args)
    if interrupts.last_signal() is not None and argv is None:  # a process, not a test's call
        interrupts.ignore_from_now()
    if interrupts.abandoned():  # a thread still runs the robot: end without finalising
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _run(args: argparse.Namespace) -> int:
    try:
        return int(args.func(args) or 0)
    except (commands.BadInput, MissionError) as exc:
        print(f"top {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"top {args.command}: interrupted ({interrupts.last_signal() or 'SIGINT'})",
              file=sys.stderr)  # fmt: skip
        return 130


if __name__ == "__main__":
    sys.exit(main())
