"""The mismatch filter (seed 001): a registration is only used where it agrees with the
detector. A poor fit means the points are not the claimed class (or are too occluded to
trust); a good fit with the claimed side down means the detector, which cannot tell the
sides of a texture-less workpiece apart, got the orientation wrong. Either way the caller
must not place the object by this pose; the reason says why, for the log.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from top_app.perception.registration.align import Registration
from top_app.perception.registration.hypotheses import UP, front_up

MIN_FITNESS = 0.85
MAX_RMSE_M = 0.0025
MIN_COVERAGE = 0.5


@dataclass(frozen=True)
class Verdict:
    accepted: bool
    reason: str  # "ok", or what disagreed, with the numbers
    front_up: bool  # what the registration found


def accept(
    registration: Registration,
    claimed_front_up: bool | None = None,
    up: np.ndarray = UP,
    min_fitness: float = MIN_FITNESS,
    max_rmse_m: float = MAX_RMSE_M,
    min_coverage: float = MIN_COVERAGE,
) -> Verdict:
    """Whether to use ``registration``: its fitness, RMSE and coverage within bounds and,
    where the detector claims a side (``claimed_front_up``) and the model's sides differ,
    the registered pose with that side facing ``up`` (the frame's up: the bin's floor normal).
    """
    r = registration
    found = front_up(r.pose, up)
    checks = (
        (r.fitness < min_fitness, f"fitness {r.fitness:.2f} < {min_fitness:.2f}"),
        (r.rmse_m > max_rmse_m, f"rmse {1000 * r.rmse_m:.1f} mm > {1000 * max_rmse_m:.1f} mm"),
        (r.coverage < min_coverage, f"coverage {r.coverage:.2f} < {min_coverage:.2f}"),
    )
    for failed, why in checks:
        if failed:
            return Verdict(False, f"does not fit {r.model.name}: {why}", found)
    if claimed_front_up is not None and r.model.sides_differ and found != claimed_front_up:
        side = {True: "front up", False: "back up"}
        return Verdict(
            False,
            f"{r.model.name} registers {side[found]} (fitness {r.fitness:.2f}), "
            f"the detector says {side[claimed_front_up]}",
            found,
        )
    return Verdict(True, "ok", found)
