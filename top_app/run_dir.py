"""Where runs write their files: ``runs/<name>-<time>/`` unless the user names a folder."""

from __future__ import annotations

import time
from pathlib import Path

#: where runs write unless told otherwise
RUNS_ROOT = "runs"


def make_run_dir(name: str, out: str | None = None, root: str | Path = RUNS_ROOT) -> Path:
    """Create and return the output folder for one run."""
    if out:
        path = Path(out)
    else:
        stamp = time.strftime("%Y%m%d-%H%M%S")
        path = Path(root) / f"{name}-{stamp}"
        n = 1
        while path.exists():
            n += 1
            path = Path(root) / f"{name}-{stamp}-{n}"
    path.mkdir(parents=True, exist_ok=True)
    return path
