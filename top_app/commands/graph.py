"""``top graph``: export a machine's structure as Mermaid, Graphviz DOT or a PNG picture.

PNG goes through Graphviz's ``dot`` layout, from the graphviz-pure package (a self-contained
port installed with TOP), so no system Graphviz is needed.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from top_app.commands.common import MACHINES, BadInput
from top_app.commands.paths import output_file
from top_app.engine import to_dot, to_mermaid
from top_app.output_files import write_atomic

FORMATS = ("mermaid", "dot", "png")


def _dot_program() -> str:
    local = Path(sys.executable).parent / "graphviz-pure"
    found = str(local) if local.exists() else shutil.which("graphviz-pure") or shutil.which("dot")
    if found is None:
        raise BadInput("--format png needs Graphviz: install graphviz-pure (make setup does)")
    return found


def render(machine_name: str, fmt: str) -> str | bytes:
    machine = MACHINES[machine_name]()
    if fmt == "mermaid":
        return to_mermaid(machine)
    dot = to_dot(machine)
    if fmt == "dot":
        return dot
    done = subprocess.run(
        [_dot_program(), "-Tpng"], input=dot.encode(), capture_output=True, check=False
    )
    if done.returncode != 0:
        raise RuntimeError(f"graphviz failed: {done.stderr.decode(errors='replace')}")
    return done.stdout


def write_graph(machine_name: str, fmt: str, out: Path) -> Path:
    data = render(machine_name, fmt)
    write_atomic(out, data)
    return out


def graph(args: argparse.Namespace) -> int:
    if args.format == "png" and not args.out:
        raise BadInput("--format png writes a file: give --out FILE.png")
    if args.out:
        output_file(args.out, "--out")
        print(f"wrote {write_graph(args.machine, args.format, Path(args.out))}")
    else:
        print(render(args.machine, args.format), end="")
    return 0
