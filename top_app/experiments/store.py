"""results.json and results.jsonl: every finished try, kept as it finishes.

``results.jsonl`` gets each try as one line the moment it is handed over (appended and
flushed: a run killed outright keeps every try that finished). ``results.json`` is the whole
run, rewritten atomically (a temporary file, then a rename: never half a file); a sweep of
thousands of tries would spend its driver's time rewriting it after every one, so it is
rewritten after a try only once the time since the last rewrite is ``REWRITE_RATIO`` times what
that rewrite took (at most a tenth of the driver's time), after every try while a rewrite takes
under ``CHEAP_S``, and always when the run ends or stops. Only how often the file is written
depends on the clock, never what is in it.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from top_app.output_files import plain, write_json

FORMAT = 1
DIGITS = 5  # floats in results.json are rounded to this many decimals
#: results.json is rewritten once the time since the last rewrite is this many times its cost
REWRITE_RATIO = 10.0
CHEAP_S = 0.05  # a rewrite this quick is done after every try


class ResultsFile:
    def __init__(self, path: Path, options: dict[str, Any], planned: int) -> None:
        self.path, self.options, self.planned = path, options, planned
        self.lines = path.with_suffix(".jsonl")
        self.started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        self._streamed: set[Any] = set()
        self._last, self._cost = -float("inf"), 0.0
        self.lines.write_text("", encoding="utf-8")

    def write(
        self, tries: list[dict[str, Any]], complete: bool = False, last: bool = False
    ) -> None:
        """Hand over every try finished so far (``complete``: all of them, the run is over;
        ``last``: the run stopped, so results.json is rewritten now, whatever it costs)."""
        self._stream(tries)
        now = time.monotonic()
        due = self._cost < CHEAP_S or now - self._last >= REWRITE_RATIO * self._cost
        if not (complete or last or due):
            return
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
        self._last = time.monotonic()
        self._cost = self._last - now

    def _stream(self, tries: list[dict[str, Any]]) -> None:
        new = [t for t in tries if t.get("id", id(t)) not in self._streamed]
        if not new:
            return
        with self.lines.open("a", encoding="utf-8") as f:
            for t in new:
                f.write(json.dumps(plain(t, DIGITS)) + "\n")
                self._streamed.add(t.get("id", id(t)))
            f.flush()


def read_results(path: Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def read_streamed(path: Path) -> list[dict[str, Any]]:
    """The tries of a results.jsonl (those of a run killed before results.json caught up)."""
    text = Path(path).read_text(encoding="utf-8")
    return [json.loads(line) for line in text.splitlines() if line.strip()]
