"""results.json: every finished try, rewritten after each one.

Written atomically (a temporary file, then a rename) so that an interrupted run, or one
killed outright, leaves a whole file with every try that finished, never half of one.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from top_app.output_files import write_json

FORMAT = 1
DIGITS = 5  # floats in results.json are rounded to this many decimals


class ResultsFile:
    def __init__(self, path: Path, options: dict[str, Any], planned: int) -> None:
        self.path, self.options, self.planned = path, options, planned
        self.started = time.strftime("%Y-%m-%dT%H:%M:%S%z")

    def write(self, tries: list[dict[str, Any]], complete: bool = False) -> None:
        data = {
            "format": FORMAT,
            "started": self.started,
            "options": self.options,
            "planned_tries": self.planned,
            "finished_tries": len(tries),
            "complete": complete,
            "tries": tries,
        }
        write_json(self.path, data, digits=DIGITS, indent=1)


def read_results(path: Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text(encoding="utf-8"))
