"""The menu loop: print the menu, read a command letter, run it, until QUIT or end of input.

Ctrl-C means two things: during a command it stops that command (the job thread is preempted,
see :mod:`top_app.menu.jobs`, or a sub-menu is left) and the menu comes back; at the prompt it
quits, as end of input does, with exit code 0. SIGTERM and SIGHUP stop a running command as
Ctrl-C does and then end the menu, with exit code 1 (the session was ended, not quit).
"""

from __future__ import annotations

import sys
import traceback

from top_app import interrupts
from top_app.menu.commands import COMMANDS
from top_app.menu.parsing import BadValue
from top_app.menu.session import MenuSession

PROMPT = "top> "

MENU = """TOP menu (times are robot time, in simulated seconds; Ctrl-C stops a running command)
  s  START_STATEMACHINE   run the TOP machine for the target and after-pick action
  f  FIND_OBJECT          p  PICK_UP              l  LAY_DOWN
  h  HANDOVER             n  RETURN_TO_NEUTRAL    g  GAZE_AT_POINT
  a  ACTIVATE_SUCTION     d  DEACTIVATE_SUCTION
  m  MAP_SETTINGS         c  SETTINGS             i  INFO
  o  LOOK_INTO_BIN        b  BIN_TASK             (a mission's first bin task)
  w  SCAN_WORK_TABLE      t  TWO_STAGE_TASK       (a mission's first two-stage task)
  q  QUIT"""


def lookup(key: str):
    """A command by its letter or its thesis name (``f`` or ``FIND_OBJECT``), else None."""
    key = key.strip()
    entry = COMMANDS.get(key.lower())
    if entry is None:
        entry = next((e for e in COMMANDS.values() if e[0] == key.upper()), None)
    return entry


def menu_loop(session: MenuSession) -> int:
    """Run the menu until QUIT, end of input, Ctrl-C at the prompt (exit code 0), or SIGTERM
    or SIGHUP (1)."""
    io = session.io
    io.say(MENU)
    while True:
        if interrupts.terminated():
            io.say(f"QUIT: ended by {interrupts.last_signal()}")
            return 1
        try:
            key = io.read(PROMPT)
        except KeyboardInterrupt:
            io.say()
            if interrupts.terminated():
                continue
            key = None
        if key is None or key.lower() in ("q", "quit"):
            io.say("QUIT: bye")
            return 0
        if not key:
            continue
        entry = lookup(key)
        if entry is None:
            io.say(f"unknown command {key!r}")
            io.say(MENU)
            continue
        try:
            entry[1](session)
        except KeyboardInterrupt:
            io.say("interrupted")
        except BadValue as exc:
            io.say(f"{entry[0]}: {exc}")
        except Exception as exc:  # a bug in one command must not end the session
            io.say(f"{entry[0]}: error: {type(exc).__name__}: {exc}")
            traceback.print_exc(file=sys.stderr)
