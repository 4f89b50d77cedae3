"""Contacts as the ground truth records them and the scorer rates them: every robot link and
the object on the cup, each pair's peak force with the state and robot time it happened in."""

from __future__ import annotations

from test_suction_physics import TOP, card_at, pick
from worlds import descend, lift_for, over, smooth_move

from top_app.robot.types import AfterPick
from top_app.scoring import CONTACT_N, TaskScorer
from top_app.sim.ground_truth import Face


def test_the_hand_pressed_onto_the_desk_is_a_collision_named_by_pair_force_state_and_time(world):
    s = world([card_at(dy=0.25)])  # the card elsewhere: the cup goes down onto bare desk
    scorer = TaskScorer(s.truth, ["card"], AfterPick.HOLD, "PICK_OBJECT")
    over(s.robot, TOP + 0.02)
    t0 = s.robot.now()
    s.robot.move_joints({"arm_lift_joint": lift_for(TOP - 0.03)})  # pushes on, no touch stop
    hits = [t for t in s.truth.contacts.values() if t.pair.other == "desk"]
    assert hits, s.truth.contacts
    hardest = max(hits, key=lambda t: t.peak_n)
    assert hardest.peak_n > CONTACT_N and not hardest.pair.held
    assert hardest.pair.face == Face.TOP and hardest.state == "PICK_OBJECT"
    assert hardest.time_s >= t0
    assert scorer.rated(hardest)  # the robot's own link on a table is always a collision


def test_the_held_card_is_recorded_as_held_and_its_own_desk_is_not_rated(world):
    """Picked, the card is part of the robot: pressed back onto its desk it is recorded as a
    held contact, which the scorer lets pass (it is taken from there); the same press by a
    card from elsewhere would count."""
    s = world([card_at()])
    scorer = TaskScorer(s.truth, ["card"], AfterPick.HOLD, "PICK_OBJECT")
    _, sealed = pick(s)
    assert sealed
    descend(s.robot, TOP - 0.004, stop_on_seal=False)  # set the card down, pressing a little
    smooth_move(s.robot, {"arm_lift_joint": lift_for(0.8)}, 1.0)
    held = [t for t in s.truth.contacts.values() if t.pair.held]
    assert held and all(t.pair.part == "card" for t in held), s.truth.contacts
    on_desk = [t for t in held if t.pair.other == "desk" and t.pair.face == Face.TOP]
    assert on_desk and not any(scorer.rated(t) for t in on_desk)
    assert scorer.origins == {"card": "desk"}
