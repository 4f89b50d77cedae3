"""The error of a mission or map file that cannot be used: light, so the CLI imports it at
start without pydantic."""

from __future__ import annotations

from pathlib import Path


class MissionError(Exception):
    """Bad mission or map input; the CLI prints it and exits with code 2."""

    def __init__(self, file: Path | str, message: str, key: str | None = None) -> None:
        self.file = str(file)
        self.key = key
        self.message = message
        where = f"{self.file}: {key}: " if key else f"{self.file}: "
        super().__init__(where + message)
