"""SETTINGS: every bad value is refused with a message, good ones reach the robot's software."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from states.context import Bounds
from top_app.menu.io import ScriptedIO
from top_app.menu.parsing import BadValue
from top_app.menu.settings import (
    SETTINGS,
    MenuSettings,
    apply_settings,
    choose_setting,
    set_value,
    settings_menu,
)
from top_app.settings import Settings

BAD = [
    ("1", "mug", "target object: 'mug' is not one of card, box, coin"),
    ("2", "drop", "after-pick action: 'drop' is not one of lay_down, handover, hold"),
    ("3", "RRTfoo", "planner: 'RRTfoo' is not one of"),
    ("4", "0", "planning time: 0 is out of range"),
    ("4", "-2", "planning time: -2 is out of range"),
    ("4", "abc", "planning time: 'abc' is not a number"),
    ("4", "nan", "planning time: 'nan' is not a finite number"),
    ("5", "0", "attempts: 0 is out of range"),
    ("5", "2.5", "attempts: '2.5' is not a whole number"),
    ("5", "51", "attempts: 51 is out of range"),
    ("6", "1.5", "detection threshold: 1.5 is out of range"),
    ("6", "-0.1", "detection threshold: -0.1 is out of range"),
    ("7", "0.6", "approach offset: 0.6 is out of range"),
    ("8", "inf", "handover timeout: 'inf' is not a finite number"),
]


@pytest.mark.parametrize(("number", "text", "message"), BAD)
def test_a_bad_value_is_refused_with_a_message(number, text, message):
    io = ScriptedIO([number, text, ""])
    changes: list[MenuSettings] = []
    before = MenuSettings()
    after = settings_menu(io, before, changes.append)
    assert after == before and changes == []
    assert f"refused: {message}" in io.text
    with pytest.raises(BadValue, match=r"^" + message.split(":")[0]):
        set_value(before, choose_setting(number), text)


def test_good_values_are_taken_and_handed_on_at_once():
    io = ScriptedIO(["1", "coin", "3", "RRTConnect", "4", "2.5", "5", "3", "9", "6", " 0.3 ", ""])
    changes: list[MenuSettings] = []
    after = settings_menu(io, MenuSettings(), changes.append)
    assert (after.target, after.planner, after.planning_time_s) == ("coin", "RRTConnect", 2.5)
    assert (after.planning_attempts, after.detection_threshold) == (3, 0.3)
    assert len(changes) == 5 and changes[-1] == after
    assert "no setting '9': give a number from 1 to 8" in io.text


def test_an_empty_answer_keeps_the_value_and_end_of_input_leaves():
    io = ScriptedIO(["4", ""])  # no value, then end of input
    assert settings_menu(io, MenuSettings()) == MenuSettings()
    assert "unchanged" in io.text


def test_settings_reach_the_workers_and_the_states():
    seen = {}
    ctx = SimpleNamespace(bounds=Bounds())
    app = SimpleNamespace(
        tools=SimpleNamespace(settings=Settings(seed=7, padding_m=0.02)),
        ctx=ctx,
        configure=lambda motion: seen.update(motion=motion),
    )
    chosen = MenuSettings(
        planner="BITstar",
        planning_time_s=3.0,
        planning_attempts=2,
        detection_threshold=0.4,
        approach_offset_m=0.2,
        handover_timeout_s=5,
    )
    apply_settings(app, chosen)
    motion = seen["motion"]
    assert (motion.planner, motion.planning_time_s, motion.planning_attempts) == ("BITstar", 3.0, 2)
    assert motion.approach_offset_m == 0.2
    assert (motion.seed, motion.padding_m) == (7, 0.02)  # what the menu does not set is kept
    assert motion.detection_threshold == 0.4
    assert ctx.bounds.handover_timeout_s == 5


def test_every_setting_has_a_number_and_a_name():
    for i, s in enumerate(SETTINGS, 1):
        assert choose_setting(str(i)) is s and choose_setting(s.field) is s
