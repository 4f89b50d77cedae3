"""Machine events as plain data: what hooks receive and what viewers and reports record.

Events are frozen dataclasses of strings and floats, never pickles, so they can be written as
JSON lines, streamed to rerun or compared in tests.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

EventKind = Literal["start", "transition", "end"]


@dataclass(frozen=True, slots=True)
class MachineEvent:
    """A machine started, moved from one state to the next, or ended.

    ``machine`` is the path of the container that emitted it (``TOP`` or ``TOP/PICK``); for a
    transition, ``state`` is the child that finished, ``outcome`` what it returned and ``target``
    the next child's label or the container outcome it maps to. ``time`` is on the engine's clock.
    """

    kind: EventKind
    machine: str
    time: float
    state: str | None = None
    outcome: str | None = None
    target: str | None = None

    @property
    def state_path(self) -> str | None:
        """The full path of the state that finished, such as ``TOP/PICK_OBJECT``."""
        return None if self.state is None else f"{self.machine}/{self.state}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


Hook = Callable[[MachineEvent], None]


class EventLog:
    """A hook that keeps every event it is given, for reports, tests and replays."""

    def __init__(self) -> None:
        self.events: list[MachineEvent] = []

    def __call__(self, event: MachineEvent) -> None:
        self.events.append(event)

    def transitions(self) -> list[tuple[str, str, str]]:
        """(state path, outcome, target) for each transition, in order."""
        return [
            (e.state_path or "", e.outcome or "", e.target or "")
            for e in self.events
            if e.kind == "transition"
        ]

    def write_jsonl(self, path: str | Path) -> Path:
        """Write one JSON object per line, whole: to a temporary file beside ``path``, then
        renamed into place (an interrupted write leaves the old file or the new one)."""
        path = Path(path)
        tmp = path.with_name(f".{path.name}.tmp")
        with tmp.open("w", encoding="utf-8") as f:
            for e in self.events:
                f.write(json.dumps(e.to_dict()) + "\n")
        os.replace(tmp, path)
        return path
