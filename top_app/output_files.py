"""Writing result files whole or not at all: reports, results and tables.

A file is written to a temporary file in the same folder and renamed into place, so a run
that is interrupted or killed leaves the previous whole file or the new whole file, never half
of one. JSON is plain: floats rounded to keep it readable, NaN and infinities (not JSON) as
null, keys as strings.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def plain(value: Any, digits: int = 4) -> Any:
    """``value`` as JSON holds it: floats rounded to ``digits``, non-finite ones as None."""
    if isinstance(value, np.generic):  # a numpy scalar (a count summed from bools, an index)
        value = value.item()
    if isinstance(value, float):
        return round(value, digits) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): plain(v, digits) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v, digits) for v in value]
    return value


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8) to ``path`` through a temporary file in the same folder
    and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole (see :func:`write_atomic`)."""
    write_atomic(path, text)


def write_json(path: Path, data: Any, digits: int = 4, indent: int = 2) -> None:
    """``data`` as plain JSON (see :func:`plain`), written whole."""
    write_text_atomic(path, json.dumps(plain(data, digits), indent=indent) + "\n")
