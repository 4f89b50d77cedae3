"""The planners a mission or the menu may name: one list, read by the planner, the mission
schema and the menu. It imports nothing, so a mission is checked without loading OMPL."""

from __future__ import annotations

#: RRT* grown from the goal in the informed box, with restarts (``planning.informed``)
DEFAULT = "informed-RRTstar"
PLANNERS: tuple[str, ...] = (
    DEFAULT,
    "informed-RRTConnect",
    "RRTstar",
    "RRTConnect",
    "InformedRRTstar",
    "BITstar",
    "AORRTC",
)
#: the thesis's MoveIt configuration (``planner.THESIS``: RRT*, 10 s each, 5 attempts)
THESIS = "thesis"
#: every name a user may give, the default first
CHOICES: tuple[str, ...] = (*PLANNERS, THESIS)
