"""The pick's close look: from the hover, the hand camera re-locates the object and the cup
moves over its centre before the descent.

This is the thesis's own proposal for the coin it never picked: the head camera's estimate of
a 23 mm coin can be a centimetre off, the cup is 18 mm wide and must land within a few
millimetres of the centre to seal. Each look measures the offset between the cup's target
and the object's centre; the cup moves by it in a straight, checked line, and the next look
confirms it (or corrects again) until the offset is under the object's tolerance. Cards and
boxes (looked at where ``close_look_below_m`` admits them) get the rectangle locator: near a
table's edge their first estimate comes out a few millimetres off.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial
from typing import Protocol

import numpy as np

from actions.motion import Motion, Mover
from actions.outcomes import MotionOutcome
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.close_look import locate_disc, locate_rectangle
from top_app.perception.localize import DIAMETER, FOOTPRINT, ObjectEstimate, nominal_size
from top_app.planning.cartesian import move_cup
from top_app.robot.description import CUP_LINK
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought
from top_app.robot.types import CameraFrame

MAX_LOOKS = 3
SETTLE_S = 0.15  # the hand stops swinging before the picture
#: offsets this small are not worth a move: a coin must be sealed within a few millimetres of
#: its centre; a card or a box top seals anywhere the cup is 9 mm inside its sides, and
#: centring it to 3 mm keeps the held load balanced
DISC_DONE_M, FACE_DONE_M = 0.0008, 0.003
CORRECTION_SPEED = 0.03  # m/s
IMPLAUSIBLE_M = 0.04  # a fix this far from the cup is another object's, not the estimate's
FRAME_TRIES, FRAME_PERIOD_S = 3, 1 / 30  # a dropped hand camera frame is taken again


def gets_close_look(label: str, close_look_below_m: float, seen_size: float = 0.0) -> bool:
    """The one rule for who gets the close look: an object whose top is smaller than
    ``close_look_below_m`` (the class's known size, else the size seen). The find's threshold
    and the pick both ask this, so an object the pick verifies may be detected less surely."""
    size = nominal_size(label) or seen_size
    return 0 < size < close_look_below_m


class Fix(Protocol):
    """A locator's answer: the face's centre in the map frame (a rectangle's also has a yaw)."""

    position: np.ndarray

    def summary(self) -> dict: ...


@dataclass(frozen=True)
class Locator:
    """How the hand camera finds one class: ``locate(frame, prior)`` gives a fix (with a
    ``position``, maybe a ``yaw``) or None. ``verifies``: a miss means nothing is there (the
    coin's detector fires on wood grain; a card's never does, so a card's miss is the
    locator's and the first estimate stands)."""

    locate: Callable[[CameraFrame, np.ndarray], Fix | None]
    verifies: bool
    size: tuple[float, float]  # the top face's extent (long, short): the estimate's once seen
    done_m: float  # an offset under this needs no move


def locator_for(estimate: ObjectEstimate) -> Locator | None:
    """The close-range locator for the estimate's class, None where its shape is not known."""
    normal = np.asarray(estimate.normal, float) / np.linalg.norm(estimate.normal)
    if estimate.label in DIAMETER:
        d = DIAMETER[estimate.label]
        return Locator(partial(locate_disc, normal=normal, diameter_m=d), True, (d, d), DISC_DONE_M)
    if estimate.label in FOOTPRINT:
        size = FOOTPRINT[estimate.label]
        face = partial(locate_rectangle, normal=normal, yaw=estimate.yaw, size_m=size)
        return Locator(face, False, size, FACE_DONE_M)
    return None


@dataclass
class CloseLook:
    """What the close look saw and did; ``estimate`` is the corrected one."""

    estimate: ObjectEstimate
    looks: list[dict] = field(default_factory=list)
    correction: np.ndarray = field(default_factory=lambda: np.zeros(3))  # of the estimate
    residual_m: float | None = None  # the last look's cup-to-centre offset, if it needed no move
    motion: Motion | None = None  # a correction move that failed
    reason: str = ""
    verifies: bool = True  # whether a first look that sees nothing means nothing is there

    @property
    def ok(self) -> bool:
        return self.motion is None or self.motion.ok

    @property
    def seen(self) -> bool:
        return any(look.get("seen") for look in self.looks)

    @property
    def absent(self) -> bool:
        """The very first look saw no such object, and the locator is one that would have: it
        is not where it was thought to be."""
        return self.verifies and bool(self.looks) and not self.seen

    def summary(self) -> dict:
        return {
            "looks": len(self.looks),
            "seen": self.seen,
            "correction_mm": [round(1000 * float(c), 2) for c in self.correction],
            "correction_norm_mm": round(1000 * float(np.linalg.norm(self.correction)), 2),
            "residual_mm": None if self.residual_m is None else round(1000 * self.residual_m, 2),
            "reason": self.reason,
            "fixes": self.looks,
        }


def _cup_on_plane(robot: Robot, point: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Where the cup's axis meets the object's surface plane."""
    cup = robot.link_pose(CUP_LINK)
    axis = cup.rotation.as_matrix()[:, 2]
    denom = float(axis @ normal)
    if abs(denom) < 1e-6:
        return cup.position
    return cup.position + float((point - cup.position) @ normal) / denom * axis


def _hand_frame(robot: Robot) -> CameraFrame | None:
    """A hand camera frame that is not a dropped one (black, no data), ``FRAME_TRIES`` tries
    a frame period apart; None if every one dropped (wild seed 131 try 10: a dropped frame
    read as "no coin here" ruled the real coin out for the rest of the task)."""
    for _ in range(FRAME_TRIES):
        frame = robot.hand_camera()
        if not frame.dropped:
            return frame
        robot.wait(FRAME_PERIOD_S)
    return None


def take_close_look(
    robot: Robot,
    mover: Mover,
    estimate: ObjectEstimate,
    replan: Callable[[np.ndarray], Motion],
    ctx: GoalContext,
) -> CloseLook:
    """Look down with the hand camera (the cup hovering above ``estimate``) and move the cup
    over the object's centre; the estimate comes back corrected. ``replan(centre)`` plans and
    executes a motion to the hover above ``centre``, for corrections no straight line makes."""
    out = CloseLook(estimate)
    locator = locator_for(estimate)
    if locator is None:
        out.reason = f"no close-range locator for {estimate.label}"
        return out
    out.verifies = locator.verifies
    normal = np.asarray(estimate.normal, float) / np.linalg.norm(estimate.normal)
    for k in range(MAX_LOOKS):
        ctx.check_cancel()
        robot.wait(SETTLE_S)
        frame = _hand_frame(robot)
        if frame is None:  # no picture is no evidence: the object is not ruled out
            out.looks.append({"look": k + 1, "dropped": True})
            out.reason = f"no hand camera frame on look {k + 1}: the last estimate stands"
            out.verifies = False
            return out
        fix = locator.locate(frame, out.estimate.position)
        charge_perception(robot, Thought.CLOSE_LOOK)
        if fix is None:
            out.looks.append({"look": k + 1, "seen": False})
            out.reason = f"not seen by the hand camera on look {k + 1}: the last estimate stands"
            return out
        # against where the cup really is (joint states), not where it was sent: the arm
        # settles a few millimetres off its target, which is as much as a coin forgives
        offset = fix.position - _cup_on_plane(robot, fix.position, normal)
        offset -= (offset @ normal) * normal  # along the surface only: the plane is known
        distance = float(np.linalg.norm(offset))
        out.looks.append(
            {"look": k + 1, "seen": True, "offset_mm": round(1000 * distance, 2), **fix.summary()}
        )
        if distance > IMPLAUSIBLE_M:
            out.reason = f"implausible offset on look {k + 1}: the last estimate stands"
            return out
        out.correction = out.correction + (fix.position - out.estimate.position)
        yaw = getattr(fix, "yaw", out.estimate.yaw)  # a rectangle's sides, measured closer
        out.estimate = replace(out.estimate, position=fix.position, yaw=yaw, extent=locator.size)
        if distance < locator.done_m:
            out.residual_m = distance
            return out
        ctx.feedback({"phase": "close_look", "look": k + 1, "offset_mm": 1000 * distance})
        # a straight move of the arm alone, else of arm and base; where neither line is free
        # (the base beside the table), a planned motion to the corrected hover
        for move_base in (False, True):
            path = move_cup(
                mover.world,
                mover.q_now(),
                offset,
                distance,
                speed=CORRECTION_SPEED,
                move_base=move_base,
            )
            if path.ok:
                motion = mover.straight(path, cancel=ctx.cancel_event)
                break
        else:
            motion = replan(fix.position)
        # nothing moved: descend from here, check-pick judges
        if motion.status is MotionOutcome.NO_PLAN:
            out.reason = f"no correction move ({motion.reason}): descending from here"
            return out
        if not motion.ok:
            out.motion, out.reason = motion, f"correction move: {motion.reason}"
            return out
    out.reason = f"still moving after {MAX_LOOKS} looks"
    return out
