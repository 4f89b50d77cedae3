"""``top graph``: export a machine's structure as Mermaid or Graphviz DOT."""

from __future__ import annotations

import argparse
from pathlib import Path

from top_app.commands.common import MACHINES
from top_app.engine import to_dot, to_mermaid


def graph(args: argparse.Namespace) -> int:
    machine = MACHINES[args.machine]()
    text = to_mermaid(machine) if args.format == "mermaid" else to_dot(machine)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text, encoding="utf-8")
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0
