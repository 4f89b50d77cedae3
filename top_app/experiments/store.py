"""results.json: every finished try, rewritten after each one.

Written atomically (a temporary file, then a rename) so that an interrupted run, or one
killed outright, leaves a whole file with every try that finished, never half of one.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

FORMAT = 1


def _clean(value: Any) -> Any:
    """JSON without NaN or infinities (not JSON), floats rounded to keep the file readable."""
    if isinstance(value, float):
        return round(value, 5) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    return value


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
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(_clean(data), indent=1) + "\n", encoding="utf-8")
        tmp.replace(self.path)


def read_results(path: Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text(encoding="utf-8"))
