"""Comparing reports: what a seed promises is the same report, less its wall-clock fields.

Every field a run measures on the wall clock is named ``wall_time_s`` or ends in ``wall_s``
(``planning_wall_s``, ``detection_wall_s``, an experiment's ``wall_s``); everything else in a
report (transitions, robot times, scores, estimates, reasons) must be byte-identical for the
same mission and seed, on any machine's load and for any number of experiment workers.
"""

from __future__ import annotations

import json
from typing import Any


def is_wall_clock(key: str) -> bool:
    """Whether a report field is a wall-clock measure (it differs run to run)."""
    return key == "wall_time_s" or key.endswith("wall_s")


def without_wall_clock(value: Any) -> Any:
    """``value`` (a report, or any part of one) with every wall-clock field left out."""
    if isinstance(value, dict):
        return {k: without_wall_clock(v) for k, v in value.items() if not is_wall_clock(str(k))}
    if isinstance(value, list | tuple):
        return [without_wall_clock(v) for v in value]
    return value


def canonical(report: Any) -> str:
    """The report less its wall-clock fields as JSON text at full float precision (stricter
    than the report file, which rounds to 4 decimals), for a byte-for-byte comparison."""
    return json.dumps(without_wall_clock(report), indent=2, sort_keys=True, default=str)


def first_difference(a: Any, b: Any, path: str = "") -> str | None:
    """Where two reports (less their wall-clock fields) first differ, as ``path: a != b``;
    None if they are the same."""
    a, b = json.loads(canonical(a)), json.loads(canonical(b))
    return _diff(a, b, path)


def _diff(a: Any, b: Any, path: str) -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            where = f"{path}.{key}" if path else str(key)
            if key not in a or key not in b:
                side = "first" if key in a else "second"
                return f"{where}: only in the {side} report"
            found = _diff(a[key], b[key], where)
            if found:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list):
        for k, (x, y) in enumerate(zip(a, b, strict=False)):
            found = _diff(x, y, f"{path}[{k}]")
            if found:
                return found
        if len(a) != len(b):
            return f"{path}: {len(a)} entries != {len(b)}"
        return None
    if a != b:
        return f"{path}: {_short(a)} != {_short(b)}"
    return None


def _short(value: Any, limit: int = 120) -> str:
    text = json.dumps(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
