"""One robot in one simulated world, set up from a mission file: what ``top run`` and the
terminal menu both drive.

The simulator side (:class:`SimSession`, with the ground truth for scoring) and the robot's
side (its workers in a :class:`Toolbox`, and the :class:`TopContext` the states share) are
built together but stay apart: the robot's side gets only the map, the box model, the
settings and its own sensors.
"""

from __future__ import annotations

from dataclasses import dataclass

from actions.toolbox import Toolbox
from states.context import Bounds, TopContext
from top_app.mission_run.setup import (
    bin_models,
    box_model,
    fixture_models,
    motion_settings,
    robot_map,
)
from top_app.missions.loader import Mission
from top_app.plugins import loading as plugins
from top_app.settings import Settings
from top_app.sim.session import SimSession, start_session


@dataclass
class RobotApp:
    mission: Mission
    seed: int
    session: SimSession
    tools: Toolbox
    ctx: TopContext

    @property
    def robot(self):
        return self.session.robot

    def configure(self, settings: Settings) -> None:
        """New settings for every worker and state (the menu's SETTINGS)."""
        self.tools.configure(settings)

    def close(self) -> None:
        self.tools.close()
        self.session.close()


def build_app(
    mission: Mission, seed: int | None = None, bounds: Bounds | None = None, gui: bool = False
) -> RobotApp:
    """Start the world of ``mission`` and the robot's software on it (``gui``: pybullet's
    window too)."""
    from top_app.perception.detector.infer import BIN_MODEL_DIR, Detector
    from top_app.plugins.checked import CheckedDetector

    spec = mission.spec
    seed = spec.seed if seed is None else seed
    plugins.new_run()  # this run's plug-ins are its own: built afresh, as the world is
    session = start_session(mission, seed, gui=gui)
    bins = Detector(BIN_MODEL_DIR) if spec.world.bins else None
    settings = motion_settings(spec, seed)
    detector = Detector() if settings.detector == plugins.BUILTIN else None
    tools = Toolbox(session.robot, detector or CheckedDetector(settings.detector), settings, bins)
    ctx = TopContext(
        tools,
        robot_map(spec),
        box_model(spec),
        bins=bin_models(spec),
        fixtures=fixture_models(spec),
        bounds=bounds or Bounds(),
    )
    return RobotApp(mission, seed, session, tools, ctx)
