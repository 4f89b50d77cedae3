"""Scoring a bin task (seed 001's Table 3): what was picked, what lies where the grid says,
how well it is turned, and what the robot hit.

The scorer follows the objects the robot actually took: at each pick the one on the cup, at
each placement the one that was on it; at the end, where each lies. An object counts as
placed when it rests on the task's table within ``PLACED_WITHIN_M`` of its cell; its pose
error is the angle between its long side and the grid's columns (a rectangle's half turn is
the same pose), scored within 5 and within 15 degrees as the seed does, and whether it lies
face up (its front) where the task asks for the orientation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.engine.events import MachineEvent
from top_app.robot.description import CUP_LINK
from top_app.scoring.tasks import CONTACT_N
from top_app.sim.ground_truth import Face, GroundTruth, Touch, Where

PLACED_WITHIN_M = 0.03  # an object's centre this near its cell is where the grid says
WITHIN_DEG = (5.0, 15.0)  # seed 001's two pose tolerances


@dataclass
class BinScore:
    wanted: int | None
    objects: int = 0  # in the bin at the task's start
    #: objects a pick took out of the bin (on the cup after the lift), each once: one dropped
    #: back in the fold and picked again is one object (seed 001 scores per object)
    picked: int = 0
    placed: int = 0  # objects on the table within PLACED_WITHIN_M of their cells
    within_5_deg: int = 0
    within_15_deg: int = 0
    face_up: int = 0
    #: placed objects whose region the detector had named with their own class (seed 001's
    #: detection accuracy, over what was taken out)
    classified: int = 0
    collision: int = 1  # 1: no contact above CONTACT_N that counts against the robot
    left_in_bin: int = 0
    placements: list[dict[str, Any]] = field(default_factory=list)
    touched: list[Touch] = field(default_factory=list)

    def as_dict(self) -> dict[str, int | None]:
        return {
            "objects": self.objects,
            "wanted": self.wanted,
            "picked": self.picked,
            "placed": self.placed,
            "within_5_deg": self.within_5_deg,
            "within_15_deg": self.within_15_deg,
            "face_up": self.face_up,
            "classified": self.classified,
            "collision": self.collision,
            "left_in_bin": self.left_in_bin,
        }


def yaw_error_deg(quat: np.ndarray, grid_yaw: float) -> float:
    """The angle between the object's long side (its x) and the grid's columns, in the
    table's plane, a half turn being the same pose (0 to 90 degrees)."""
    x = Rotation.from_quat(quat).apply([1.0, 0.0, 0.0])
    yaw = math.atan2(x[1], x[0])
    return abs(math.degrees(math.remainder(yaw - grid_yaw, math.pi)))


class BinTaskScorer:
    """Scores one bin task: :meth:`hook` on every event of its BIN machine, :meth:`close`
    when it files, then :meth:`finish` with the robot's record."""

    def __init__(
        self,
        truth: GroundTruth,
        fill: list[str],
        table: str,
        cells: list[tuple[float, float]],
        grid_yaw: float,
        wanted: int | None,
        state: str | None = None,
    ) -> None:
        self.truth, self.fill, self.table = truth, list(fill), table
        self.cells, self.grid_yaw, self.wanted = cells, grid_yaw, wanted
        truth.state = state
        truth.contacts.clear()
        self.picked: list[str] = []  # on the cup after each pick that took one
        self.held: str | None = None
        self.put: list[tuple[int, str | None]] = []  # (k, object) per placement, in order
        self._contacts: list[Touch] = []

    def _on_cup(self) -> str | None:
        return next((n for n in self.fill if self.truth.location(n).kind == Where.ON_CUP), None)

    def hook(self, event: MachineEvent) -> None:
        if event.kind != "transition":
            return
        self.truth.state = event.target
        if event.state == "PICK_FROM_BIN" and event.outcome == "picked":
            self.held = self._on_cup()
            if self.held is not None:
                self.picked.append(self.held)
        if event.state == "PLACE_ON_TABLE" and event.outcome == "placed":
            self.put.append((len(self.put), self.held))  # its cell: the robot's record's
            self.held = None

    def close(self) -> None:
        self._contacts = list(self.truth.contacts.values())

    def rated(self, touch: Touch) -> bool:
        """Whether a contact counts against the robot: not the cup or the hand on the pile's
        objects (picking among them), nor a held object on the pile, the bin or the table it
        is put on; the bin's walls, the tables and anything else do."""
        pair = touch.pair
        if pair.other in self.fill and not pair.held:
            return pair.part not in CUP_PARTS
        if pair.held and pair.part in self.fill:
            if pair.other in self.fill:
                return False
            return not (pair.face == Face.TOP and pair.other == self.table)
        return True

    def finish(self, run: Any, interrupted: bool = False) -> BinScore:
        if not self._contacts:
            self.close()
        score = BinScore(self.wanted, len(self.fill), picked=len(set(self.picked)))
        score.touched = [t for t in self._contacts if t.peak_n > CONTACT_N and self.rated(t)]
        score.collision = int(not score.touched)
        intended = [p["cell"] for p in run.placed] if run is not None else []
        claimed = [p.get("class") for p in run.placed] if run is not None else []
        for k, name in self.put:
            cell_k = intended[k] if k < len(intended) else k  # the cell the robot chose
            entry: dict[str, Any] = {"cell": cell_k, "object": name}
            if name is not None and k < len(claimed):
                kind = self.truth.type_of(name)
                entry |= {"type": kind, "class": claimed[k]}
            if name is not None and cell_k < len(self.cells):
                where = self.truth.location(name)
                pos, quat = self.truth.pose(name)
                error = float(np.linalg.norm(pos[:2] - np.asarray(self.cells[cell_k])))
                on_table = where.kind == Where.ON_TABLE and where.support == self.table
                yaw_err = yaw_error_deg(quat, self.grid_yaw)
                up = float(Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])[2]) > 0.0
                entry |= {
                    "where": str(where.kind),
                    "error_m": round(error, 4),
                    "yaw_error_deg": round(yaw_err, 1),
                    "face_up": up,
                }
                if on_table and error <= PLACED_WITHIN_M:
                    score.placed += 1
                    score.within_5_deg += int(yaw_err <= WITHIN_DEG[0])
                    score.within_15_deg += int(yaw_err <= WITHIN_DEG[1])
                    score.face_up += int(up)
                    score.classified += int(entry.get("class") == entry.get("type"))
            score.placements.append(entry)
        score.left_in_bin = sum(
            1 for n in self.fill if self.truth.location(n).kind in (Where.IN_BIN, Where.ON_OBJECT)
        )
        return score


#: the robot's links that may touch the pile's objects: the cup and its nozzle
CUP_PARTS = frozenset({CUP_LINK, "hand_suction_link"})
