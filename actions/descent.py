"""The descent onto an object's top: down along the cup axis until a seal or a touch.

The table pick and the bin pick come down the same way: quickly to just above the surface,
then slowly, the pressure sensor and the wrist watched, so the cup never pushes through; the
straight line is the arm's alone where it can be (the lift lowers the cup straight down), else
the whole body's.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext

import numpy as np

from actions.motion import Motion, combine, touch_monitor, until_sealed
from actions.outcomes import MotionOutcome
from top_app.planning.cartesian import CartesianResult, descend
from top_app.planning.collision import CollisionWorld

DESCENT_OVERSHOOT_M = 0.015  # how far past the expected surface the descent may go
DESCENT_SPEED = 0.05  # m/s along the cup axis, down to SLOW_ZONE_M above the surface
SLOW_ZONE_M = 0.02
SLOW_SPEED = 0.01  # the last part: contact comes gently
FAST_MIN_M = 0.005  # a fast part shorter than this is not made: the slow one starts at once
TOUCH_N = 5.0  # wrist force change that means the cup touches the surface
SETTLE_S = 0.25  # the hand rests before the descent, for a clean force baseline
SEAL_WAIT_S = 0.6  # after touching without a seal, how long the vacuum may take to build
VACUUM_BUILD_S = 0.4  # after the seal, let the pump reach full vacuum (3 time constants)
#: a motion that ended so is the pick's failure (a stop for the seal or the touch is not)
FAILED = (MotionOutcome.COLLISION, MotionOutcome.ABORTED, MotionOutcome.CANCELED)


def descent_path(
    world: CollisionWorld, q: np.ndarray, distance: float, **kwargs
) -> CartesianResult:
    """The descent along the cup axis by the arm alone where it can make it (straight down it
    always can: the lift lowers it), else with the base: a base that shuffles in the descent
    from a stand in a table's knee space met its leg and stopped the cup 1 cm short of a
    coin (wild seed 233 try 15)."""
    path = descend(world, q, distance, move_base=False, **kwargs)
    return path if path.ok else descend(world, q, distance, **kwargs)


def _fast_m(hover_m: float) -> float:
    """How far of the way down from ``hover_m`` the descent goes quickly."""
    return max(0.0, hover_m - SLOW_ZONE_M)


def descent_reaches(world: CollisionWorld, q: np.ndarray, hover_m: float) -> np.ndarray | None:
    """The configuration at the expected surface where the descent from the hover ``q`` gets
    there as :func:`descend_to_seal` makes it (the fast line, then the slow one, overshoot
    and all, from where the fast one ends), else None. Checked as one line, the slow part may
    differ: a bin pick whose whole line was free stopped half way down its slow part with the
    arm on the bin's wall and sealed nothing (fresh random bin_d try 2 of seed 61)."""
    fast = _fast_m(hover_m)
    if fast > FAST_MIN_M:
        first = descent_path(world, q, fast)
        if not first.ok or not first.configurations:
            return None
        q = first.configurations[-1]
    rest = hover_m - fast  # as the slow line is made, whether the fast one was or not
    slow = descent_path(world, q, rest + DESCENT_OVERSHOOT_M)
    # the line's steps are even, each its share of the way: the first at or past the surface
    need = rest / (rest + DESCENT_OVERSHOOT_M)
    done = len(slow.configurations) - 1
    if slow.fraction + 1e-9 < need or done < 1:
        return None
    steps = round(done / slow.fraction)
    return slow.configurations[min(done, math.ceil(need * steps - 1e-9))]


def descend_to_seal(
    robot,
    mover,
    hover_m: float,
    cancel,
    allowed: Callable[[], AbstractContextManager[None]] = nullcontext,
) -> tuple[Motion | None, str]:
    """Suction on, and down along the cup axis from ``hover_m`` above the expected surface:
    quickly to ``SLOW_ZONE_M`` above it, then slowly until the pressure sensor reports a seal
    or the wrist feels the surface (``DESCENT_OVERSHOOT_M`` past it at most); after a touch
    the vacuum gets ``SEAL_WAIT_S`` to build, after a seal ``VACUUM_BUILD_S``. ``allowed``:
    the contacts the descent's checks allow (the table pick's hand on the top). (the failed
    motion, suction off again, or None; how the descent ended)."""
    robot.set_suction(True)
    fast = _fast_m(hover_m)
    start = mover.q_now()
    if fast > FAST_MIN_M:
        with allowed():
            path = descent_path(mover.world, start, fast, speed=DESCENT_SPEED)
        motion = mover.straight(path, cancel=cancel)
        if motion.status in FAILED:
            robot.set_suction(False)
            return motion, ""
        if path.configurations:  # go on along the checked line, not from where tracking
            start = path.configurations[-1]  # left the arm (a hair off it)
    with allowed():
        path = descent_path(mover.world, start, hover_m - fast + DESCENT_OVERSHOOT_M,
                            speed=SLOW_SPEED)  # fmt: skip
    touching = touch_monitor(robot, TOUCH_N, SETTLE_S)
    motion = mover.straight(path, monitor=combine(until_sealed, touching), cancel=cancel)
    if motion.status in FAILED:
        robot.set_suction(False)
        return motion, ""
    if motion.reason:
        stop = motion.reason
    elif path.ok:
        stop = "end_of_descent"
    else:  # the straight line ended early in the planning scene: say where and why
        stop = f"{path.reason} at {path.fraction:.0%}: {', '.join(path.details)}"
    if not robot.suction().sucked:  # the vacuum may need a moment after touching down
        robot.wait(SEAL_WAIT_S, monitor=until_sealed)
    if robot.suction().sucked:
        robot.wait(VACUUM_BUILD_S)
    return None, stop
