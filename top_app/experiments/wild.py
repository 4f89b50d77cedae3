"""Layouts nobody tuned for: the ``wild`` experiment's generator.

The thesis's experiments use one small desk 40 cm in front of one viewpoint. A user writes
other rooms: a coffee table or a kitchen counter, deep or wide, turned any way, a lectern, a
crowded top, two cards, a storage box whose marker faces the wall. This generator draws such
missions from the try's seed, each a whole mission with its own map, and hands every draw to
:mod:`top_app.experiments.feasibility` before it counts: a task whose object no configuration
of the robot can reach, or that no viewpoint of the map can see, is redrawn and the reason is
kept in the try's ``feasibility`` record, so a failure in the results is the robot's.

What varies (uniformly unless said): the table's depth 0.4-0.9 m, width 0.5-1.6 m, height
0.45-1.0 m, its place and any yaw, a tilt of 2-10 degrees in one layout of three; one to three
viewpoints on its sides, 0.35-0.55 m out (base centre to edge), gazing at the top; one to three
objects of the target's class anywhere on the top, and up to four distractors, some beside a
target with a gap of the hand's width (6 cm) plus 2-8 cm; the storage box at any yaw (its
marker faces the drop point in about a third of the layouts only), a handover person, a
person crossing in one layout of eight, controller faults in one of five, dropped camera
frames in one of ten; one to three tasks, each picking one of the targets and laying it into
the box, handing it over or holding it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from top_app.experiments.layouts import Layout
from top_app.experiments.placing import Desk, NoRoom

DEPTH, WIDTH, HEIGHT = (0.4, 0.9), (0.5, 1.6), (0.45, 1.0)
TILT_P, TILT_DEG = 1 / 3, (2.0, 10.0)
STANDOFF = (0.35, 0.55)  # base centre to the table's edge at a viewpoint
TARGETS = {"card": 0.45, "box": 0.35, "coin": 0.20}  # a coin is smooth: an embossed one never seals
DISTRACTORS = ("spam", "mustard", "box", "card")
HAND_WIDTH_M = 0.06  # the palm's short side
CLUTTER_GAP = (HAND_WIDTH_M + 0.02, HAND_WIDTH_M + 0.08)
BOX_SIZE = (0.3, 0.25, 0.2)
DROP_STANDOFF = (0.6, 0.75)  # base centre to the storage box's centre at the drop point
CROSSING_P, FAULT_P, DROPOUT_P = 1 / 8, 1 / 5, 1 / 10
FAULT_RATE, DROPOUT_RATE = 0.067, 0.03
PERSON_AHEAD_M = 0.6  # the handover person stands this far in front of the handover point
ROBOT_CLEAR_M = 0.35  # free radius around every waypoint the base stands on
MAX_DRAWS = 60


@dataclass(frozen=True)
class Rect:
    """A footprint on the floor: centre, half extents along its own x and y, yaw."""

    x: float
    y: float
    hx: float
    hy: float
    yaw: float

    def distance(self, px: float, py: float) -> float:
        """Distance from a floor point to the rectangle (0 inside)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = px - self.x, py - self.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ox, oy = max(abs(lx) - self.hx, 0.0), max(abs(ly) - self.hy, 0.0)
        return math.hypot(ox, oy)

    def to_map(self, lx: float, ly: float) -> tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + c * lx - s * ly, self.y + s * lx + c * ly


def _r(v: float, digits: int = 3) -> float:
    return round(float(v), digits)


def _waypoint(x: float, y: float, yaw: float, gaze: tuple[float, float, float]) -> dict:
    return {"x": _r(x), "y": _r(y), "yaw_deg": _r(math.degrees(yaw), 1),
            "gaze": [_r(g) for g in gaze]}  # fmt: skip


class _Room:
    """One draw: the table, the waypoints and what stands on the floor, kept apart."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.floor: list[Rect] = []  # table and storage box footprints
        self.waypoints: dict[str, dict] = {"start": _waypoint(0.0, 0.0, 0.0, (1.0, 0.0, 0.5))}
        self.stands: list[tuple[float, float]] = [(0.0, 0.0)]

    def free(self, x: float, y: float, clear: float = ROBOT_CLEAR_M) -> bool:
        if any(r.distance(x, y) < clear for r in self.floor):
            return False
        return all(math.hypot(x - a, y - b) >= 2 * clear for a, b in self.stands)

    def table(self) -> tuple[dict, Rect]:
        rng = self.rng
        depth, width = rng.uniform(*DEPTH), rng.uniform(*WIDTH)
        height = rng.uniform(*HEIGHT)
        for _ in range(100):
            bearing, dist = rng.uniform(-math.pi, math.pi), rng.uniform(1.0, 2.2)
            yaw = rng.uniform(-math.pi, math.pi)
            rect = Rect(dist * math.cos(bearing), dist * math.sin(bearing), depth / 2, width / 2,
                        yaw)  # fmt: skip
            if rect.distance(0.0, 0.0) >= 0.6:
                break
        spec: dict[str, Any] = {
            "name": "table",
            "x": _r(rect.x),
            "y": _r(rect.y),
            "yaw_deg": _r(math.degrees(rect.yaw), 1),
            "size": [_r(depth), _r(width), _r(height)],
            "texture_seed": int(rng.integers(0, 8)),
        }
        if rng.random() < TILT_P:
            spec["tilt_deg"] = _r(rng.uniform(*TILT_DEG) * rng.choice([-1.0, 1.0]), 1)
            spec["tilt_axis"] = str(rng.choice(["x", "y"]))
        self.floor.append(rect)
        return spec, rect

    def viewpoints(self, rect: Rect, height: float) -> list[str]:
        """One to three of the table's sides, in random order, each a base pose facing the
        table's centre line with the gaze on the middle of the top in front of it."""
        rng = self.rng
        sides = [(1, 0), (-1, 0), (0, 1), (0, -1)]
        order = rng.permutation(len(sides))
        wanted = int(rng.choice([1, 2, 3], p=[0.4, 0.4, 0.2]))
        names = []
        for k in order:
            sx, sy = sides[k]
            half_out = rect.hx if sx else rect.hy  # from the centre to this side's edge
            half_along = rect.hy if sx else rect.hx
            standoff = rng.uniform(*STANDOFF)
            along = rng.uniform(-0.5, 0.5) * max(half_along - 0.2, 0.0)
            lx = sx * (half_out + standoff) + (0 if sx else along)
            ly = sy * (half_out + standoff) + (along if sx else 0)
            x, y = rect.to_map(lx, ly)
            if not self.free(x, y):
                continue
            yaw = math.atan2(rect.y - y, rect.x - x)
            if sx == 0:  # face the side squarely, not the centre
                yaw = rect.yaw - sy * math.pi / 2
            else:
                yaw = rect.yaw + (math.pi if sx > 0 else 0.0)
            reach = standoff + min(half_out, 0.45)
            name = f"view_{len(names) + 1}"
            self.waypoints[name] = _waypoint(x, y, yaw, (reach, 0.0, height))
            self.stands.append((x, y))
            names.append(name)
            if len(names) == wanted:
                break
        return names

    def storage_box(self) -> tuple[dict, str] | None:
        """The box somewhere free, at any yaw, and a drop point facing it from any side."""
        rng = self.rng
        for _ in range(200):
            bearing, dist = rng.uniform(-math.pi, math.pi), rng.uniform(1.0, 2.6)
            x, y = dist * math.cos(bearing), dist * math.sin(bearing)
            yaw = rng.uniform(-math.pi, math.pi)
            box = Rect(x, y, BOX_SIZE[0] / 2, BOX_SIZE[1] / 2, yaw)
            if any(r.distance(x, y) < 0.9 for r in self.floor) or not self.free(x, y, 0.5):
                continue
            side = rng.uniform(-math.pi, math.pi)  # from the box's marker normal (-x)
            standoff = rng.uniform(*DROP_STANDOFF)
            dx, dy = box.to_map(-standoff * math.cos(side), -standoff * math.sin(side))
            if not self.free(dx, dy) or box.distance(dx, dy) < 0.3:
                continue
            self.floor.append(box)
            face = math.atan2(y - dy, x - dx)
            self.waypoints["drop"] = _waypoint(dx, dy, face, (0.7, 0.0, 0.2))
            self.stands.append((dx, dy))
            spec = {"x": _r(x), "y": _r(y), "yaw_deg": _r(math.degrees(yaw), 1),
                    "size": list(BOX_SIZE), "marker_id": 7}  # fmt: skip
            return spec, "drop"
        return None

    def handover(self) -> str | None:
        rng = self.rng
        for _ in range(200):
            bearing, dist = rng.uniform(-math.pi, math.pi), rng.uniform(0.8, 2.0)
            x, y = dist * math.cos(bearing), dist * math.sin(bearing)
            yaw = rng.uniform(-math.pi, math.pi)
            px, py = x + PERSON_AHEAD_M * math.cos(yaw), y + PERSON_AHEAD_M * math.sin(yaw)
            if self.free(x, y, 0.6) and self.free(px, py, 0.5):  # the person stands free too
                self.waypoints["handover"] = _waypoint(x, y, yaw, (1.0, 0.0, 1.0))
                self.stands += [(x, y), (px, py)]
                return "handover"
        return None


def _objects(rng: np.random.Generator, table: dict, target: str) -> list[dict]:
    """One to three objects of the target's class anywhere on the top, then distractors, some
    of them beside a target with a gap just wider than the hand."""
    depth, width = table["size"][0], table["size"][1]
    top = Desk(rng, half=(depth / 2, width / 2))
    n_targets = int(rng.choice([1, 2, 3], p=[0.55, 0.3, 0.15]))
    extra = {"surface": "smooth"} if target == "coin" else {}
    span = ((-depth / 2, depth / 2), (-width / 2, width / 2))
    placed = []
    for _ in range(n_targets):
        kw = dict(extra)
        if target == "card":
            kw["side"] = top.side()
        placed.append(top.draw(target, *span, yaw=(-180.0, 180.0), gap_m=0.03, **kw))
    for _ in range(int(rng.integers(0, 5))):
        kind = str(rng.choice([d for d in DISTRACTORS if d != target]))
        try:
            if rng.random() < 0.6:  # beside a target, the hand's width and a little apart
                anchor = placed[int(rng.integers(0, n_targets))]
                gap = rng.uniform(*CLUTTER_GAP)
                a = rng.uniform(-math.pi, math.pi)
                cx, cy = anchor["at"]
                r = gap + 0.07  # centre to centre: the gap plus about half of each footprint
                box = (cx + r * math.cos(a), cy + r * math.sin(a))
                placed.append(top.draw(kind, (box[0] - 0.01, box[0] + 0.01),
                                       (box[1] - 0.01, box[1] + 0.01), (-180.0, 180.0),
                                       gap_m=CLUTTER_GAP[0]))  # fmt: skip
            else:
                placed.append(top.draw(kind, *span, yaw=(-180.0, 180.0), gap_m=CLUTTER_GAP[0]))
        except NoRoom:
            continue
    for entry in placed:
        entry["on"] = table["name"]
    return placed


def draw_room(rng: np.random.Generator) -> Layout:
    """One wild mission, not yet checked for feasibility: its world, its map (in ``extra``),
    its tasks and faults. Raises :class:`NoRoom` when a draw leaves no room for a part."""
    room = _Room(rng)
    table, rect = room.table()
    views = room.viewpoints(rect, float(table["size"][2]))
    if not views:
        raise NoRoom("no free side of the table for a viewpoint")
    target = str(rng.choice(list(TARGETS), p=list(TARGETS.values())))
    objects = _objects(rng, table, target)
    world: dict[str, Any] = {"tables": [table], "objects": objects}
    map_: dict[str, Any] = {"waypoints": room.waypoints, "start": "start", "viewpoints": views}
    box = room.storage_box()
    if box is not None:
        world["storage_box"], map_["drop_point"] = box
    handover = room.handover()
    if handover is not None:
        map_["handover_point"] = handover
        world["person"] = {"at": handover}
    n_targets = sum(o["type"] == target for o in objects)
    thens = [t for t, ok in (("lay_down", box), ("handover", handover), ("hold", True)) if ok]
    weights = np.array([{"lay_down": 0.6, "handover": 0.2, "hold": 0.2}[t] for t in thens])
    tasks = [
        {"pick": target, "then": str(rng.choice(thens, p=weights / weights.sum()))}
        for _ in range(int(rng.integers(1, n_targets + 1)))
    ]
    if thens == ["hold"]:
        tasks = tasks[:1]  # nowhere to put an object down: one pick, held
    for task in tasks[:-1]:  # only the last pick may end holding: the cup is taken after it
        if task["then"] == "hold":
            task["then"] = thens[0]
    extra: dict[str, Any] = {"map": map_, "tasks": tasks}
    faults = {}
    if rng.random() < FAULT_P:
        faults["controller_failure_rate"] = FAULT_RATE
    if rng.random() < DROPOUT_P:
        faults["sensor_dropout_rate"] = DROPOUT_RATE
    if faults:
        extra["faults"] = faults
    crossing = _crossing(rng, room, views[0]) if rng.random() < CROSSING_P else None
    if crossing is not None:
        world["events"] = [crossing]
    return Layout("wild", world, target, extra)


def _crossing(rng: np.random.Generator, room: _Room, view: str) -> dict | None:
    """A person walking across the room behind a viewpoint (0.7 m behind the base, where a
    drive to or from it passes), some seconds into the run; None where that line would pass
    through a table or the box (the walker is kinematic: it would sweep objects off)."""
    wp = room.waypoints[view]
    yaw = math.radians(wp["yaw_deg"])
    fwd, left = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    mid = np.array([wp["x"], wp["y"]]) - 0.7 * fwd
    a, b = mid - 1.5 * left, mid + 1.5 * left
    line = [a + (b - a) * t for t in np.linspace(0.0, 1.0, 31)]
    if any(r.distance(float(p[0]), float(p[1])) < 0.3 for r in room.floor for p in line):
        return None
    return {"type": "person_crossing", "at_s": _r(rng.uniform(2.0, 12.0), 2),
            "from": [_r(a[0]), _r(a[1])], "to": [_r(b[0]), _r(b[1])], "speed": 1.0}  # fmt: skip


def mission_of(layout: Layout, name: str = "wild", seed: int = 0) -> dict[str, Any]:
    """A drawn layout as a mission file's content (the robot's settings left to defaults)."""
    return {
        "name": name,
        "seed": seed,
        "map": layout.extra["map"],
        "world": layout.world,
        "faults": layout.extra.get("faults", {}),
        "tasks": layout.extra["tasks"],
    }


def random_wild(rng: np.random.Generator) -> Layout:
    """A wild layout whose every pick task the feasibility check passes; the draws it
    rejected, and why, go into ``extra["feasibility"]``."""
    from pathlib import Path

    from top_app.experiments import feasibility
    from top_app.experiments.feasibility import Rejection
    from top_app.experiments.feasibility import rejected as rejection
    from top_app.missions.checks import check_mission
    from top_app.missions.loader import MissionError, validate
    from top_app.missions.schema import MissionSpec

    rejected: list[dict[str, str]] = []
    for _ in range(MAX_DRAWS):
        try:
            layout = draw_room(rng)
        except NoRoom as exc:
            rejected.append(rejection(Rejection.NO_ROOM, str(exc)))
            continue
        path = Path("wild.yaml")
        try:
            spec = validate(mission_of(layout), MissionSpec, path)
            check_mission(spec, path)
        except MissionError as exc:  # a generator bug: keep it visible, draw again
            rejected.append(rejection(Rejection.INVALID, str(exc)))
            continue
        verdict = feasibility.check(spec)
        if verdict.feasible:
            extra = {**layout.extra, "feasibility": {**verdict.as_dict(), "rejected": rejected}}
            return Layout(describe(layout), layout.world, layout.target, extra)
        rejected.append(rejection(verdict.rejection, verdict.reason))
    last = "; ".join(r["detail"] for r in rejected[-3:])
    raise NoRoom(f"no feasible wild layout in {MAX_DRAWS} draws: {last}")


def describe(layout: Layout) -> str:
    """A wild layout in a few words: the table, what lies on it, the tasks."""
    table = layout.world["tables"][0]
    d, w, h = table["size"]
    tilt = f", tilted {abs(table['tilt_deg']):.0f} deg" if table.get("tilt_deg") else ""
    n = sum(o["type"] == layout.target for o in layout.world["objects"])
    others = len(layout.world["objects"]) - n
    thens = "+".join(t["then"] for t in layout.extra["tasks"])
    views = len(layout.extra["map"]["viewpoints"])
    return (
        f"{d:.2f} x {w:.2f} m at {h:.2f} m{tilt}; {n} {layout.target}(s), {others} other(s); "
        f"{views} view(s); {thens}"
    )
