"""The state machine in a recording: its structure once, as Mermaid text, and the active state.

``top_app.engine.export.to_mermaid`` draws from ``Container.structure()``; the recorder gets the
structure as plain data (what viewers get), so it hands ``to_mermaid`` a stand-in whose
``structure()`` returns that data. The active state goes to a text log (one line per change)
and to a state-change lane, which rerun's state timeline view draws as coloured spans.
"""

from __future__ import annotations

from typing import Any

import rerun as rr

from top_app.engine.export import to_mermaid


class _Structure:
    """A stand-in for a container: all ``to_mermaid`` reads is ``structure()``."""

    def __init__(self, data: dict[str, Any]) -> None:
        self._data = data

    def structure(self) -> dict[str, Any]:
        return self._data


def structure_of(machine: Any) -> dict[str, Any]:
    """``machine`` as structure data: a container (anything with ``structure()``) or the data."""
    return machine.structure() if callable(getattr(machine, "structure", None)) else machine


def structure_document(structure: dict[str, Any]) -> rr.TextDocument:
    """Markdown with the machine as a Mermaid diagram (readable as text where not rendered)."""
    try:
        body = to_mermaid(_Structure(structure))  # type: ignore[arg-type]
    except (KeyError, TypeError, AttributeError) as exc:  # not a container's structure
        body = f"%% to_mermaid failed: {exc!r}\n{structure!r}\n"
    title = structure.get("label", "machine") if isinstance(structure, dict) else "machine"
    text = f"# {title}\n\n```mermaid\n{body}```\n"
    return rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN)


def active_archetypes(active_path: str | None) -> tuple[rr.TextLog, rr.StateChange]:
    """A log line and a state change for the newly active state (None: the machine is idle)."""
    if active_path is None:
        return rr.TextLog("(idle)", level=rr.TextLogLevel.DEBUG), rr.StateChange.cleared()
    return rr.TextLog(active_path, level=rr.TextLogLevel.INFO), rr.StateChange(state=active_path)
