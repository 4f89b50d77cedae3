"""``top bench``: measure side by side, print the table, write bench.json and bench.md."""

from __future__ import annotations

import argparse

from top_app.commands.paths import output_dir
from top_app.run_dir import make_run_dir


def bench(args: argparse.Namespace) -> int:
    from top_app.bench.runner import run_bench, to_markdown

    if args.out:
        output_dir(args.out, "--out")
    out = make_run_dir("bench", args.out)
    results = run_bench(out, args.quick)
    print(to_markdown(results), end="")
    print(f"\nwrote {out / 'bench.json'} and {out / 'bench.md'}")
    return 0
