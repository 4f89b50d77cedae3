"""Scoring a two-stage task (seed 000's two rates): how many parts lie in the returnable box
(or, seed 002, stand in the fixture's holes: :mod:`top_app.scoring.fixture`) at the end
against the number asked (the picking task's success: exactly that many), and, at
each scan of the work table, the robot's estimate of the parts lying there against the true
number (the number estimation's success), as a whole and region by region (seed 000 counts the
parts of each region: a part the robot released is in the region whose outline, as the robot
saw it, holds its centre, or, for a scan without outlines, in the region nearest it within
``REGION_REACH_M``; a part in none is one the scan did not see).

Ground truth only: where each of the bin's parts is, from the simulator. The robot's own
counts come from its record (the regions' areas, the wrist's weighing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from top_app.engine.events import MachineEvent
from top_app.scoring.fixture import filled_holes
from top_app.scoring.tasks import CONTACT_N
from top_app.sim.ground_truth import GroundTruth, Touch, Where
from top_app.sim.simulation import BodyKind

SCAN_STATE = "SCAN_TABLE"
#: a part's centre this near a region's counts in it: three touching M16 nuts' centres lie
#: within 3 cm of their region's, an M5 bolt's 1.5 cm of its own
REGION_REACH_M = 0.04


@dataclass
class TwoStageScore:
    wanted: int
    objects: int = 0  # in the bin at the task's start
    in_box: int = 0  # in the returnable box at the end
    on_table: int = 0  # on the work table at the end (the strays not counted)
    strays: int = 0  # on the table before the task began (out of the bin as it was filled)
    lost: int = 0  # on the floor at the end
    #: per counting scan: (the robot's estimate, the parts truly on the table)
    counts: list[tuple[int, int]] = field(default_factory=list)
    #: per region of every scan: (its estimated count, the parts truly in it)
    regions: list[tuple[int, int]] = field(default_factory=list)
    unseen: int = 0  # parts on the table in no scanned region, over all scans
    collision: int = 1
    touched: list[Touch] = field(default_factory=list)
    #: a fixture's task (seed 002): ``in_box`` is its filled holes, these their indices
    fixture: bool = False
    holes: list[int] = field(default_factory=list)
    #: the robot's single-bolt picks off the table, and those that came up with one bolt by
    #: the wrist's weighing (seed 002's "grasped"; placed is ``in_box`` of ``picks``)
    picks: int = 0
    grasped: int = 0

    @property
    def exact(self) -> int:
        """1 where the box holds exactly the number asked: seed 000's picking success."""
        return int(self.in_box == self.wanted)

    @property
    def counts_right(self) -> int:
        return sum(int(est == true) for est, true in self.counts)

    @property
    def regions_right(self) -> int:
        return sum(int(est == true) for est, true in self.regions)

    def as_dict(self) -> dict[str, Any]:
        return {
            "objects": self.objects,
            "wanted": self.wanted,
            "in_box": self.in_box,
            "exact": self.exact,
            "on_table": self.on_table,
            "strays": self.strays,
            "lost": self.lost,
            "counts": [list(c) for c in self.counts],
            "counts_right": self.counts_right,
            "regions": [list(r) for r in self.regions],
            "regions_right": self.regions_right,
            "unseen": self.unseen,
            "collision": self.collision,
            **(
                {"fixture": True, "holes": self.holes, "picks": self.picks, "grasped": self.grasped}
                if self.fixture
                else {}
            ),
        }


class TwoStageScorer:
    """Scores one two-stage task: :meth:`hook` on its machine's events (each counting scan's
    truth is taken as the scan ends), :meth:`close` when it files, :meth:`finish` with the
    robot's record."""

    def __init__(
        self, truth: GroundTruth, fill: list[str], into: str, table: str, wanted: int,
        state: str | None = None,
    ) -> None:  # fmt: skip
        self.truth, self.fill, self.into, self.table, self.wanted = truth, fill, into, table, wanted
        truth.state = state
        truth.contacts.clear()
        self.on_table_at_scans: list[np.ndarray] = []  # (N, 2): the released parts there
        self._contacts: list[Touch] = []
        #: parts that lay on the table before the robot began (bounced out of the bin as it
        #: was filled): the bare scan's background, not parts it released, not counted
        self.strays = {n for n in fill if self._on_table(n)}

    def _inside(self, name: str, bin_name: str | None = None) -> bool:
        """Whether a part lies in a bin's inside (the returnable box's by default: its walls'
        footprint, below its rim): one resting on others there is in it too."""
        body = self.truth.sim.bodies[bin_name or self.into]
        frame = body.info["frame"]
        local = frame.rotation.inv().apply(self.truth.pose(name)[0] - frame.position)
        lx, ly, h = body.spec.inner_size
        inside = abs(local[0]) < lx / 2 and abs(local[1]) < ly / 2
        return bool(inside and local[2] < h + body.spec.wall_m)

    def _on_table(self, name: str) -> bool:
        """Whether a part lies on the work table's top (on it, or on a part on it), not in a
        bin there: over its footprint, within 5 cm above it."""
        spec = self.truth.sim.bodies[self.table].spec
        x, y, z = self.truth.pose(name)[0]
        yaw = math.radians(spec.yaw_deg)
        dx, dy = x - spec.x, y - spec.y
        u = math.cos(yaw) * dx + math.sin(yaw) * dy
        v = -math.sin(yaw) * dx + math.cos(yaw) * dy
        over = abs(u) < spec.size[0] / 2 and abs(v) < spec.size[1] / 2
        top = spec.size[2]
        return (
            over
            and top < z < top + 0.05
            and not self._in_a_bin(name)
            and not (self._on_a_fixture(name))
        )

    def _on_a_fixture(self, name: str) -> bool:
        """Whether a part is over a fixture's block (in a hole, or lying on it)."""
        for body in self.truth.sim.bodies.values():
            if body.kind != BodyKind.FIXTURE:
                continue
            frame = body.info["frame"]
            local = frame.rotation.inv().apply(self.truth.pose(name)[0] - frame.position)
            length, width, _ = body.spec.block_size()
            if abs(local[0]) < length / 2 and abs(local[1]) < width / 2:
                return True
        return False

    def _in_a_bin(self, name: str) -> bool:
        bins = [b.name for b in self.truth.sim.bodies.values() if b.kind == BodyKind.BIN]
        return any(self._inside(name, b) for b in bins)

    def _released_on_table(self) -> np.ndarray:
        """Where the parts the robot released lie on the table now (N, 2: map x, y)."""
        xy = [self.truth.pose(n)[0][:2] for n in self.fill
              if n not in self.strays and self._on_table(n)]  # fmt: skip
        return np.asarray(xy, float).reshape(-1, 2)

    def hook(self, event: MachineEvent) -> None:
        if event.kind != "transition":
            return
        self.truth.state = event.target
        if event.state == SCAN_STATE and event.outcome == "counted":
            self.on_table_at_scans.append(self._released_on_table())

    def close(self) -> None:
        self._contacts = list(self.truth.contacts.values())

    def finish(self, run: Any, interrupted: bool = False) -> TwoStageScore:
        if not self._contacts:
            self.close()
        score = TwoStageScore(self.wanted, len(self.fill))
        if self.truth.sim.bodies[self.into].kind == BodyKind.FIXTURE:
            filled = filled_holes(self.truth, self.into, self.fill)
            score.holes = sorted(filled)
            score.in_box = len(filled)
            score.fixture = True
            score.picks = int(getattr(run, "picks", 0) or 0)
            score.grasped = int(getattr(run, "grasped", 0) or 0)
        else:
            score.in_box = sum(int(self._inside(n)) for n in self.fill)
        score.on_table = len(self._released_on_table())
        score.strays = len(self.strays)
        score.lost = sum(self.truth.location(n).kind == Where.ON_FLOOR for n in self.fill)
        scans = list(run.scans) if run is not None else []
        truths = self.on_table_at_scans
        score.counts = [(s["parts"], len(t)) for s, t in zip(scans, truths, strict=False)]
        for scan, parts in zip(scans, truths, strict=False):
            regions, unseen = region_truth(scan.get("counts") or [], parts, scan.get("outlines"))
            score.regions += regions
            score.unseen += unseen
        # the magnet among the parts is its work; the arm or the hand on a table or a wall is not
        score.touched = [
            t for t in self._contacts
            if t.peak_n > CONTACT_N and t.pair.other not in self.fill and not t.pair.held
        ]  # fmt: skip
        score.collision = int(not score.touched)
        return score


def region_truth(
    counts: list[list[float]], parts: np.ndarray, outlines: list[list[list[float]]] | None = None
) -> tuple[list[tuple[int, int]], int]:
    """Each scanned region's (estimated count, parts truly in it) from its ``[x, y, count]``
    (and its outline, a convex ring of map points) and the parts' true places (N, 2), and
    the parts in no region."""
    if not len(counts):
        return [], len(parts)
    regions = np.asarray(counts, float).reshape(-1, 3)
    truly = np.zeros(len(regions), int)
    unseen = 0
    for p in np.asarray(parts, float).reshape(-1, 2):
        if outlines:
            inside = [k for k, ring in enumerate(outlines) if _in_convex(ring, p)]
        else:
            d = np.hypot(*(regions[:, :2] - p).T)
            inside = [int(np.argmin(d))] if d.min() <= REGION_REACH_M else []
        if inside:
            truly[inside[0]] += 1
        else:
            unseen += 1
    return [(int(c), int(t)) for c, t in zip(regions[:, 2], truly, strict=True)], unseen


def _in_convex(ring: list[list[float]], point: np.ndarray, tol_m: float = 1e-3) -> bool:
    """Whether ``point`` lies in the convex ring (either winding), within ``tol_m``."""
    r = np.asarray(ring, float).reshape(-1, 2)
    if len(r) < 3:
        return False
    edge = np.roll(r, -1, axis=0) - r
    length = np.maximum(np.hypot(*edge.T), 1e-12)
    # each edge's signed distance of the point: the same sign for every edge when inside
    side = (edge[:, 0] * (point[1] - r[:, 1]) - edge[:, 1] * (point[0] - r[:, 0])) / length
    return bool((side >= -tol_m).all() or (side <= tol_m).all())
