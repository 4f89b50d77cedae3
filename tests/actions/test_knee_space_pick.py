"""A card deep on a low coffee table: within reach only with the base a little under the top.

The planning scene takes the space under a table as occupied to the floor until depth shows
it free (:mod:`top_app.perception.knee_space`); the pick, finding no configuration at all,
looks under the near edge and searches again. Ground truth judges the outcome here.
"""

from __future__ import annotations

from robot_scenes import CARD

from actions.pick import PickGoal

# the front edge 0.38 m ahead of the robot, the card 0.36 m behind it, spam cans in front
COFFEE_TABLE = {"name": "desk", "x": 0.805, "y": 0.0, "size": [0.85, 1.2, 0.47]}
DEEP_CARD = {**CARD, "at": [-0.065, 0.0], "yaw_deg": 40}
SPAM = [
    {"type": "spam", "on": "desk", "at": [-0.215, -0.11], "yaw_deg": 10},
    {"type": "spam", "on": "desk", "at": [-0.21, 0.12], "yaw_deg": 80},
]


def test_a_card_deep_on_a_coffee_table_is_picked_from_under_its_edge(scene):
    s = scene([DEEP_CARD, *SPAM], desk=COFFEE_TABLE)
    found = s.find()
    goal = PickGoal(found.estimate, found.frame, found.detection.mask, found.table)
    picked = s.run(s.tools.pick, goal)
    assert picked.knee_look is not None, picked.summary()
    assert picked.knee_look["free_m2"] > picked.knee_look["free_before_m2"]
    assert picked.outcome == "picked" and picked.sucked, picked.summary()
    assert s.truth.location("card").kind == "on_cup"
    # the table, its legs and the spam cans untouched (the card lay on the table as it sealed)
    touched = [
        t
        for t in s.truth.contacts.values()
        if t.pair.other != "card" and not (t.pair.held and t.pair.face == "top")
    ]
    assert touched == [], touched
    assert s.truth.moved_objects(exclude="card") == {}
