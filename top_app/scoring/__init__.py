"""Scoring with simulator ground truth: the one place the truth meets the robot's results.

:mod:`.tasks` scores the TOP machine's tasks by the thesis's categories; :mod:`.bins` scores
the bin tasks as seed 001 scores its experiments; :mod:`.two_stage` the two-stage tasks as seed
000 scores its counts and its picking. Nothing of the robot's software imports this
package: the scorers watch the machines from outside.
"""

from top_app.scoring.bins import BinScore, BinTaskScorer
from top_app.scoring.tasks import (
    CATEGORIES,
    CONTACT_N,
    FOUND_WITHIN_M,
    MOVED_M,
    TaskScore,
    TaskScorer,
)
from top_app.scoring.two_stage import TwoStageScore, TwoStageScorer

__all__ = [
    "CATEGORIES",
    "CONTACT_N",
    "FOUND_WITHIN_M",
    "MOVED_M",
    "BinScore",
    "BinTaskScorer",
    "TaskScore",
    "TaskScorer",
    "TwoStageScore",
    "TwoStageScorer",
]
