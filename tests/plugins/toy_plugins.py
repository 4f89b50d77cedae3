"""Small plug-ins of the kinds a user writes, defined here so the tests can name them
``tests.plugins.toy_plugins:Class``; and broken ones, for the checks' messages."""

from __future__ import annotations

import numpy as np

from actions.grasps import Grasp
from top_app.perception.detector.infer import Detection, Detector


class CardsOnlyDetector:
    """The shipped model, but only its best card (a user's rule on top of a detector), and a
    count of the frames it was given."""

    frames = 0

    def __init__(self) -> None:
        self.model = Detector()

    def detect(self, rgb: np.ndarray, threshold: float) -> list:
        type(self).frames += 1
        cards = [d for d in self.model.detect(rgb, threshold) if d.label == "card"]
        return cards[:1]


class TopCentreOnly:
    """One grasp: the cup on the top's centre, along its normal (the thesis's first)."""

    asked = 0

    def candidates(self, estimate, robot_xy: np.ndarray) -> list[Grasp]:
        type(self).asked += 1
        down = -np.asarray(estimate.normal, float) * 2.0  # not a unit vector: TOP makes it one
        return [Grasp(np.asarray(estimate.position), down, estimate.yaw, 0.0, "toy: top centre")]


class StraightOrMidpoint:
    """The straight line, or a detour through one seeded random configuration within the
    bounds, until the budget is spent."""

    def plan(self, query):
        if query.motion_free(query.start, query.goal):
            return [query.start, query.goal]
        rng = np.random.default_rng(query.seed)
        while not query.spent():
            mid = rng.uniform(query.lower, query.upper)
            if query.motion_free(query.start, mid) and query.motion_free(mid, query.goal):
                return [query.start, mid, query.goal]
        return None


class ThroughWalls:
    """Ignores the scene: the straight line, whatever is in the way."""

    def plan(self, query):
        return [query.start, query.goal]


class NeverStops:
    """Checks the start forever, never asking whether the budget is spent."""

    def plan(self, query):
        while True:
            query.is_free(query.start)


class Rambling:
    """Answers with words, not a path."""

    def plan(self, query):
        return "somewhere over there"


class DetectionsAsGrasps:
    """Hands back what a detector gives, not grasps."""

    def candidates(self, estimate, robot_xy):
        return [Detection("card", 1.0, (0, 0, 1, 1), np.zeros((1, 1), bool))]


class NoDetect:
    def find(self, rgb):
        return []


class DetectWithoutThreshold:
    def detect(self, rgb):
        return []


class NeedsArguments:
    def __init__(self, weights: str) -> None:
        self.weights = weights

    def detect(self, rgb, threshold):
        return []


class BadDetections:
    def detect(self, rgb, threshold):
        return [{"label": "card"}]


NOT_A_CLASS = 3
