"""The ``top`` console script: the signal handlers go in before anything heavy is imported,
so Ctrl-C or SIGTERM during start-up ends with a line, not an import's traceback."""

from __future__ import annotations

import sys


def main() -> int:
    from top_app import interrupts

    interrupts.install()
    try:
        from top_app.cli import main as cli_main
    except KeyboardInterrupt:
        print("top: interrupted", file=sys.stderr)
        return 130
    return cli_main()
