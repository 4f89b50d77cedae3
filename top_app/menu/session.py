"""The state of one menu session: the robot app, the shared task userdata, the map, the
settings.

Single commands share one task's userdata (:mod:`states.task`), as the thesis's menu shares
its userdata, so PICK_UP picks what the last FIND_OBJECT found. START_STATEMACHINE runs on a
fresh one, which then becomes the shared one (INFO shows its detections, a later PICK_UP can
use its find).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from states.task import TaskRecord
from top_app.engine import UserData
from top_app.menu.io import MenuIO
from top_app.menu.map_draft import MapDraft
from top_app.menu.settings import MenuSettings, apply_settings, settings_from_app
from top_app.robot.types import AfterPick


@dataclass
class MenuSession:
    app: Any  # a RobotApp (app.robot, app.tools, app.ctx)
    io: MenuIO
    settings: MenuSettings = field(default_factory=MenuSettings)
    task: UserData = field(init=False)
    draft: MapDraft = field(init=False)
    last_outcome: str | None = None
    #: what the find worker saw at each look of the last find (its feedback)
    last_looks: list[dict[str, Any]] = field(default_factory=list)
    #: the two-stage commands' userdata (a TwoStageRecord's), started at their first use
    two_stage: UserData | None = None

    def __post_init__(self) -> None:
        self.task = self.new_task()
        mission = self.app.mission
        source = str(mission.map_path) if mission.map_path is not None else "mission map"
        self.draft = MapDraft.from_spec(mission.spec.map, source)
        previous = self.app.ctx.on_note

        def note(source: str, data: dict[str, Any], payload: Any = None) -> None:
            if source == "find" and isinstance(data, dict) and "look" in data:
                self.last_looks.append(dict(data))
            if previous is not None:
                previous(source, data, payload)

        self.app.ctx.on_note = note

    @staticmethod
    def start(app: Any, io: MenuIO) -> MenuSession:
        """A session with the settings the mission started with."""
        return MenuSession(app, io, settings_from_app(app))

    @property
    def robot(self) -> Any:
        return self.app.robot

    def new_task(self) -> UserData:
        return UserData(TaskRecord.start(self.settings.target, self.settings.then))

    def use_settings(self, settings: MenuSettings) -> None:
        """New settings for the robot; a new target starts a new task (the old find was of
        another object)."""
        old = self.settings
        self.settings = settings
        apply_settings(self.app, settings)
        if settings.target != old.target:
            self.task = self.new_task()
            self.io.say(f"  target is now {settings.target}: a new task (the last find is gone)")
        else:
            self.task.then = AfterPick(settings.then)

    def use_map(self, draft: MapDraft) -> None:
        """Rebuild the robot's map from the edited draft, for the next command."""
        self.draft = draft
        self.app.ctx.map = draft.robot_map()
