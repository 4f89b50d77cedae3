"""The planners' budget: collision checks, with the wall clock only as a safety cap.

Counting checks instead of seconds makes a seed give the same path on a busy machine as on an
idle one (``planner.CHECKS_PER_S`` checks per second of budget).
"""

from __future__ import annotations

import time

OVERRUN_CHECKS, OVERRUN_S = 2000, 1.0  # past the budget by this much, a solve is broken off


class Overrun(Exception):
    """A planner went far past its budget without asking its termination condition."""


class Budget:
    """Collision checks left, and the wall-clock cap: the planners' termination condition.
    ``count`` raises :class:`Overrun` when a solve runs far past both (OMPL 2.0.1's AORRTC
    can loop without asking), which ends ``solve()`` from inside the validity checker."""

    def __init__(self, checks: float, seconds: float) -> None:
        self.max_checks = checks
        self.used = 0
        self.deadline = time.perf_counter() + seconds
        self.solving = False

    def spent(self) -> bool:
        return self.used >= self.max_checks or time.perf_counter() >= self.deadline

    def count(self) -> None:
        self.used += 1
        if self.solving and (
            self.used > 1.5 * self.max_checks + OVERRUN_CHECKS
            or time.perf_counter() > self.deadline + OVERRUN_S
        ):
            raise Overrun
