"""Scoring with simulator ground truth: the one place the truth meets the robot's results.

The thesis's scoring system (chapter 5.1): Found, Planned, Picked, Stable and Collision, one or
zero each, and a failure stops the scoring of the categories after it (``None`` here: not
reached); TOP adds Placed for lay-down and handover. The robot's software never sees any of
this: the scorer watches the machine's transitions from outside, takes snapshots of the truth
at the moments that decide a category, and combines them with what the robot reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.engine.events import MachineEvent
from top_app.robot.types import AfterPick
from top_app.sim.ground_truth import BOX_BODY, Face, GroundTruth, Touch, Where
from top_app.sim.object_catalog import object_type

FOUND_WITHIN_M = 0.03  # an estimate this close to the object's true top centre is "found"
#: another object moved farther than this during the task is a disturbance (Collision 0)
MOVED_M = 0.01
#: a contact of the robot (any link, or the object on its cup) with anything but its target and
#: the surfaces the target is taken from and put on, harder than this, is a collision: a
#: quarter of the controllers' own safety stop (40 N), above the few newtons a cup resting on
#: a surface or a grazing link leave in the solver, about what shoves a 370 g spam can
#: (friction 0.6: 2.2 N) several times over, and well below the 65 N that ISO/TS 15066 allows
#: a robot's quasi-static contact with a person's hand; anything softer that moves something
#: is caught by ``MOVED_M``
CONTACT_N = 10.0
CATEGORIES = ("found", "planned", "picked", "stable", "collision", "placed")


@dataclass
class TaskScore:
    target: str | None  # the object's name in the world, as the scorer resolved it
    found: int | None = None
    planned: int | None = None
    picked: int | None = None
    stable: int | None = None
    collision: int | None = None
    placed: int | None = None
    estimate_error_m: float | None = None
    cup_offset_m: float | None = None  # object centre to cup axis, once it was on the cup
    touched: list[Touch] = field(default_factory=list)  # the rated contacts above CONTACT_N
    contacts: list[Touch] = field(default_factory=list)  # every contact pair's hardest moment
    moved: dict[str, float] = field(default_factory=dict)
    final_location: Where | None = None

    def as_dict(self) -> dict[str, int | None]:
        return {c: getattr(self, c) for c in CATEGORIES}


def _top_surface(truth: GroundTruth, name: str) -> np.ndarray:
    """The centre of an object's top face (what the robot's estimate refers to)."""
    pos, quat = truth.pose(name)
    height = object_type(truth.sim.bodies[name].type).size_m[2]
    return pos + Rotation.from_quat(quat).apply([0.0, 0.0, height / 2])


class TaskScorer:
    """Scores one task. Call :meth:`hook` on every machine event of the task's TOP machine,
    then :meth:`finish` with the robot's record of the task."""

    def __init__(
        self, truth: GroundTruth, candidates: list[str], then: AfterPick, state: str | None = None
    ) -> None:
        """``state``: the machine's first state (a contact is told by the state it was in)."""
        self.truth, self.candidates, self.then = truth, candidates, then
        truth.state = state
        self.target: str | None = candidates[0] if len(candidates) == 1 else None
        truth.contacts.clear()
        #: what each candidate rests on at the start: held, it may lie on that (the pick)
        self.origins = {n: truth.location(n).support for n in candidates}
        self.start = truth.poses()  # what this task moves is measured from here
        #: what earlier tasks put in the storage box: it may settle there (a coin caught
        #: leaning on a wall drops to the bottom) without anything of this task touching it
        self.in_box_at_start = {n for n in self.start if truth.location(n).kind == Where.IN_BOX}
        #: what an earlier task handed over: the person puts it away when they like
        self.given_at_start = {n for n in self.start if truth.location(n).kind == Where.HANDED_OVER}
        self.on_cup_after_pick = False
        self.on_cup_at_drop: bool | None = None
        self.cup_offset: float | None = None
        self._final: tuple[Where, list[Touch], dict[str, float]] | None = None
        self.at_find: dict[str, np.ndarray] = {}  # true top centres when the robot last looked

    def close(self) -> None:
        """The task ended: where the target is now, what was touched and moved."""
        if self.target is not None:
            where = self.truth.location(self.target).kind
            moved = {
                name: d
                for name, d in self.truth.moved_objects(
                    MOVED_M, exclude=self.target, since=self.start
                ).items()
                if not self._settled(name)
            }
            self._final = (where, list(self.truth.contacts.values()), moved)

    def _settled(self, name: str) -> bool:
        """Whether ``name`` moved only where an earlier task left it: in the box, or with
        the person it was handed to (who puts it away after a while)."""
        where = self.truth.location(name).kind
        if name in self.in_box_at_start and where == Where.IN_BOX:
            return True
        return name in self.given_at_start and where == Where.HANDED_OVER

    def resolve(self, estimate: np.ndarray | None) -> None:
        """Of several objects of the requested type, the one the robot went for: the one it
        picked if any is on the cup, else the one nearest its estimate."""
        if self.target is not None or not self.candidates:
            return
        on_cup = [n for n in self.candidates if self.truth.location(n).kind == Where.ON_CUP]
        if on_cup:
            self._target(on_cup[0])
        elif estimate is not None:
            near = min(
                self.candidates, key=lambda n: float(np.linalg.norm(self._seen(n) - estimate))
            )
            self._target(near)

    def _target(self, name: str) -> None:
        self.target = name

    def rated(self, touch: Touch) -> bool:
        """Whether a contact counts against the robot: not its touch of the target (that is
        the grasp), nor the held target on the top it was taken from or put on (the storage
        box's floor), nor the person taking it in a handover; everything else does."""
        pair = touch.pair
        if pair.other == self.target and not pair.held:
            return False
        if pair.held and pair.part == self.target:
            put_on = {self.origins.get(pair.part), BOX_BODY, *self.in_box_at_start}
            if pair.face == Face.TOP and pair.other in put_on:
                return False
            if self.then == AfterPick.HANDOVER and pair.other in self.truth.people():
                return False
        return True

    def _seen(self, name: str) -> np.ndarray:
        return self.at_find.get(name, _top_surface(self.truth, name))

    def hook(self, event: MachineEvent) -> None:
        if event.kind != "transition":
            return
        self.truth.state = event.target
        if event.state == "FIND_OBJECT":
            self.at_find = {n: _top_surface(self.truth, n) for n in self.candidates}
        if event.state == "PICK_OBJECT" and event.outcome == "picked":
            self.resolve(None)  # of several alike, the one on the cup is the task's
        if self.target is None:
            return
        where = self.truth.location(self.target).kind
        if event.state == "PICK_OBJECT" and event.outcome == "picked":
            self.on_cup_after_pick = self.on_cup_after_pick or where == Where.ON_CUP
            if where == Where.ON_CUP:
                self.cup_offset = self.truth.cup_offset(self.target)
        if event.state == "MOVE_TO_DROP_POINT":  # a person who took it already: held to them
            self.on_cup_at_drop = where == Where.ON_CUP or where == Where.HANDED_OVER

    def finish(self, run: Any, interrupted: bool = False) -> TaskScore:
        """``run`` is the robot's :class:`states.task.TaskRecord` for the task; ``interrupted``:
        the task was stopped before its end, so Placed is scored only if it happened."""
        est = None
        if run.find is not None and run.find.estimate is not None:
            est = np.asarray(run.find.estimate.position, dtype=float)
        self.resolve(est)
        score = TaskScore(self.target)
        if self.target is None:
            score.found = 0
            return score
        if self._final is None:
            self.close()
        assert self._final is not None
        score.final_location, score.contacts, score.moved = self._final
        score.touched = [t for t in score.contacts if t.peak_n > CONTACT_N and self.rated(t)]
        score.cup_offset_m = self.cup_offset
        if est is not None:
            score.estimate_error_m = float(np.linalg.norm(self._seen(self.target) - est))
        score.found = int(est is not None and score.estimate_error_m <= FOUND_WITHIN_M)
        if self.then == AfterPick.FIND or not score.found:
            return score
        planned = run.pick is not None and run.pick.planned
        score.planned = int(planned)
        if not planned:
            return score
        score.picked = int(self.on_cup_after_pick)
        if not score.picked:
            return score
        at_drop = self.on_cup_at_drop if self.on_cup_at_drop is not None else None
        if at_drop is None:  # a hold task, or it never got to the drive: is it still on?
            at_drop = score.final_location == Where.ON_CUP
        score.stable = int(at_drop)
        score.collision = int(not score.touched and not score.moved)
        if self.then in (AfterPick.LAY_DOWN, AfterPick.HANDOVER) and score.stable:
            wanted = Where.IN_BOX if self.then == AfterPick.LAY_DOWN else Where.HANDED_OVER
            score.placed = int(score.final_location == wanted)
            if interrupted and not score.placed:
                score.placed = None  # not decided: it might yet have been
        return score
