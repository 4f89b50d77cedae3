"""Output paths checked before any work starts.

A report path that names a folder, or lies below a regular file, or in a folder nobody may
write, used to surface as a traceback after the whole mission had run, losing the report.
Every command checks its output paths first, with these, and refuses a bad one as bad input
(exit 2) naming the option and the path. Nothing is created here: a folder that does not exist
yet is fine when it can be created.
"""

from __future__ import annotations

import os
from pathlib import Path

from top_app.commands.common import BadInput


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists (``.`` for a relative path with none)."""
    current = path
    while not os.path.lexists(current):
        parent = current.parent
        if parent == current:
            break
        current = parent
    return current


def _creatable(path: Path, option: str) -> None:
    """That ``path`` (absent) can be made: its nearest existing ancestor is a writable folder."""
    ancestor = _nearest_existing(path.parent if str(path.parent) else Path("."))
    if not ancestor.is_dir():
        raise BadInput(f"{option} {path}: {ancestor} is a file, not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise BadInput(f"{option} {path}: cannot write in {ancestor} (permission denied)")


def output_file(value: str | os.PathLike, option: str) -> Path:
    """A file a command will write: not a folder, and creatable or writable."""
    path = Path(value)
    if str(value).endswith(os.sep) or path.is_dir():
        raise BadInput(f"{option} {value}: is a folder; give a file name")
    if os.path.lexists(path):
        if not path.is_file():
            raise BadInput(f"{option} {value}: exists and is not a regular file")
        if not os.access(path, os.W_OK) or not os.access(path.parent, os.W_OK | os.X_OK):
            raise BadInput(f"{option} {value}: cannot be written (permission denied)")
        return path
    _creatable(path, option)
    return path


def output_dir(value: str | os.PathLike, option: str) -> Path:
    """A folder a command will write into: a writable folder, or one that can be created."""
    path = Path(value)
    if os.path.lexists(path):
        if not path.is_dir():
            raise BadInput(f"{option} {value}: exists and is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise BadInput(f"{option} {value}: cannot write in it (permission denied)")
        return path
    _creatable(path / "x", option)
    return path
