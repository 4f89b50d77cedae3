"""The planners' work, counted: what a planning budget spends and what thinking is charged at.

Every collision check the planning client makes and every IK iteration is counted on the
collision world's :class:`WorkMeter`; the software charges the robot for the work since it last
did (:meth:`WorkMeter.take`) at the rates below, so a seed gives the same robot time on any
machine. The rates are an idle machine's, stated once:

* ``CHECKS_PER_S``: a planning budget's unit too ("1 s of ``planning_time_s`` is 5,000
  checks"), between the 2-core AMD EPYC's 7,800 checks a second and the 2-core 2.0 GHz
  Xeon's 3,600 (``top bench`` measures it); so a plan that spends its whole 1 s budget costs
  the robot 1 s.
* ``IK_ITERATIONS_PER_S``: one damped least-squares iteration (pybullet's Jacobian of the cup
  and a 6x6 solve) took 0.065 to 0.106 ms (median per solve over 376 solves of the demo, the
  living room and the demo with a close look, on the 2-core AMD EPYC under a load average of
  4 to 9, 2026-12-22), so 10,000 a second.
"""

from __future__ import annotations

from dataclasses import dataclass

#: collision checks per second of planning: the budgets' unit and the rate thinking is charged at
CHECKS_PER_S = 5000
#: IK iterations per second (see the module docstring for how it was measured)
IK_ITERATIONS_PER_S = 10_000


@dataclass(frozen=True)
class Work:
    """Planning work: collision checks and IK iterations."""

    checks: int = 0
    ik_iterations: int = 0

    @property
    def planning_s(self) -> float:
        """Robot seconds of the collision checks."""
        return self.checks / CHECKS_PER_S

    @property
    def ik_s(self) -> float:
        """Robot seconds of the IK iterations."""
        return self.ik_iterations / IK_ITERATIONS_PER_S


class WorkMeter:
    """Counts a planning client's work; :meth:`take` hands over what is not yet charged."""

    def __init__(self) -> None:
        self.checks = 0
        self.ik_iterations = 0
        self._taken = Work()

    def total(self) -> Work:
        return Work(self.checks, self.ik_iterations)

    def take(self) -> Work:
        """The work since the last take (each piece of work is handed over once)."""
        now = self.total()
        done = Work(now.checks - self._taken.checks, now.ik_iterations - self._taken.ik_iterations)
        self._taken = now
        return done
