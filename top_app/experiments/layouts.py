"""What lies where in each experiment: the thesis's fixed layouts and the randomised ones.

The fixed layouts are those of ``missions/thesis_exp*.yaml`` (the desk 40 cm in front of the
robot's start, positions in the desk's top frame); the thesis repeated one layout five times
in experiments 2 to 5, and five pattern positions five times each in experiment 1, turning
the card over between tries. The randomised layouts keep each experiment's character (what
lies beside or in front of what) and draw positions, yaws and card sides from the try's seed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from top_app.experiments.placing import DESK_HALF, UPRIGHT_YAW, Desk, beside, obj
from top_app.sim.object_catalog import object_type

DESK: dict[str, Any] = {"name": "desk", "x": 0.60, "y": 0.0, "yaw_deg": 0, "size": [0.4, 0.8, 0.72]}
STORAGE_BOX: dict[str, Any] = {
    "x": 0.0, "y": 1.55, "yaw_deg": 90, "size": [0.3, 0.25, 0.2], "marker_id": 7
}  # fmt: skip
#: the thesis's pattern (Figure 5.2b): 1 and 2 vertical and horizontal, 3 and 4 near the
#: desk's front edge, 5 far; (at, yaw_deg) in the desk's top frame
THESIS_POSITIONS: tuple[tuple[tuple[float, float], float], ...] = (
    ((-0.05, 0.1), 0.0),
    ((-0.05, 0.1), 90.0),
    ((-0.15, -0.15), 0.0),
    ((-0.15, 0.15), 45.0),
    ((0.14, 0.0), 0.0),
)
#: the whole desk top the randomised card tries use (the pattern's span, a little wider)
CARD_X, CARD_Y = (-0.15, 0.14), (-0.2, 0.2)
#: a person walking across the front of the desk at a walking pace (1.4 m/s), through the space
#: the arm reaches over, in front of the robot's centre line about 1.5 s into the run, while
#: the arm moves to the pre-grasp. 0.42 m from the robot the body (0.18 m in radius) passes 3 cm
#: in front of the robot's base and overlaps the desk's front edge up to its top frame's x = 0
#: (the walker passes through the fixed desk, see ``PersonBody``, but would sweep objects
#: away, so the card lies behind that line)
CROSSING: dict[str, Any] = {
    "type": "person_crossing", "at_s": 0.65, "from": [0.42, -1.2], "to": [0.42, 1.2], "speed": 1.4
}  # fmt: skip
CROSSING_CLEAR_X = 0.06  # a card's centre behind this (desk top x) is clear of the walker
#: the desk's edges: outward normal and the direction along the edge (yaw, degrees), and the
#: span along it where the viewpoints see an object (the right edge is at the edge of the head
#: camera's view from view_desk, and no other viewpoint looks at it)
EDGES: dict[str, tuple[tuple[float, float], float, tuple[float, float]]] = {
    "front": ((-1.0, 0.0), 90.0, (-0.25, 0.25)),
    "back": ((1.0, 0.0), 90.0, (-0.2, 0.2)),
    "left": ((0.0, 1.0), 0.0, (-0.08, 0.14)),
}


@dataclass(frozen=True)
class Layout:
    """One try's world: ``label`` for the report, ``world`` a mission's ``world:`` section."""

    label: str
    world: dict[str, Any]
    target: str = "card"
    extra: dict[str, Any] = field(default_factory=dict)  # other mission keys (faults)


def world(objects: list[dict[str, Any]], tilt_deg: float = 0.0, **more: Any) -> dict[str, Any]:
    desk = {**DESK, "tilt_deg": tilt_deg} if tilt_deg else dict(DESK)
    return {"tables": [desk], "objects": objects, **more}


def card(at: tuple[float, float], yaw: float = 0.0, side: str = "front") -> dict[str, Any]:
    return obj("card", at, yaw, side=side)


def alternate(k: int) -> str:
    """The thesis turned the card over between tries: front, back, front, ..."""
    return "front" if k % 2 == 0 else "back"


# -- the thesis's fixed layouts ---------------------------------------------------------------
def positions(trials: int, per_position: bool = True) -> list[tuple[str, int, dict[str, Any]]]:
    """Experiment 1's pattern: ``trials`` per position, or ``trials`` in all cycling them;
    each a label, the position's number (1 to 5) and the card."""
    out = []
    count = trials * len(THESIS_POSITIONS) if per_position else trials
    for n in range(count):
        i, k = (n // trials, n % trials) if per_position else (n % 5, n // 5)
        at, yaw = THESIS_POSITIONS[i]
        side = alternate(k if per_position else n)
        out.append((f"pos {i + 1}, {side}", i + 1, card(at, yaw, side)))
    return out


def exp2_objects() -> list[dict[str, Any]]:
    return [
        card((-0.05, 0.05), 90, "back"),
        obj("spam", (-0.05, 0.17)),
        obj("mustard", (-0.04, -0.08), 90),
    ]


def exp3_objects() -> list[dict[str, Any]]:
    # the thesis's Table 5.3: mustard aside and spam in front (missions/thesis_exp3 has no
    # mustard; the thesis used the same three objects as in experiment 2)
    return [
        card((0.08, 0.0), 90, "front"),
        obj("spam", (-0.1, 0.0)),
        obj("mustard", (0.08, -0.15), 90),
    ]


def exp4_objects() -> list[dict[str, Any]]:
    return [
        obj("box", (-0.03, 0.03)),
        obj("spam", (-0.03, 0.16)),
        obj("mustard", (-0.02, -0.11), 90),
    ]


def crowded_objects() -> list[dict[str, Any]]:
    """Six objects on the small desk: the card among the box, both distractors and decoys
    (a second box and a coin) that the detector must tell apart."""
    return [
        card((-0.06, 0.04), 90, "front"),
        obj("box", (0.07, -0.06), 20),
        obj("spam", (-0.06, 0.17)),
        obj("mustard", (-0.05, -0.11), 90),
        obj("box", (0.10, 0.15), -30, name="box_decoy"),
        obj("coin", (0.10, 0.03), name="coin_decoy"),
    ]


def card_on_box(side: str = "front", yaw: float = 0.0) -> list[dict[str, Any]]:
    box = obj("box", (0.0, 0.0), yaw)
    return [box, {"type": "card", "on": "box", "at": [0.0, 0.0], "yaw_deg": 0.0, "side": side}]


# -- randomised layouts -----------------------------------------------------------------------
def random_card(rng: np.random.Generator, x=CARD_X, y=CARD_Y) -> list[dict[str, Any]]:
    desk = Desk(rng)
    return [desk.draw("card", x, y, side=desk.side())]


def random_spam_front(rng: np.random.Generator) -> list[dict[str, Any]]:
    """The spam 14 to 19 cm in front of the card (between the robot and it), nearly in line;
    the mustard beside the card."""
    desk = Desk(rng)
    target = desk.draw("card", (0.02, 0.13), (-0.12, 0.12), side=desk.side())
    cx, cy = target["at"]
    spam = desk.draw("spam", (cx - 0.19, cx - 0.14), (cy - 0.02, cy + 0.02), UPRIGHT_YAW["spam"])
    sign = 1.0 if rng.random() < 0.5 else -1.0
    lo, hi = sorted((cy + sign * 0.12, cy + sign * 0.17))
    mustard = desk.draw("mustard", (cx - 0.02, cx + 0.02), (lo, hi), UPRIGHT_YAW["mustard"])
    return [target, spam, mustard]


def random_crowded(rng: np.random.Generator) -> list[dict[str, Any]]:
    desk = Desk(rng)
    everywhere = ((-0.16, 0.16), (-0.3, 0.3))
    out = [desk.draw("card", CARD_X, (-0.15, 0.15), side=desk.side())]
    out.append(desk.draw("box", *everywhere))
    out.append(desk.draw("spam", *everywhere, UPRIGHT_YAW["spam"]))
    out.append(desk.draw("mustard", *everywhere, UPRIGHT_YAW["mustard"]))
    out.append(desk.draw("box", *everywhere, name="box_decoy"))
    out.append(desk.draw("coin", *everywhere, name="coin_decoy"))
    return out


def random_card_on_box(rng: np.random.Generator) -> list[dict[str, Any]]:
    desk = Desk(rng)
    box = desk.draw("box", (-0.12, 0.12), (-0.2, 0.2))
    dx, dy = (float(v) for v in rng.uniform(-0.005, 0.005, 2))
    top = {"type": "card", "on": "box", "at": [round(dx, 4), round(dy, 4)],
           "yaw_deg": round(float(rng.uniform(-10, 10)), 2), "side": desk.side()}  # fmt: skip
    return [box, top]


def at_edge(
    type_: str, edge: str, along: float, gap: float, turn_deg: float = 0.0, **extra: Any
) -> dict[str, Any]:
    """An object whose nearest side lies ``gap`` inside the desk's ``edge`` (negative: it hangs
    over), ``along`` the edge from the desk's centre line, its long side turned ``turn_deg``
    from the edge's direction."""
    (nx, ny), edge_yaw, _ = EDGES[edge]
    yaw = edge_yaw + turn_deg
    length, width = object_type(type_).size_m[:2]
    psi = np.radians(yaw)
    # the rectangle's half-extent along the edge's normal
    reach = abs(length / 2 * (np.cos(psi) * nx + np.sin(psi) * ny))
    reach += abs(width / 2 * (-np.sin(psi) * nx + np.cos(psi) * ny))
    half = DESK_HALF[0] if nx else DESK_HALF[1]
    depth = half - gap - reach  # the centre's distance from the desk's centre, along the normal
    at = (float(nx * depth + abs(ny) * along), float(ny * depth + abs(nx) * along))
    return obj(type_, at, yaw, **extra)


def random_at_edge(type_: str) -> Callable[[np.random.Generator], list[dict[str, Any]]]:
    """Near one of the desk's edges, seen from a viewpoint: the nearest side from 8 mm over the
    edge to 15 mm inside it, the long side along the edge or across it (within 15 degrees)."""

    def draw(rng: np.random.Generator) -> list[dict[str, Any]]:
        edge = str(rng.choice(list(EDGES), p=[0.4, 0.3, 0.3]))
        along = float(rng.uniform(*EDGES[edge][2]))
        turn = float(rng.choice([0.0, 90.0]) + rng.uniform(-15.0, 15.0))
        extra = {"side": "front" if rng.random() < 0.5 else "back"} if type_ == "card" else {}
        return [at_edge(type_, edge, along, float(rng.uniform(-0.008, 0.015)), turn, **extra)]

    return draw


def edge_objects(type_: str) -> Callable[[int], list[tuple[str, dict[str, Any]]]]:
    """Five places near the edges, one per try in turn: the front edge with the long side
    along it and across it hanging 5 mm over, near the front-left corner, the left and the
    back edge."""
    places = (
        ("front, along", "front", 0.0, 0.005, 0.0),
        ("front, across, 5 mm over", "front", 0.1, -0.005, 90.0),
        ("front, left corner", "front", 0.24, 0.005, 0.0),
        ("left, along", "left", 0.05, 0.005, 0.0),
        ("back, along", "back", -0.05, 0.01, 0.0),
    )

    def layouts(n: int) -> list[tuple[str, dict[str, Any]]]:
        out = []
        for i in range(n):
            label, edge, along, gap, turn = places[i % len(places)]
            extra = {"side": alternate(i // len(places))} if type_ == "card" else {}
            out.append((label, at_edge(type_, edge, along, gap, turn, **extra)))
        return out

    return layouts


def random_beside(target: str) -> Callable[[np.random.Generator], list[dict[str, Any]]]:
    return lambda rng: beside(rng, target, "spam", "mustard")
