"""A running viewer's address as a user types it (``--connect``), checked before the run.

rerun takes ``rerun+http://HOST:PORT/proxy``; a bare ``HOST:PORT`` is what people type, so it
is accepted and completed. A viewer that is not listening would cost the run about 10 s of
gRPC waits (:mod:`top_app.telemetry.sinks`) and fill the log with its errors, so the address is
tried once before the run: unreachable, the run warns once and records to its file only.
"""

from __future__ import annotations

import re
import socket
from urllib.parse import urlsplit

_BARE = re.compile(r"^(?P<host>[A-Za-z0-9.\-]+|\[[0-9A-Fa-f:]+\]):(?P<port>\d+)$")
_SCHEMES = ("rerun+http", "rerun+https")


def viewer_url(text: str) -> str:
    """The gRPC URL ``text`` names; ValueError saying what is expected when it names none."""
    text = text.strip()
    expected = "expected rerun+http://HOST:PORT/proxy or HOST:PORT"
    bare = _BARE.match(text)
    if bare:
        host, port = bare["host"], int(bare["port"])
        url = f"rerun+http://{host}:{port}/proxy"
    else:
        parts = urlsplit(text)
        try:
            port = parts.port
        except ValueError:
            raise ValueError(f"{expected}, got {text!r} (a port is 1-65535)") from None
        if parts.scheme not in _SCHEMES or not parts.hostname or port is None:
            raise ValueError(f"{expected}, got {text!r}")
        url = text
    if not 0 < port < 65536:
        raise ValueError(f"{expected}, got {text!r} (a port is 1-65535)")
    return url


def reachable(url: str, timeout_s: float = 1.0) -> bool:
    """Whether something listens at the URL's host and port (one TCP connect)."""
    parts = urlsplit(url)
    try:
        with socket.create_connection((parts.hostname, parts.port), timeout=timeout_s):
            return True
    except OSError:
        return False
