"""The scorer with several objects alike: it follows the one the robot picked, and rates what
else the task moved (from the task's start: what an earlier task put away is not this one's)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from top_app.engine.events import MachineEvent
from top_app.scoring import CONTACT_N, MOVED_M, TaskScorer
from top_app.sim.ground_truth import Face, Pair, Touch


class FakeTruth:
    """Ground truth of a few objects: where they are, which is on the cup."""

    def __init__(self, at: dict[str, tuple[float, float, float]]) -> None:
        self.at = {n: np.array(p, float) for n, p in at.items()}
        self.on_cup: str | None = None
        self.taken: str | None = None  # the person holds it
        self.contacts: dict[Pair, Touch] = {}
        self.sim = SimpleNamespace(bodies={n: SimpleNamespace(type="card") for n in at})
        self.in_box: set[str] = set()
        self.state: str | None = None

    def touch(self, part, other, force, face=Face.SIDE, held=False) -> None:
        pair = Pair(part, other, face, held)
        self.contacts[pair] = Touch(pair, force, 1.0, self.state)

    def people(self):
        return {"person"}

    def pose(self, name):
        return self.at[name].copy(), np.array([0.0, 0.0, 0.0, 1.0])

    def poses(self):
        return {n: self.pose(n) for n in self.at}

    def location(self, name):
        if name == self.on_cup:
            return SimpleNamespace(kind="on_cup", support=None)
        if name in self.in_box:
            return SimpleNamespace(kind="in_box", support=None)
        if name == self.taken:
            return SimpleNamespace(kind="handed_over", support=None)
        return SimpleNamespace(kind="on_table", support="table")

    def cup_offset(self, name):
        return 0.001

    def moved_objects(self, threshold_m, exclude=None, since=None):
        start = since or {}
        return {
            n: d
            for n, (p, _) in start.items()
            if n != exclude and (d := float(np.linalg.norm(self.at[n] - p))) > threshold_m
        }


def event(state: str, outcome: str, target: str = "next") -> MachineEvent:
    return MachineEvent("transition", "MISSION/TASK/TOP", 0.0, state, outcome, target)


def run_record(estimate):
    find = SimpleNamespace(estimate=SimpleNamespace(position=np.array(estimate)))
    return SimpleNamespace(find=find, pick=SimpleNamespace(outcome="picked", planned=True))


def test_of_two_cards_the_score_follows_the_one_on_the_cup():
    truth = FakeTruth({"card": (1.0, 0.0, 0.72), "card_2": (1.0, 0.3, 0.72)})
    scorer = TaskScorer(truth, ["card", "card_2"], "hold")
    assert scorer.target is None  # which one is the robot's choice
    truth.touch("suction_cup_link", "card_2", CONTACT_N * 3)  # the grasp is no collision
    scorer.hook(event("FIND_OBJECT", "found"))
    truth.on_cup = "card_2"
    scorer.hook(event("PICK_OBJECT", "picked"))
    assert scorer.target == "card_2"
    scorer.close()
    score = scorer.finish(run_record((1.0, 0.3, 0.72)))
    assert (score.found, score.picked, score.stable, score.collision) == (1, 1, 1, 1)


def test_what_the_task_moved_is_a_disturbance_what_lay_elsewhere_before_is_not():
    truth = FakeTruth({"card": (1.0, 0.0, 0.72), "spam": (1.0, 0.2, 0.75), "old": (0, 1.5, 0.1)})
    truth.at["old"] = np.array([0.0, 1.6, 0.1])  # an earlier task put it in the box
    scorer = TaskScorer(truth, ["card"], "hold")
    truth.on_cup = "card"
    scorer.hook(event("FIND_OBJECT", "found"))
    scorer.hook(event("PICK_OBJECT", "picked"))
    truth.at["spam"] += [MOVED_M * 1.5, 0.0, 0.0]  # pushed by this task
    scorer.close()
    score = scorer.finish(run_record((1.0, 0.0, 0.72)))
    assert set(score.moved) == {"spam"}  # not "old", which lay elsewhere when it began
    assert score.collision == 0


def test_what_settles_in_the_box_an_earlier_task_filled_is_no_disturbance():
    """A coin laid down leaning on the box's wall drops to its bottom during the next task:
    nothing of that task touched it. Knocked out of the box, it would count."""
    truth = FakeTruth({"card": (1.0, 0.0, 0.72), "coin": (0.0, 1.5, 0.19)})
    truth.in_box = {"coin"}
    scorer = TaskScorer(truth, ["card"], "hold")
    truth.on_cup = "card"
    scorer.hook(event("FIND_OBJECT", "found"))
    scorer.hook(event("PICK_OBJECT", "picked"))
    truth.at["coin"] = np.array([0.04, 1.54, 0.01])
    scorer.close()
    assert scorer.finish(run_record((1.0, 0.0, 0.72))).collision == 1
    scorer = TaskScorer(truth, ["card"], "hold")  # in the box as the next task begins
    truth.at["coin"] = np.array([0.5, 1.8, 0.0])
    truth.in_box = set()  # knocked out of it
    scorer.close()
    assert "coin" in scorer.finish(run_record((1.0, 0.0, 0.72))).moved


def _scored(truth: FakeTruth, then: str = "hold", target: str = "card"):
    scorer = TaskScorer(truth, [target], then, "MOVE_TO_NEXT_VIEWPOINT")
    truth.on_cup = target
    scorer.hook(event("PICK_OBJECT", "picked", "CHECK_PICK"))
    return scorer


def test_a_soft_touch_is_no_collision_a_hard_one_is():
    truth = FakeTruth({"card": (1.0, 0.0, 0.72)})
    scorer = _scored(truth)
    truth.touch("base_link", "table", 0.0)
    truth.touch("hand_palm_link", "spam", CONTACT_N * 0.5)
    scorer.close()
    soft = scorer.finish(run_record((1.0, 0.0, 0.72)))
    assert soft.collision == 1 and soft.touched == []
    assert {t.pair.other for t in soft.contacts} == {"table", "spam"}
    truth.touch("hand_palm_link", "spam", CONTACT_N * 2)
    scorer._final = None
    scorer.close()
    hard = scorer.finish(run_record((1.0, 0.0, 0.72)))
    assert hard.collision == 0 and [t.pair.other for t in hard.touched] == ["spam"]
    # the touch says when and in which state: the scorer told the truth the state it entered
    assert hard.touched[0].state == "CHECK_PICK" and hard.touched[0].peak_n == CONTACT_N * 2


def test_the_held_object_is_rated_too_but_not_on_where_it_is_taken_from_and_put():
    """The object on the cup is part of the robot: it may lie on its table (the pick) and on
    the storage box's floor, and be taken by the person it is handed to; pressed against the
    box's wall or a person it is not handing to, or onto another table, it collides."""
    hard = CONTACT_N * 3
    free = [
        ("table", Face.TOP, "hold"),  # pressed onto its own table as the seal forms
        ("storage_box", Face.TOP, "lay_down"),  # laid on the box's floor
        ("person", Face.SIDE, "handover"),  # the person's hand takes it
    ]
    for other, face, then in free:
        truth = FakeTruth({"card": (1.0, 0.0, 0.72)})
        scorer = _scored(truth, then)
        truth.touch("card", other, hard, face, held=True)
        assert scorer.finish(run_record((1.0, 0.0, 0.72))).collision == 1, other
    rated = [
        ("storage_box", Face.SIDE, "lay_down"),  # shoved into the box's wall
        ("person", Face.SIDE, "lay_down"),  # a person it was not giving it to
        ("desk", Face.TOP, "hold"),  # another table
        ("table", Face.SIDE, "hold"),  # its table's edge
    ]
    for other, face, then in rated:
        truth = FakeTruth({"card": (1.0, 0.0, 0.72)})
        scorer = _scored(truth, then)
        truth.touch("card", other, hard, face, held=True)
        score = scorer.finish(run_record((1.0, 0.0, 0.72)))
        assert score.collision == 0 and score.touched[0].pair.held, (other, face)
    truth = FakeTruth({"card": (1.0, 0.0, 0.72)})
    scorer = _scored(truth, "lay_down")
    truth.touch("hand_palm_link", "storage_box", hard, Face.TOP)  # the hand: always rated
    assert scorer.finish(run_record((1.0, 0.0, 0.72))).collision == 0


def test_a_card_the_person_took_as_the_robot_arrived_was_held_to_the_handover():
    """The person reaches for the card as the robot arrives: when the drive to the drop point
    ends they hold it already. It was stable, and it is placed."""
    truth = FakeTruth({"card": (1.0, 0.0, 0.72)})
    scorer = TaskScorer(truth, ["card"], "handover")
    scorer.hook(event("FIND_OBJECT", "found"))
    truth.on_cup = "card"
    scorer.hook(event("PICK_OBJECT", "picked"))
    truth.on_cup, truth.taken = None, "card"
    scorer.hook(event("MOVE_TO_DROP_POINT", "handover"))
    scorer.hook(event("HANDOVER", "handed_over"))
    score = scorer.finish(run_record((1.0, 0.0, 0.72)))
    assert (score.stable, score.placed, score.final_location) == (1, 1, "handed_over")


def test_what_the_person_puts_away_after_a_handover_is_no_disturbance():
    """The card handed over in the last task is put away (off the stage) by the person during
    the next: nothing of that task moved it."""
    truth = FakeTruth({"card": (1.0, 0.0, 0.72), "box": (1.1, 0.1, 0.73)})
    truth.taken = "card"
    scorer = TaskScorer(truth, ["box"], "hold")
    truth.on_cup = "box"
    scorer.hook(event("FIND_OBJECT", "found"))
    scorer.hook(event("PICK_OBJECT", "picked"))
    truth.at["card"] = np.array([70.0, 70.0, 0.05])  # stowed
    scorer.close()
    score = scorer.finish(run_record((1.1, 0.1, 0.73)))
    assert score.moved == {} and score.collision == 1


def test_a_scan_s_regions_are_scored_against_the_parts_nearest_them():
    import numpy as np

    from top_app.scoring.two_stage import region_truth

    regions = [[0.60, 0.00, 1], [0.65, 0.00, 2], [0.60, 0.08, 1]]
    parts = np.array([[0.601, 0.002], [0.655, 0.01], [0.64, -0.01], [0.66, 0.0], [0.8, 0.2]])
    # the second region holds three, not two; the third holds none; one part lies in none
    assert region_truth(regions, parts) == ([(1, 1), (2, 3), (1, 0)], 1)
    assert region_truth([], parts[:2]) == ([], 2)


def test_a_long_cluster_s_parts_are_in_its_outline_not_in_the_nearest_small_region():
    import numpy as np

    from top_app.scoring.two_stage import region_truth

    # a cluster 12 cm long whose centre is 6 cm from its ends, and a lone part beside its end
    regions = [[0.60, 0.00, 5], [0.675, 0.03, 1]]
    outlines = [[[0.54, -0.01], [0.66, -0.01], [0.66, 0.01], [0.54, 0.01]],
                [[0.665, 0.02], [0.685, 0.02], [0.685, 0.04], [0.665, 0.04]]]  # fmt: skip
    parts = np.array([[0.545, 0.0], [0.57, 0.0], [0.60, 0.0], [0.63, 0.0], [0.655, 0.0],
                      [0.675, 0.03], [0.8, 0.2]])  # fmt: skip
    assert region_truth(regions, parts, outlines) == ([(5, 5), (1, 1)], 1)
    # by the nearest centre alone, the cluster's far end would go to the lone part's region
    assert region_truth(regions, parts)[0] == [(5, 3), (1, 2)]
