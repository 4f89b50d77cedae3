"""The planners' budget: collision checks, with a CPU-time clock only as a safety net.

A budget is work, not time: ``planner.CHECKS_PER_S`` collision checks per second of a
setting's nominal ``time_s``. So the same seed spends the same checks and finds the same path
on a slow or busy machine as on a fast idle one, and no outcome depends on the machine.

A clock stays only to end a broken solve (one that loops without asking its termination
condition or checking a state): the net is ``WALL_CAP_FACTOR`` times the nominal seconds, and a
solve it ends is reported as ``wall_cap``, never as ``timeout``. The clock is the planning
thread's own CPU time, not the wall: a process starved by the machine's load (five processes
on two cores once stalled a healthy solve past a 10 s wall-clock net) spends none of it, so
load cannot end a solve. A healthy solve on the slowest machine measured (a 2-core 2.0 GHz Xeon
checking about 3,600 times a second, 1.4 times the nominal rate) stays more than 20 times
below it.
"""

from __future__ import annotations

import math
import time

#: the CPU-time safety net, in multiples of the nominal seconds (and at least MIN_WALL_CAP_S)
WALL_CAP_FACTOR, MIN_WALL_CAP_S = 30.0, 10.0
#: past its check budget by this much (1.5 times it, plus this many) a solve is broken off
OVERRUN_FACTOR, OVERRUN_CHECKS = 1.5, 2000
CLOCK_EVERY = 32  # collision checks between two reads of the clock in a solve


class Overrun(Exception):
    """A planner went far past its budget without asking its termination condition."""


def wall_cap_s(seconds: float) -> float:
    """The safety net, in seconds of the planning thread's CPU time, for a budget of nominal
    ``seconds``."""
    return max(WALL_CAP_FACTOR * seconds, MIN_WALL_CAP_S)


class Budget:
    """Collision checks left: the planners' termination condition.

    ``count`` raises :class:`Overrun` when a solve runs far past its checks (OMPL 2.0.1's
    AORRTC can loop without asking), which ends ``solve()`` from inside the validity
    checker. ``capped`` records that the CPU-time net, not the checks, ended a solve."""

    def __init__(self, checks: float, seconds: float) -> None:
        self.max_checks = checks
        self.used = 0
        finite = math.isfinite(seconds)
        self.deadline = time.thread_time() + wall_cap_s(seconds) if finite else math.inf
        self.solving = False
        self.capped = False

    def _past_cap(self) -> bool:
        if not self.capped and time.thread_time() >= self.deadline:
            self.capped = True
        return self.capped

    def spent(self) -> bool:
        """Whether the checks are spent or the CPU-time net was hit (what OMPL polls)."""
        return self.used >= self.max_checks or self._past_cap()

    def count(self) -> None:
        """One collision check (in a solve, or in shortcutting a path, which OMPL does not
        stop: a cap hit there is recorded, and the plan reports it). The clock is read every
        ``CLOCK_EVERY`` checks: a thread's CPU time costs 2 us to read, 1.5 % of a check."""
        self.used += 1
        capped = self.capped or (self.used % CLOCK_EVERY == 1 and self._past_cap())
        if self.solving and (
            capped or self.used > OVERRUN_FACTOR * self.max_checks + OVERRUN_CHECKS
        ):
            raise Overrun
