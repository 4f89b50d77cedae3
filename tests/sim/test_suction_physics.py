"""Suction physics in the simulator: the effects the thesis's failures came from.

Each test drives the robot only through the robot interface (as the software will) and judges
the outcome through the ground-truth module (as scoring will).
"""

from __future__ import annotations

import math

import pybullet as p
import pytest
from worlds import CUP_XY, UNDER_CUP, descend, lift_for, over, smooth_move

from actions.bin_pick import TILT_LIMIT_DEG
from actions.place import let_go
from top_app.robot.types import Stop, StopCause

TOP = 0.72  # desk height


def card_at(dy: float = 0.0, **extra) -> dict:
    return {
        "type": "card",
        "on": "desk",
        "at": [UNDER_CUP[0], UNDER_CUP[1] + dy],
        "yaw_deg": 0,
        **extra,
    }


def pick(s, cup_above: float = 0.75):
    """Cup above the object, suction on, slow descent to a seal or contact, settle, slow lift."""
    r = s.robot
    over(r, cup_above)
    r.set_suction(True)
    result = descend(r, TOP - 0.008)
    r.wait(0.5)
    sealed = r.suction().sucked
    smooth_move(r, {"arm_lift_joint": lift_for(0.82)}, 2.0)
    return result, sealed


def test_a_sealed_card_lifts_and_stays_on_through_arm_motion(world):
    """Cup centred on the card: seal, lift, swing the arm and turn the base; it stays on."""
    s = world([card_at()])
    result, sealed = pick(s)
    assert result.stop == Stop(StopCause.SEALED) and result.reason == "sealed" and sealed
    assert s.truth.location("card").kind == "on_cup"
    assert s.robot.move_joints({"arm_flex_joint": -1.1, "wrist_flex_joint": -2.0}).succeeded
    assert s.robot.move_joints({"base_yaw_joint": 1.2, "arm_roll_joint": 0.8}).succeeded
    assert s.truth.location("card").kind == "on_cup"
    assert s.robot.suction().sucked


def pull_sideways(s, newtons: float, seconds: float = 0.3) -> None:
    """A steady sideways pull on the held card, as a snag on an edge would give."""
    sim = s.sim
    body = sim.bodies["card"].id
    active = [True]

    def pull(dt: float) -> None:
        if not active[0]:
            return
        pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=sim.client)
        p.applyExternalForce(
            body, -1, [0.0, newtons, 0.0], pos, p.WORLD_FRAME, physicsClientId=sim.client
        )

    sim.on_pre_step(pull)
    try:
        s.robot.wait(seconds)
    finally:
        active[0] = False


def test_an_edge_grasp_holds_gently_but_a_pull_a_full_seal_resists_tears_it_off(world):
    """Cup over the card's long edge: a partial seal lifts it on a smooth motion, but holds
    less: a 1.2 N pull that a centred grasp shrugs off tears it away (the thesis's 'card
    dropped after an edge grasp'). The arm's own accelerations are far too small for that on a
    5 g card once the servo moves its targets at every physics step."""
    full = world([card_at()])
    pick(full)
    pull_sideways(full, 1.2)
    assert full.truth.location("card").kind == "on_cup"
    s = world([card_at(dy=0.021)])
    _, sealed = pick(s)
    assert sealed and 0.0 < s.robot.cup.attachment.quality < 0.6
    assert s.truth.location("card").kind == "on_cup"
    s.robot.move_joints({"arm_flex_joint": -1.1, "wrist_flex_joint": -2.0})
    assert s.truth.location("card").kind == "on_cup"  # gentle enough for a light card
    pull_sideways(s, 1.2)
    assert s.truth.location("card").kind in ("on_table", "on_floor", "elsewhere")
    assert not s.robot.suction().sucked


def test_an_embossed_coin_never_seals_and_a_smooth_one_does(world):
    """The default coin is embossed: the descent ends at contact, the sensor stays false."""
    coin = {"type": "coin", "on": "desk", "at": UNDER_CUP}
    s = world([coin])
    result, sealed = pick(s)
    assert result.stop == Stop(StopCause.TOUCHED) and result.reason == "touched" and not sealed
    assert s.truth.location("coin").kind == "on_table"
    smooth = world([{**coin, "surface": "smooth"}])
    result, sealed = pick(smooth)
    assert sealed and smooth.truth.location("coin").kind == "on_cup"


def test_a_cup_off_the_object_does_not_pick_it(world):
    """Cup on the bare desk next to the card: the desk may seal, but nothing comes up."""
    s = world([card_at(dy=0.08)])
    pick(s)
    assert s.truth.location("card").kind == "on_table"
    assert not s.robot.suction().sucked  # lifted off the desk: the seal is gone


def test_residual_vacuum_keeps_the_card_until_dragged_against_an_edge(world):
    """Suction off: the card stays stuck (sensor still true), until the cup drags it over the
    side of the spam can, which scrapes it off (the thesis's lay-down manoeuvre)."""
    spam = {"type": "spam", "on": "desk", "at": [UNDER_CUP[0] + 0.02, UNDER_CUP[1] - 0.12]}
    s = world([card_at(), spam])
    pick(s)
    r = s.robot
    r.set_suction(False)
    r.wait(3.0)
    assert s.truth.location("card").kind == "on_cup" and r.suction().sucked
    smooth_move(r, {"arm_lift_joint": lift_for(TOP + 0.05)}, 1.5)  # card below the can's top
    r.move_joints({"base_y_joint": -0.2})  # sweep the card into the can's side
    assert s.truth.location("card").kind != "on_cup"
    assert not r.suction().sucked


def test_residual_vacuum_decays_and_the_card_falls_within_about_a_minute(world):
    """Pressure sensor: false before, true on the seal, still true a while after suction off,
    false as the residual decays; the card falls once the hold drops below its weight."""
    s = world([card_at()])
    r = s.robot
    assert not r.suction().sucked
    _, sealed = pick(s)
    assert sealed
    r.set_suction(False)
    readings, fell_at = [], None
    for second in range(1, 91):
        r.wait(1.0)
        readings.append(r.suction().sucked)
        if fell_at is None and s.truth.location("card").kind != "on_cup":
            fell_at = second
    assert readings[0] and readings[10]  # still stuck, still reading true
    assert not readings[-1]
    assert fell_at is not None and 30 <= fell_at <= 75


def test_a_hand_driven_into_a_card_displaces_it(world):
    """The thesis's most common pick failure: the hand pushes the card along the desk."""
    s = world([card_at(dy=0.05)])
    r = s.robot
    over(r, TOP + 0.003)
    descend(r, TOP + 0.0005, stop_on_seal=False)  # cup rim beside the card, below its top
    r.move_joints({"base_y_joint": 0.06})  # sweep the hand into the card's edge
    assert s.truth.displacement("card") > 0.02
    assert "card" in s.truth.peak_by_body()  # no target set: touching the card counts as contact
    assert s.truth.moved_objects() == {"card": pytest.approx(s.truth.displacement("card"))}
    assert s.truth.location("card").kind == "on_table"


def test_the_seal_feels_a_hanging_box_s_weight(world):
    """Lifted, the gelatin box (97 g) loads the seal with its weight, 0.95 N of the 3 N a full
    seal holds. (It once counted as a push: pybullet gives the constraint's force on the cup,
    the opposite of the force on the box, and the weight of what hung was never felt.)"""
    box = {"type": "box", "on": "desk", "at": UNDER_CUP, "yaw_deg": 0}
    s = world([box])
    _, sealed = pick(s, cup_above=0.78)
    assert sealed and s.truth.location("box").kind == "on_cup"
    s.robot.wait(0.5)
    assert s.robot.cup.attachment.load == pytest.approx(0.097 * 9.81, rel=0.15)


def test_a_box_carried_with_the_cup_face_upright_stays_on(world):
    """In the carry pose the cup's face stands upright: the box's weight is a shear on the lip
    (0.95 N of the 2.4 N its friction holds) and a peel through its centre of mass, 15 mm out
    (1.5 N of the 3 N the vacuum holds). Counted as one sum, the two tore it off at the fold
    that the thesis's robot carried it through 34 times in 35."""
    box = {"type": "box", "on": "desk", "at": UNDER_CUP, "yaw_deg": 0}
    s = world([box])
    _, sealed = pick(s, cup_above=0.78)
    assert sealed
    carry = {"arm_flex_joint": 0.0, "arm_roll_joint": -1.57, "wrist_flex_joint": -1.57}
    smooth_move(s.robot, {"arm_lift_joint": 0.3, **carry}, 3.0)
    s.robot.wait(1.0)
    assert s.truth.location("box").kind == "on_cup"
    att = s.robot.cup.attachment
    assert att.shear == pytest.approx(0.95, abs=0.1)  # the weight, along the lip


def test_a_cup_tilted_by_a_degree_draws_a_flat_face_in_for_a_full_seal(world):
    """The first touch of a slightly tilted cup meets part of its rim only; the vacuum pulls
    the rest of a card's flat face in, so the seal is full, not the first touch's."""
    s = world([card_at()])
    over(s.robot, 0.75)
    s.robot.move_joints({"wrist_flex_joint": -math.pi / 2 + math.radians(1.5)})
    s.robot.set_suction(True)
    descend(s.robot, TOP - 0.008)
    s.robot.wait(0.5)
    assert s.robot.cup.attachment is not None
    assert s.robot.cup.attachment.quality == pytest.approx(1.0)


@pytest.mark.parametrize("tilt_deg, seals", [(TILT_LIMIT_DEG, True), (15.0, False)])
def test_the_bin_pick_s_tool_tilt_limit_is_what_the_cup_seals_at(world, tilt_deg, seals):
    """The bin pick tilts the cup away from a wall up to ``TILT_LIMIT_DEG`` from a face's
    normal: pressed onto a gelatin box's flat top that tilted, the cup seals and holds; at 15
    degrees the far side of the lip stands off the face and nothing seals."""
    s = world([{"type": "box", "on": "desk", "at": UNDER_CUP, "yaw_deg": 0}])
    over(s.robot, 0.80)
    s.robot.move_joints({"wrist_flex_joint": -math.pi / 2 + math.radians(tilt_deg)})
    s.robot.set_suction(True)
    descend(s.robot, TOP - 0.008)
    s.robot.wait(0.5)
    assert s.robot.suction().sucked is seals
    assert (s.robot.cup.attachment is not None) is seals


@pytest.mark.parametrize("then", ["lift", "slide"])
def test_a_box_sealed_off_its_centre_peels_off_a_lift_but_slides_with_the_cup(world, then):
    """The bin pick's slide (actions/bin_slide.py) rests on this: a 100 g cracker box sealed
    35 mm from its centre of mass peels off when lifted, but dragged 5 cm over the top it lies
    on it stays on the cup (the top bears its weight, the seal only the friction), and let go
    it lies where it was slid to, for a pick at its centre."""
    off = 0.035
    s = world([{"type": "cracker_saltine", "on": "desk", "yaw_deg": 0,
                "at": [UNDER_CUP[0] + off, UNDER_CUP[1]]}])  # fmt: skip
    r = s.robot
    start = s.truth.pose("cracker_saltine")[0].copy()
    over(r, TOP + 0.06)
    r.set_suction(True)
    result = descend(r, TOP + 0.026 - 0.008)
    r.wait(0.5)
    assert result.stop == Stop(StopCause.SEALED) and r.suction().sucked
    if then == "lift":
        smooth_move(r, {"arm_lift_joint": lift_for(TOP + 0.15)}, 2.0)
        assert s.truth.location("cracker_saltine").kind != "on_cup"
        return
    smooth_move(r, {"base_x_joint": -0.05}, 2.0)
    assert r.suction().sucked and s.truth.location("cracker_saltine").kind == "on_cup"
    let_go(r, 0.1)
    smooth_move(r, {"arm_lift_joint": lift_for(TOP + 0.1)}, 1.0)
    moved = s.truth.pose("cracker_saltine")[0] - start
    assert s.truth.location("cracker_saltine").kind == "on_table"
    assert moved[0] == pytest.approx(-0.05, abs=0.005) and abs(moved[1]) < 0.005


def pin_head_down(s) -> int:
    """A pushpin lying head down, needle up, right under the cup (the way most land)."""
    sim = s.sim
    body = sim.bodies["pushpin"].id
    head_half = 0.0015  # the head is 3 mm thick; the pin's origin is its head's centre
    p.resetBasePositionAndOrientation(
        body, [CUP_XY[0], CUP_XY[1], TOP + head_half], [1, 0, 0, 0], physicsClientId=sim.client
    )
    sim.settle(0.5)
    return body


@pytest.mark.parametrize("tool, lifted", [("nozzle", True), ("suction", False)])
def test_the_nozzle_takes_a_pin_s_needle_and_lifts_it_the_cup_cannot(world, tool, lifted):
    """Seed 001's small nozzle: its bore slips over a pushpin's needle and its lip seals on
    the 10 mm head's underside; the HSR's 18 mm cup overhangs the head, seals on the desk
    around it (the pressure sensor reads a seal) and lifts nothing."""
    s = world([{"type": "pushpin", "on": "desk", "at": UNDER_CUP}], tool=tool)
    pin_head_down(s)
    over(s.robot, 0.76)
    s.robot.set_suction(True)
    result = descend(s.robot, TOP - 0.004)
    assert result.stop == Stop(StopCause.SEALED)
    s.robot.wait(0.5)
    smooth_move(s.robot, {"arm_lift_joint": lift_for(0.82)}, 2.0)
    assert (s.truth.location("pushpin").kind == "on_cup") is lifted
    assert s.robot.suction().sucked is lifted  # off the desk, the cup leaks
