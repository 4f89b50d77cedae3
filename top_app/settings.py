"""The knobs a user turns, with their defaults, defined once.

A mission's ``settings:`` (the schema takes its defaults from here), the menu's SETTINGS and
every worker and state read one :class:`Settings` object, built from the mission at start-up
and replaced whole when the menu changes it.
"""

from __future__ import annotations

from dataclasses import dataclass

from top_app.planning import planners


@dataclass(frozen=True)
class Settings:
    planner: str = planners.DEFAULT
    planning_time_s: float = 1.0
    planning_attempts: int = 1
    seed: int = 0
    padding_m: float = 0.01
    approach_offset_m: float = 0.10
    speed_scale: float = 1.0
    watch_path: bool = True
    watch_period_s: float = 0.1
    #: change of wrist force that stops a planned motion; 0 leaves contacts to the controllers'
    #: safety stop (a moving wrist's own inertia and gravity swing the reading by 20 N and more)
    contact_force_n: float = 0.0
    #: objects whose longest visible side is below this get a second, close look with the
    #: hand camera from the hover before the descent (0 turns it off; 0.04 catches coins)
    close_look_below_m: float = 0.04
    #: the detector's score from which an object counts as found
    detection_threshold: float = 0.5
    #: ... for objects the pick's close look verifies before it descends (a coin): a false
    #: detection costs one approach there, a missed coin the whole task
    verified_detection_threshold: float = 0.3
    #: the order a bin task tries the pile's objects in: ``highest_first`` (seed 001) or
    #: ``random`` (the baseline it is compared with)
    bin_order: str = "highest_first"
    #: a bin pick may tilt the cup (seed 001's 5-degree steps) where no straight approach
    #: plans; False: straight approaches only (the baseline the experiments compare with)
    bin_tilts: bool = True
    #: how a two-stage task takes its parts: ``two_stage`` (seed 000: grab blind, release on
    #: the work table, count, pick) or ``from_pile`` (the baseline: one at a time from the
    #: pile's depth, no work table)
    two_stage_pick: str = "two_stage"
    #: a fixture's pick looks closer at its bolt first (the hand camera from 12 cm): off by
    #: default, since the shipped mission filled fewer holes with it (docs/two-stage-picking.md)
    bolt_close_look: bool = False
    #: the head camera's detector: the shipped one (``builtin``) or the user's ``module:Class``
    #: (``top_app.plugins.protocols``); ``planner`` may name one the same way
    detector: str = "builtin"
    #: the pick's grasp candidates: ``actions.grasps`` (``builtin``) or the user's
    grasp_chooser: str = "builtin"

    def plan_kwargs(self) -> dict:
        return {
            "planner": self.planner,
            "time_s": self.planning_time_s,
            "attempts": self.planning_attempts,
            "seed": self.seed,
        }


DEFAULTS = Settings()
