"""The close look over a round object in a bin: the hand camera centres the tool on it.

A nozzle's bore must take a pushpin's needle: the lip lands within 1.5 mm of the pin's centre
or seals nothing (a 2 mm bore round a 1 mm needle, a 3.5 mm lip on a 5 mm head), and the head
camera's cells are 2 mm. The table pick's close look (:mod:`actions.close_look`) has the
locator for round tops; from the hover over the bin it centres the tool the same way before
the descent.
"""

from __future__ import annotations

import numpy as np

from actions.bin_candidates import Candidate
from actions.close_look import CloseLook, take_close_look
from actions.motion import Motion, Mover
from actions.outcomes import MotionOutcome
from actions.worker import GoalContext
from top_app.perception.bin.detector_split import MIN_THIN_M2
from top_app.perception.localize import DIAMETER, FOOTPRINT_M2, ObjectEstimate
from top_app.robot.interface import Robot


def close_looked(label: str) -> bool:
    """Whether the bin pick centres the tool over a ``label`` with the hand camera: one of the
    round classes too small for the slices (its object is the detector's instance alone: a
    pushpin). A coin is a blob of the slices, picked where they put it: a packet the detector
    took for a coin would be ruled out by a disc locator that finds no disc on it."""
    return label in DIAMETER and FOOTPRINT_M2[label] < MIN_THIN_M2


def round_class(c: Candidate) -> str | None:
    """The candidate's class where the hand camera centres the tool over it."""
    label = None if c.model is None else c.model.label
    return label if label is not None and close_looked(label) else None


def centre_over(robot: Robot, mover: Mover, c: Candidate, ctx: GoalContext) -> CloseLook | None:
    """Look down from the hover and move the tool over the round object's centre (None: not
    a round object). No replanning: a correction no straight line makes descends from where
    the tool is, and the check after the lift judges."""
    label = round_class(c)
    if label is None:
        return None
    d = DIAMETER[label]
    estimate = ObjectEstimate(label, np.asarray(c.point, float), np.asarray(c.normal, float),
                              c.yaw, (d, d), 0, "slices", float(c.pick.score))  # fmt: skip

    def no_replan(_centre: np.ndarray) -> Motion:
        return Motion(MotionOutcome.NO_PLAN, "no straight correction")

    return take_close_look(robot, mover, estimate, no_replan, ctx)
