"""Random placements on the desk for the randomised tries: drawn in Python, not by the
mission's ``region``, so that each try's mission states exactly where everything lay.

Every draw is checked with the missions layer's own footprint and overlap tests, so a layout
this module returns also passes the mission checks (and nothing hangs over the desk's edge).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from top_app.missions.checks import footprint, overlaps
from top_app.missions.schema import ObjectSpec
from top_app.sim.object_catalog import object_type

DESK_HALF = (0.2, 0.4)  # the thesis's small desk: 0.4 x 0.8 m
MARGIN_M = 0.005  # keep this much of the desk around every footprint
TRIES = 400
#: yaw ranges of the distractors as the thesis's photos show them: label towards the robot
UPRIGHT_YAW = {"spam": (-20.0, 20.0), "mustard": (70.0, 110.0)}


class NoRoom(RuntimeError):
    """The draws found no free place: a layout generator asks for too much."""


def obj(type_: str, at: tuple[float, float], yaw: float = 0.0, **extra: Any) -> dict[str, Any]:
    """An object on the desk, as a mission's ``world.objects`` entry."""
    return {
        "type": type_,
        "on": "desk",
        "at": [round(at[0], 4), round(at[1], 4)],
        "yaw_deg": round(float(yaw), 2),
        **extra,
    }


@dataclass
class Desk:
    """The desk top being filled: what lies on it so far, to keep draws apart."""

    rng: np.random.Generator
    half: tuple[float, float] = DESK_HALF
    placed: list[np.ndarray] = field(default_factory=list)

    def fits(self, entry: dict[str, Any], gap_m: float = 0.0) -> bool:
        size = object_type(entry["type"]).size_m
        grown = (size[0] + 2 * gap_m, size[1] + 2 * gap_m, size[2])
        corners = footprint(ObjectSpec.model_validate(entry), grown)
        limit = np.array(self.half) - MARGIN_M + gap_m
        if (np.abs(corners) > limit).any():
            return False
        return not any(overlaps(corners, other) for other in self.placed)

    def add(self, entry: dict[str, Any]) -> dict[str, Any]:
        size = object_type(entry["type"]).size_m
        self.placed.append(footprint(ObjectSpec.model_validate(entry), size))
        return entry

    def draw(
        self,
        type_: str,
        x: tuple[float, float],
        y: tuple[float, float],
        yaw: tuple[float, float] = (0.0, 180.0),
        gap_m: float = 0.01,
        **extra: Any,
    ) -> dict[str, Any]:
        """A free place for one object in the box ``x`` by ``y`` (desk top frame), at least
        ``gap_m`` from everything placed so far (a touching start pose is no test of care)."""
        for _ in range(TRIES):
            at = (float(self.rng.uniform(*x)), float(self.rng.uniform(*y)))
            entry = obj(type_, at, float(self.rng.uniform(*yaw)), **extra)
            if self.fits(entry, gap_m):
                return self.add(entry)
        raise NoRoom(f"no free place for the {type_} in x {x}, y {y}")

    def side(self) -> str:
        return "front" if self.rng.random() < 0.5 else "back"


def beside(
    rng: np.random.Generator, target: str, left: str, right: str, x_half: float = 0.1
) -> list[dict[str, Any]]:
    """The target with one object on each side (experiments 2 and 4), in random order."""
    for _ in range(TRIES):
        desk = Desk(rng)
        extra = {"side": desk.side()} if target == "card" else {}
        centre = desk.draw(target, (-0.15, x_half), (-0.12, 0.12), **extra)
        cx, cy = centre["at"]
        a, b = (left, right) if rng.random() < 0.5 else (right, left)
        try:
            first = desk.draw(a, (cx - 0.03, cx + 0.03), (cy + 0.10, cy + 0.16), UPRIGHT_YAW[a])
            second = desk.draw(b, (cx - 0.03, cx + 0.03), (cy - 0.16, cy - 0.10), UPRIGHT_YAW[b])
        except NoRoom:
            continue
        return [centre, first, second]
    raise NoRoom(f"no room for the {left} and the {right} beside the {target}")
