"""Driving ``top menu`` from the tests: as a subprocess with piped input, and in tmux.

tmux runs the menu in a real pseudo-terminal, so the keys the tests send are typed keys
(Ctrl-C included, delivered as SIGINT by the terminal) and the screen is what a user would see.
Every tmux server gets its own socket, so tests never touch a user's tmux.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
import time
import uuid
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TOP = Path(sys.executable).parent / "top"
TMUX = "/usr/bin/tmux"


def top_command(*args: str) -> list[str]:
    if TOP.exists():
        return [str(TOP), *args]
    return [sys.executable, "-m", "top_app", *args]


def run_piped(stdin: str, *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        top_command(*args),
        input=stdin,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
    )


class TmuxMenu:
    """``top menu`` in a detached tmux session of a fixed size; ``close()`` kills it."""

    def __init__(self, *args: str, width: int = 160, height: int = 50) -> None:
        self.socket = f"top-menu-test-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        command = " ".join(shlex.quote(a) for a in top_command("menu", *args))
        # the pane stays after the menu ends, so its exit code can be read off the screen
        shell = f"cd {shlex.quote(str(ROOT))} && {command}; echo EXIT=$?; sleep 120"
        self._tmux(
            "-f", "/dev/null", "new-session", "-d", "-s", "menu",
            "-x", str(width), "-y", str(height), shell,
        )  # fmt: skip
        self._tmux("set-option", "-t", "menu", "history-limit", "20000")

    def _tmux(self, *args: str) -> str:
        done = subprocess.run(
            [TMUX, "-L", self.socket, *args], capture_output=True, text=True, timeout=10
        )
        if done.returncode != 0:
            raise RuntimeError(f"tmux {args[0]} failed: {done.stderr.strip()}")
        return done.stdout

    def keys(self, *keys: str) -> None:
        """Send keys as tmux names them: literal text, ``Enter``, ``C-c``."""
        self._tmux("send-keys", "-t", "menu", *keys)

    def type_line(self, text: str) -> None:
        if text:
            self._tmux("send-keys", "-t", "menu", "-l", text)
        self.keys("Enter")

    def screen(self) -> str:
        """Everything the pane printed, scrollback included, lines joined as printed."""
        return self._tmux("capture-pane", "-p", "-J", "-t", "menu", "-S", "-", "-E", "-")

    def wait_until(self, check: Callable[[str], bool], what: str, timeout: float = 30.0) -> str:
        deadline = time.monotonic() + timeout
        while True:
            text = self.screen()
            if check(text):
                return text
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out waiting for {what}; the screen:\n{text}")
            time.sleep(0.1)

    def wait_for(self, needle: str, count: int = 1, timeout: float = 30.0) -> str:
        """Wait until ``needle`` has appeared ``count`` times."""
        return self.wait_until(lambda t: t.count(needle) >= count, repr(needle), timeout)

    def close(self) -> None:
        subprocess.run([TMUX, "-L", self.socket, "kill-server"], capture_output=True, timeout=10)
