"""Every experiment's tries are valid missions (loaded by the real loader, nothing simulated),
laid out as the thesis describes, with seeds that depend only on the try itself."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from top_app.experiments.catalog import EXPERIMENTS, build_tries, try_seed
from top_app.experiments.layouts import CROSSING, DESK, THESIS_POSITIONS
from top_app.experiments.variants import BadVariant, Variant, parse_variant, with_variants
from top_app.missions.checks import footprint
from top_app.missions.loader import load_mission
from top_app.missions.schema import ObjectSpec

THE_NAMES = [
    "exp1_card",
    "exp2_obstacles",
    "exp3_spam_front",
    "exp4_box",
    "exp5_tilted",
    "coin",
    "coin_smooth",
    "edge_card",
    "edge_box",
    "card_on_box",
    "crowded",
    "person_crossing",
    "controller_faults",
    "lay_down",
    "handover",
]


def load(tmp_path: Path, mission: dict):
    path = tmp_path / f"{mission['name']}.yaml"
    path.write_text(yaml.safe_dump(mission, sort_keys=False), encoding="utf-8")
    return load_mission(path)


def test_the_experiment_names():
    bins = ["bin_a", "bin_b", "bin_c", "bin_c_random", "bin_c_straight", "bin_d", "bin_box"]
    two_stage = [
        "two_stage_nuts",
        "two_stage_bolts",
        "two_stage_fixture",
        "two_stage_nuts_high",
        "two_stage_nuts_single",
    ]
    # the bin tries: tests/experiments/test_bin_tries.py; the two-stage ones: test_two_stage_tries
    # wild: tests/experiments/test_wild.py
    assert list(EXPERIMENTS) == [*THE_NAMES, "wild", *bins, *two_stage]
    assert [n for n, e in EXPERIMENTS.items() if e.thesis] == THE_NAMES[:5]
    assert [n for n, e in EXPERIMENTS.items() if not e.default] == [*bins, *two_stage]


@pytest.mark.parametrize("name", THE_NAMES)
def test_every_try_is_a_valid_mission(tmp_path, name):
    tries = build_tries([name], trials=2, random=6, base_seed=7)
    copies = 1 + len(EXPERIMENTS[name].variants)  # each built-in variant runs them again
    assert [t.series for t in tries].count("random") == 6 * copies
    for t in tries:
        mission = load(tmp_path, t.mission)
        spec = mission.spec
        assert spec.seed == t.seed
        assert spec.map.start == "start" and spec.map.waypoints["start"].gaze == (1.0, 0.0, 0.3)
        assert spec.world.tables[0].name == "desk"
        assert len(spec.tasks) == 1 and spec.tasks[0].then == EXPERIMENTS[name].then


def test_experiment_1_is_the_pattern_with_the_card_turned_over_between_tries():
    tries = build_tries(["exp1_card"])
    assert len(tries) == 25  # five positions, five tries each
    for n, t in enumerate(tries):
        (card,) = t.mission["world"]["objects"]
        at, yaw = THESIS_POSITIONS[n // 5]
        assert card["at"] == list(at) and card["yaw_deg"] == yaw
        assert card["side"] == ("front" if n % 5 % 2 == 0 else "back")
    assert len(build_tries(["exp1_card"], trials=1)) == 5


def test_the_other_layouts():
    def world(name: str) -> dict:
        return build_tries([name], trials=1)[0].mission["world"]

    assert [o["type"] for o in world("exp2_obstacles")["objects"]] == ["card", "spam", "mustard"]
    exp3 = world("exp3_spam_front")["objects"]
    assert exp3[1]["type"] == "spam" and exp3[1]["at"][0] < exp3[0]["at"][0]  # nearer the robot
    assert build_tries(["exp4_box"], trials=1)[0].mission["tasks"][0]["pick"] == "box"
    assert world("exp5_tilted")["tables"][0]["tilt_deg"] == 10.0
    assert len(world("crowded")["objects"]) >= 6
    assert world("card_on_box")["objects"][1]["on"] == "box"
    assert world("lay_down")["storage_box"]["marker_id"] == 7
    assert world("handover")["person"] == {"at": "handover"}
    faults = build_tries(["controller_faults"], trials=1)[0].mission["faults"]
    assert faults["controller_failure_rate"] == pytest.approx(0.067)
    assert build_tries(["exp1_card"], trials=1)[0].mission["faults"]["controller_failure_rate"] == 0


def test_the_crossing_person_passes_through_the_arms_workspace_but_sweeps_no_object():
    for t in build_tries(["person_crossing"], trials=1, random=20):
        (event,) = t.mission["world"]["events"]
        assert event == CROSSING
        x = event["from"][0]
        (card,) = t.mission["world"]["objects"]
        corners = footprint(ObjectSpec.model_validate(card), (0.086, 0.054, 0.0008))
        near_edge = 0.60 + corners[:, 0].min()  # the desk's centre is at x = 0.60
        assert x + 0.18 <= near_edge  # the walker's front stays before the card
        assert x - 0.18 > 0.21  # and clear of the robot's base at the start
        # in front of the robot's centre line about 1.5 s into the run
        t_centre = event["at_s"] + abs(event["from"][1]) / event["speed"]
        assert t_centre == pytest.approx(1.5, abs=0.1)


def test_seeds_depend_on_the_try_not_on_what_runs_beside_it():
    alone = build_tries(["exp3_spam_front"], trials=3, random=2, base_seed=5)
    everything = [t for t in build_tries(trials=3, random=2, base_seed=5)]
    same = [t for t in everything if t.experiment == "exp3_spam_front"]
    assert [(t.seed, t.mission) for t in alone] == [(t.seed, t.mission) for t in same]
    assert [t.id for t in everything] == list(range(len(everything)))
    # distinct, except that a twin repeats its base experiment's seeds
    own = [t for t in everything if not (EXPERIMENTS[t.experiment].twin or t.variant)]
    assert len({t.seed for t in own}) == len(own)
    assert try_seed(5, "exp3_spam_front", "fixed", 0) != try_seed(6, "exp3_spam_front", "fixed", 0)
    # the randomised layouts differ from try to try
    layouts = [t.mission["world"]["objects"][0]["at"] for t in alone if t.series == "random"]
    assert layouts[0] != layouts[1]


def test_unknown_names_are_refused_with_the_list():
    with pytest.raises(KeyError, match="known: exp1_card, exp2_obstacles"):
        build_tries(["exp9"])


def test_the_fixed_layouts_are_those_of_the_thesis_missions(tmp_path):
    """The catalog mirrors missions/thesis_exp*.yaml (experiment 3 adds the thesis's mustard),
    and runs the robot with their settings."""
    root = Path(__file__).resolve().parents[2] / "missions"
    files = {
        "exp1_card": "thesis_exp1_card.yaml",
        "exp2_obstacles": "thesis_exp2_obstacles_aside.yaml",
        "exp3_spam_front": "thesis_exp3_spam_in_front.yaml",
        "exp4_box": "thesis_exp4_box.yaml",
        "exp5_tilted": "thesis_exp5_tilted.yaml",
    }
    for name, file in files.items():
        theirs = load_mission(root / file).spec
        ours = load(tmp_path, build_tries([name], trials=1)[0].mission).spec

        def placed(objects):  # a yaw left out with ``at`` is 0
            return [o.model_copy(update={"yaw_deg": o.yaw_deg or 0.0}) for o in objects]

        mine = [o for o in ours.world.objects if not (name == "exp3_spam_front" and
                                                      o.type == "mustard")]  # fmt: skip
        assert placed(mine) == placed(theirs.world.objects), name
        assert ours.world.tables == theirs.world.tables, name
        assert ours.settings == theirs.settings, name
        assert ours.map == theirs.map and ours.tasks == theirs.tasks, name


@pytest.mark.parametrize("base", ["edge_card", "edge_box"])
def test_the_close_look_variant_repeats_its_base_tries_with_the_close_look_only(base):
    """Same layouts, same seeds, try by try; the settings differ in close_look_below_m alone;
    a --variant of the run's own does not copy the built-in variant's tries."""
    tries = build_tries([base], trials=5, random=8, base_seed=3)
    ours, theirs = tries[:13], tries[13:]
    assert len(theirs) == 13 and {t.variant for t in theirs} == {"look"}
    assert not any(t.variant for t in ours) and [t.id for t in tries] == list(range(26))
    for a, b in zip(ours, theirs, strict=True):
        assert a.seed == b.seed and a.mission["world"] == b.mission["world"]
        assert b.key == a.key + "@look" and b.mission["name"] == a.mission["name"] + "-look"
        changed = {
            k
            for k in a.mission["settings"]
            if a.mission["settings"][k] != b.mission["settings"].get(k)
        }
        assert changed | (set(b.mission["settings"]) - set(a.mission["settings"])) == {
            "close_look_below_m"
        }
        assert b.mission["settings"]["close_look_below_m"] > 0.086  # over a card's or a box's size
    mine = Variant("fast", {"planning_time_s": 0.5}, Path("fast.yaml"))
    run = with_variants(tries, [mine])
    assert [t.variant for t in run[26:]] == ["fast"] * 13
    with pytest.raises(BadVariant, match="built-in variant"):
        parse_variant("look=whatever.yaml")


@pytest.mark.parametrize("kind", ["card", "box"])
def test_edge_layouts_put_the_nearest_side_near_an_edge_and_the_centre_on_the_desk(kind):
    """Each object's nearest side lies from 8 mm over an edge to 15 mm inside it."""
    size = {"card": (0.086, 0.054, 0.0008), "box": (0.085, 0.073, 0.028)}[kind]
    hx, hy = DESK["size"][0] / 2, DESK["size"][1] / 2
    for t in build_tries([f"edge_{kind}"], trials=5, random=30):
        (o,) = t.mission["world"]["objects"]
        x, y = footprint(ObjectSpec.model_validate(o), size).T
        gaps = (hx - x.max(), hx + x.min(), hy - y.max(), hy + y.min())  # to each edge
        assert -0.0081 <= min(gaps) <= 0.0151, (t.key, gaps)
        assert abs(o["at"][0]) < hx and abs(o["at"][1]) < hy
