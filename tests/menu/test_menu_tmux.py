"""``top menu`` in a real terminal (tmux): typed commands, a settings dialogue, and Ctrl-C."""

from __future__ import annotations

import re

import pytest
from menu_terminal import TmuxMenu

PROMPT = "top> "


@pytest.fixture
def menu():
    started: list[TmuxMenu] = []

    def start(*args: str) -> TmuxMenu:
        m = TmuxMenu(*args)
        started.append(m)
        return m

    yield start
    for m in started:
        m.close()


def test_typed_info_and_settings_then_quit(menu):
    m = menu()
    m.wait_for(PROMPT, timeout=60)
    m.type_line("i")
    m.wait_for("last outcome: none yet")
    m.type_line("c")
    m.wait_for("setting number (Enter: back)> ")
    m.type_line("6")
    m.wait_for("new detection threshold [0.5]: ")
    m.type_line("0.35")
    m.wait_for("detection threshold = 0.35")
    m.type_line("7")
    m.wait_for("new approach offset")
    m.type_line("0.9")  # out of the schema's range: refused, and the menu goes on
    m.wait_for("refused: approach offset: 0.9 is out of range")
    m.type_line("1")
    m.wait_for("new target object [card]: ")
    m.type_line("coin")
    m.wait_for("target object = coin")
    m.type_line("")  # back to the main menu
    m.wait_for(PROMPT, count=2)
    m.type_line("i")
    m.wait_for("task: target coin")
    m.type_line("q")
    screen = m.wait_for("EXIT=")
    assert "QUIT: bye" in screen
    assert "EXIT=0" in screen
    assert "Traceback" not in screen


def test_ctrl_c_preempts_a_long_handover_and_the_menu_comes_back(menu):
    m = menu("--mission", "missions/demo.yaml")
    m.wait_for(PROMPT, timeout=60)
    m.type_line("f")
    m.wait_for("FIND_OBJECT: found")
    m.type_line("p")
    m.wait_for("PICK_UP: picked")
    # nobody is there to take it: with a long timeout the handover waits for minutes
    m.type_line("c")
    m.wait_for("setting number (Enter: back)> ")
    m.type_line("8")
    m.wait_for("new handover timeout")
    m.type_line("3000")
    m.wait_for("handover timeout = 3000")
    m.type_line("")
    m.type_line("h")
    m.wait_for("HANDOVER: running HANDOVER")
    m.keys("C-c")
    screen = m.wait_until(
        lambda t: "interrupted" in t and PROMPT in t[t.rindex("interrupted") :],
        "'interrupted' and the prompt after it",
    )
    assert re.search(r"HANDOVER --preempted--> preempted\s+\[t=\d+\.\d\d s\]", screen)
    stopped_at = float(re.search(r"HANDOVER: interrupted \(([\d.]+) s robot time", screen)[1])
    assert stopped_at < 3000  # far from the timeout: the wait was cut short
    # the robot stands still: robot time does not move between two INFOs
    m.type_line("i")
    first = m.wait_for("last outcome: HANDOVER: interrupted")
    m.type_line("i")
    second = m.wait_for("last outcome: HANDOVER: interrupted", count=2)
    times = re.findall(r"robot time: ([\d.]+) s", second)
    assert len(times) >= 2 and times[-1] == times[-2], first
    assert "pressure sensor true" in second[second.rindex("INFO") :]  # still holding the card
    # Ctrl-C at the prompt quits cleanly
    m.keys("C-c")
    screen = m.wait_for("EXIT=")
    assert "QUIT: bye" in screen
    assert "EXIT=0" in screen
    assert "Traceback" not in screen
