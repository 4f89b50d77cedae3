"""SETTINGS: what the user may change between commands, each value checked before it is used.

The values live in :class:`MenuSettings`; :func:`apply_settings` hands them to the robot's
workers and states (``RobotApp.configure``), so a change takes effect at the next command. Each
setting's parser refuses bad input with a message (:class:`BadValue`), never with a traceback.
The ranges are the mission schema's, so what the menu accepts a mission file would accept too.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from states.context import Bounds
from top_app.menu.io import MenuIO
from top_app.menu.parsing import BadValue, parse_choice, parse_float, parse_int
from top_app.missions.schema import PLANNER_NAMES
from top_app.robot.types import AfterPick
from top_app.settings import DEFAULTS

TARGETS = ("card", "box", "coin")
AFTER_PICK = tuple(a.value for a in AfterPick if a != AfterPick.FIND)


def planners() -> tuple[str, ...]:
    return PLANNER_NAMES


@dataclass
class MenuSettings:
    target: str = "card"
    then: str = "hold"
    planner: str = DEFAULTS.planner
    planning_time_s: float = DEFAULTS.planning_time_s
    planning_attempts: int = DEFAULTS.planning_attempts
    detection_threshold: float = DEFAULTS.detection_threshold
    approach_offset_m: float = DEFAULTS.approach_offset_m
    handover_timeout_s: float = Bounds.handover_timeout_s


@dataclass(frozen=True)
class Setting:
    field: str
    title: str
    parse: Callable[[str], Any]
    unit: str = ""


SETTINGS: tuple[Setting, ...] = (
    Setting("target", "target object", lambda t: parse_choice(t, "target object", TARGETS)),
    Setting(
        "then", "after-pick action", lambda t: parse_choice(t, "after-pick action", AFTER_PICK)
    ),
    Setting("planner", "planner", lambda t: parse_choice(t, "planner", planners())),
    Setting(
        "planning_time_s",
        "planning time",
        lambda t: parse_float(t, "planning time", 0.0, 60.0, low_open=True),
        "s",
    ),
    Setting("planning_attempts", "planning attempts", lambda t: parse_int(t, "attempts", 1, 50)),
    Setting(
        "detection_threshold",
        "detection threshold",
        lambda t: parse_float(t, "detection threshold", 0.0, 1.0),
    ),
    Setting(
        "approach_offset_m",
        "approach offset",
        lambda t: parse_float(t, "approach offset", 0.0, 0.5),
        "m",
    ),
    Setting(
        "handover_timeout_s",
        "handover timeout",
        lambda t: parse_float(t, "handover timeout", 0.0, 3600.0, low_open=True),
        "s",
    ),
)


def set_value(settings: MenuSettings, setting: Setting, text: str) -> MenuSettings:
    """A copy of ``settings`` with ``setting`` parsed from ``text`` (or :class:`BadValue`)."""
    return dataclasses.replace(settings, **{setting.field: setting.parse(text.strip())})


def describe(settings: MenuSettings) -> list[str]:
    return [
        f"  {i}  {s.title:<20} {getattr(settings, s.field)}{' ' + s.unit if s.unit else ''}"
        for i, s in enumerate(SETTINGS, 1)
    ]


def choose_setting(text: str) -> Setting:
    """A setting by its number or its field name."""
    for i, s in enumerate(SETTINGS, 1):
        if text in (str(i), s.field):
            return s
    raise BadValue(f"no setting {text!r}: give a number from 1 to {len(SETTINGS)}")


def settings_menu(
    io: MenuIO,
    settings: MenuSettings,
    on_change: Callable[[MenuSettings], None] | None = None,
) -> MenuSettings:
    """Ask for settings to change until an empty line (or end of input); the new settings.

    Each accepted value is handed to ``on_change`` at once, so a Ctrl-C in the sub-menu keeps
    what was already accepted."""
    while True:
        io.say("SETTINGS")
        io.say("\n".join(describe(settings)))
        key = io.read("setting number (Enter: back)> ")
        if not key:
            return settings
        try:
            setting = choose_setting(key)
        except BadValue as exc:
            io.say(f"  {exc}")
            continue
        text = io.read(f"  new {setting.title} [{getattr(settings, setting.field)}]: ")
        if not text:
            io.say("  unchanged")
            continue
        try:
            settings = set_value(settings, setting, text)
        except BadValue as exc:
            io.say(f"  refused: {exc}")
            continue
        except Exception as exc:  # a bug must not drop out of the sub-menu: the next lines
            io.say(f"  refused: error: {type(exc).__name__}: {exc}")  # are settings input
            continue
        io.say(f"  {setting.title} = {getattr(settings, setting.field)}")
        if on_change is not None:
            on_change(settings)


def settings_from_app(app: Any) -> MenuSettings:
    """The settings the mission started with (its first task gives target and action)."""
    from top_app.mission_run.setup import task_plans

    tools, ctx = app.tools.settings, app.ctx
    target, then = "card", "hold"
    for plan in task_plans(app.mission):
        if plan.problem is None and plan.target in TARGETS:
            target = plan.target
            then = plan.then.value if plan.then != AfterPick.FIND else AfterPick.HOLD.value
            break
    return MenuSettings(
        target,
        then,
        tools.planner,
        tools.planning_time_s,
        tools.planning_attempts,
        tools.detection_threshold,
        tools.approach_offset_m,
        ctx.bounds.handover_timeout_s,
    )


def apply_settings(app: Any, settings: MenuSettings) -> None:
    """Hand the settings to every worker and state (``target`` and ``then`` go to the task)."""
    motion = dataclasses.replace(
        app.tools.settings,
        planner=settings.planner,
        planning_time_s=settings.planning_time_s,
        planning_attempts=settings.planning_attempts,
        approach_offset_m=settings.approach_offset_m,
        detection_threshold=settings.detection_threshold,
    )
    app.configure(motion)
    app.ctx.bounds = dataclasses.replace(
        app.ctx.bounds, handover_timeout_s=settings.handover_timeout_s
    )
