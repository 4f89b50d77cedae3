"""Where a recording goes: an .rrd file, a viewer this process starts, a viewer already running.

rerun 0.41 streams one recording to several sinks at once (``RecordingStream.set_sinks``), so a
run can be watched live and kept on disk. A viewer that cannot be reached does not lose the file,
but it costs time: ``set_sinks`` waits about 5 s for a gRPC connection, and closing waits about
5 s more before it drops what the viewer never got.
"""

from __future__ import annotations

import sys
from pathlib import Path

import rerun as rr

DEFAULT_VIEWER_PORT = 9876


def viewer_url(port: int = DEFAULT_VIEWER_PORT) -> str:
    """The gRPC address of a viewer on this machine (``rerun`` listens on it by default)."""
    return f"rerun+http://127.0.0.1:{port}/proxy"


def _rerun_executable() -> str | None:
    """The viewer installed beside this interpreter: a venv's bin/ is often not on PATH."""
    candidate = Path(sys.executable).with_name("rerun")
    return str(candidate) if candidate.is_file() else None


def spawn_viewer(port: int = DEFAULT_VIEWER_PORT) -> str:
    """Start a native viewer listening on ``port`` (or find one there); returns its URL."""
    rr.spawn(port=port, connect=False, executable_path=_rerun_executable())
    return viewer_url(port)


def make_sinks(
    path: Path | None, spawn: bool, connect: str | None, port: int = DEFAULT_VIEWER_PORT
) -> list[rr.FileSink | rr.GrpcSink]:
    """The sinks for the requested outputs; a URL named twice gets one sink."""
    sinks: list[rr.FileSink | rr.GrpcSink] = []
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        sinks.append(rr.FileSink(str(path)))
    urls: list[str] = []
    if spawn:
        urls.append(spawn_viewer(port))
    if connect and connect not in urls:
        urls.append(connect)
    sinks += [rr.GrpcSink(url) for url in urls]
    return sinks
