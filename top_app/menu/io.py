"""Line input and printed output of the terminal menu, behind one small interface.

The menu reads whole lines from standard input (a real terminal and a pipe alike) and prints
everything through :class:`MenuIO`, so tests drive it with :class:`ScriptedIO` and no terminal.
End of input is ``None``, never an exception: the caller decides that it means "quit".
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterable
from typing import TextIO


class MenuIO:
    """Reads answers and prints results. Printing is locked: hooks print from worker threads."""

    def __init__(self, stdin: TextIO | None = None, stdout: TextIO | None = None) -> None:
        self.stdin = stdin if stdin is not None else sys.stdin
        self.stdout = stdout if stdout is not None else sys.stdout
        self._lock = threading.Lock()
        try:
            self.interactive = self.stdin.isatty()
        except (AttributeError, ValueError):
            self.interactive = False

    def say(self, text: str = "") -> None:
        with self._lock:
            self.stdout.write(text + "\n")
            self.stdout.flush()

    def read(self, prompt: str) -> str | None:
        """One line without its newline, stripped; ``None`` at end of input.

        With piped input the line is echoed after the prompt, so a transcript reads like a
        session typed at the terminal.
        """
        with self._lock:
            self.stdout.write(prompt)
            self.stdout.flush()
        line = self._readline()
        if line == "":
            self.say()
            return None
        text = line.rstrip("\r\n")
        if not self.interactive:
            self.say(text)
        return text.strip()

    def _readline(self) -> str:
        return self.stdin.readline()


class ScriptedIO(MenuIO):
    """Answers from a list, output kept in :attr:`lines` (for tests without a terminal)."""

    def __init__(self, answers: Iterable[str]) -> None:
        self._answers = list(answers)
        self.lines: list[str] = []
        self._lock = threading.Lock()
        self.interactive = False

    def say(self, text: str = "") -> None:
        with self._lock:
            self.lines.extend(text.split("\n"))

    def read(self, prompt: str) -> str | None:
        if not self._answers:
            self.say(prompt)
            return None
        answer = self._answers.pop(0)
        self.say(prompt + answer)
        return answer.strip()

    @property
    def text(self) -> str:
        return "\n".join(self.lines)
