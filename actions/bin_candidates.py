"""The pile's pick points as the BIN machine chooses among them, and the order they are
tried in: seed 001's highest first (the topmost layer before those under it, within a layer
the best-scoring point, seed 003's scores), or a seeded random order, the baseline; the
points that would not hold, sides and objects whose picks missed come after the others.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from top_app.perception.bin.blobs import Blob
from top_app.perception.bin.model_pose import ModelPose
from top_app.perception.bin.pick_points import PickPoint
from top_app.perception.localize import MASS_KG
from top_app.robot.seal_loads import CUP_HOLD_N, static_loads

#: objects whose tops lie within this of each other are one layer (highest first sorts layers)
LAYER_M = 0.012
NARROW_M = 0.045  # a top narrower than this is an object's side (a box's is 28 mm)
ORDERS = ("highest_first", "random")
#: the most of the cup's rated hold a pick point's static load may take: the lift's and the
#: fold's accelerations come on top (a gelatin box held at its centre takes a third)
MAX_SEAL_LOAD = 0.8
#: a candidate whose object's top centre lies this near one whose pick missed is that object
AVOID_M = 0.03
#: a pick point this near a missed pick's point is the same place for the cup (its 18 mm lip)
POINT_MISSED_M = 0.015


@dataclass(frozen=True)
class Candidate:
    """A pick point of the pile in the map frame, with the object (blob) it lies on."""

    point: np.ndarray  # on the object's top
    normal: np.ndarray  # the top's normal there, up
    centre: np.ndarray  # the object's top centre (the blob's centroid at its top's height)
    yaw: float  # the object's major axis, map frame
    #: major, minor, and its thickness: the model's where registered, else its top's height
    #: above the bin's floor (it may lie on the floor: the most it can be)
    size: tuple[float, float, float]
    pick: PickPoint
    blob: Blob
    model: ModelPose | None = None  # its pose from its model, where it was registered
    #: where its weight hangs (map frame): the registered model's centre, or a masked part's
    #: outline's centre under its top; None where neither is known
    com: np.ndarray | None = None
    #: the labels of the higher objects its object touches (``perception.bin.cover``)
    covered_by: tuple[int, ...] = ()

    @property
    def mass_kg(self) -> float | None:
        """The mass of the class the detector named its object (None: no class, or one the
        robot has no model of)."""
        return None if self.model is None else MASS_KG.get(self.model.label)

    def seal_load(self) -> float | None:
        """The seal's static load at this pick point as a share of the cup's rated hold: the
        class's mass hanging at ``com`` (None where the class or ``com`` is unknown)."""
        mass = self.mass_kg
        if mass is None or self.com is None:
            return None
        return static_loads(mass, self.com - self.point, -self.normal).ratio(CUP_HOLD_N)

    def holds(self) -> bool:
        """Whether the cup can carry the object from here: a workpiece held by its boss, 18
        mm beside its centre, peeled off on every lift (random bin_d try 1)."""
        load = self.seal_load()
        return load is None or load <= MAX_SEAL_LOAD

    def summary(self) -> dict:
        load = self.seal_load()
        return {
            **self.pick.summary(),
            "seal_load": None if load is None else round(load, 2),
            "covered_by": list(self.covered_by),
            "at": [round(float(v), 4) for v in self.point],
            "object": self.blob.summary(),
            "model": None if self.model is None else self.model.summary(),
        }


def ordered(
    cands: list[Candidate],
    order: str,
    seed: int = 0,
    avoid: Sequence[Sequence[float]] = (),
    missed_points: Sequence[Sequence[float]] = (),
) -> list[Candidate]:
    """``highest_first``: by layer from the top, then by score; ``random``: objects in a
    seeded random order. Either way each object's best point before any object's second
    (a look's points are tried ``Bounds.bin_candidates`` at most: six points of one object out
    of reach left the others untried three looks in a row, random bin_c try 5); last the
    points whose seal the object's weight would load past the hold (tried where nothing else
    is left: a look of nothing but those ended the task, random bin_d try 5), before them the
    objects a higher one touches (seed 001's least covered first: lifted first, they carry
    their neighbour), then narrow tops, and before those the objects whose picks missed
    (their centres in ``avoid``). Among an object's points, those near a missed pick's point
    (``missed_points``) come after its others."""
    if not cands:
        return []
    nth: dict[int, int] = {}  # each candidate's place among its object's points, by score
    seen: dict[int, int] = {}
    for c in sorted(cands, key=lambda c: -c.pick.score):
        nth[id(c)] = seen.get(c.blob.label, 0)
        seen[c.blob.label] = nth[id(c)] + 1

    def tried(c: Candidate) -> bool:
        return missed_before(c, avoid)

    def point_missed(c: Candidate) -> bool:
        return near_any(c.point, missed_points, POINT_MISSED_M)

    if order == "random":
        labels = sorted({c.blob.label for c in cands})
        random.Random(seed).shuffle(labels)
        at = {label: k for k, label in enumerate(labels)}
        return sorted(
            cands,
            key=lambda c: (
                not c.holds(),
                bool(c.covered_by),
                narrow(c),
                tried(c),
                point_missed(c),
                nth[id(c)],
                at[c.blob.label],
            ),
        )
    top = max(c.blob.top_m for c in cands)

    def rank(c: Candidate) -> tuple:
        layer = math.floor((top - c.blob.top_m) / LAYER_M)
        return (
            not c.holds(),
            bool(c.covered_by),
            narrow(c),
            tried(c),
            layer,
            point_missed(c),
            nth[id(c)],
            -c.pick.score,
        )

    return sorted(cands, key=rank)


def narrow(c: Candidate) -> bool:
    """A top narrower than ``NARROW_M`` (a box standing on its side): the cup seals on it, but
    the object hangs from it by its long side and peels off in the fold (random bin tries);
    such points come last, whatever the order, when nothing else is left."""
    return min(c.size[:2]) < NARROW_M


def near_any(point: Sequence[float], points: Sequence[Sequence[float]], within: float) -> bool:
    near = np.asarray(points, float).reshape(-1, 3)
    if not len(near):
        return False
    return bool(np.linalg.norm(near - np.asarray(point, float), axis=1).min() < within)


def missed_before(c: Candidate, avoid: Sequence[Sequence[float]]) -> bool:
    """Whether ``c`` lies on an object whose pick missed (its top's centre in ``avoid``)."""
    return near_any(c.centre, avoid, AVOID_M)


def first_rate(c: Candidate, avoid: Sequence[Sequence[float]] = ()) -> bool:
    """A point ``ordered`` puts before the fallbacks: its seal holds the object, its top is
    not a side, and its object's pick has not missed."""
    return c.holds() and not narrow(c) and not missed_before(c, avoid)
