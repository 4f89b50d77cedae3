"""The experiments and their tries: each try is a complete mission, with its own seed.

Experiments 1 to 5 are the thesis's (chapter 5); the others extend them to what the thesis
only mentions (coins, a card on a box, a crowded desk) or did not try (a person crossing,
injected controller failures at the thesis's rate, lay-down and handover completion). Every
try gets a seed derived from the base seed and the try's own name, so a try is the same
mission whichever others run beside it, in whatever order or process.
"""

from __future__ import annotations

import copy
import dataclasses
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from top_app.experiments import bin_piles, two_stage_piles, wild
from top_app.experiments import layouts as L
from top_app.experiments.layouts import Layout
from top_app.experiments.tally import categories_for
from top_app.robot.types import AfterPick

ROOT = Path(__file__).resolve().parents[2]
MAP_FILE = ROOT / "maps" / "lab.yaml"
#: the robot's settings in every try are those of the thesis missions (one source of truth)
SETTINGS_FILE = ROOT / "missions" / "thesis_exp1_card.yaml"
THESIS_FAULT_RATE = 0.067  # 3 controller failures in the thesis's 45 tries
SERIES = ("fixed", "random")

Fixed = Callable[[int], list[Layout]]
Random = Callable[[np.random.Generator], Layout]


@dataclass(frozen=True)
class Experiment:
    name: str
    title: str
    fixed: Fixed  # trials -> the fixed layouts, one per try
    random: Random  # a randomised layout from a generator
    then: str = "hold"
    thesis: bool = False  # one of the thesis's experiments 1 to 5
    note: str = ""  # what the report says about the set-up
    settings: dict[str, Any] = dataclasses.field(default_factory=dict)  # over the missions'
    #: the experiment whose layouts and seeds this one repeats with other settings: the
    #: pair differs in nothing else, try by try
    twin: str = ""
    #: built-in variants (name -> settings over the try's): each of its tries runs again
    #: under each, as ``--variant`` runs them, and report.md compares them pair by pair
    variants: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)
    #: its randomised layouts are drawn where the try runs (a feasibility check per draw
    #: takes seconds: the pool's workers share that work)
    lazy: bool = False
    #: in the default set (``top experiments`` without ``--only``); the bin experiments run
    #: only when named, so the thesis's default set stays as it is
    default: bool = True

    @property
    def categories(self) -> tuple[str, ...]:
        """The categories its tries are rated in."""
        return categories_for(self.then != AfterPick.HOLD)

    @property
    def seed_name(self) -> str:
        return self.twin or self.name


NOTES = {
    "exp1_card": "The five pattern positions of Figure 5.2b, the card turned over between tries.",
    "exp3_spam_front": "The spam can 18 cm in front of the card and the mustard aside, as in "
    "Table 5.3 (missions/thesis_exp3_spam_in_front.yaml has no mustard).",
    "exp5_tilted": "TOP approaches with approach_offset_m 0.10 in every try; the thesis's first "
    "series (Table 5.5) and its repeat with a larger offset (Table 5.6, used in Figure 5.5) "
    "are both shown.",
    "coin": "The default embossed coin: its relief does not seal, so no_seal is the expected "
    "end (the thesis never picked a coin either).",
    "coin_smooth": "A smooth-faced coin (a token that can seal), picked and laid into the "
    "storage box; Placed is the issue's 'picked and placed'.",
    "person_crossing": "A person (a 0.36 m wide cylinder) walks at 1.4 m/s across the front "
    "of the desk, 0.42 m from the robot, in front of its centre line 1.5 s into the run, "
    "while the arm moves to the pre-grasp; they stop while the robot is within 0.3 m "
    "ahead of them and walk on once it is clear.",
    "edge_card": "The card's nearest side 8 mm over to 15 mm inside an edge, where the head "
    "camera's depth of it breaks up; the robot's default settings (no close look for cards). "
    "Its variant look runs the same tries with the hand camera's close look before the "
    "descent (close_look_below_m 0.12): see Variants.",
    "edge_box": "The box's nearest side 8 mm over to 15 mm inside an edge; the default "
    "settings (no close look for boxes), and the variant look as edge_card's.",
    "wild": "Random rooms from top_app/experiments/wild.py (tables of every size, height, "
    "yaw and tilt, one to three viewpoints, clutter, several objects of a class, the box at "
    "any yaw, people, faults, one to three tasks), each checked for feasibility first "
    "(top_app/experiments/feasibility.py); randomised tries only (--random N).",
    "bin_a": "Random piles from top_app/experiments/bin_piles.py (a bench 0.40 to 0.55 m "
    "high, a bin with 8 to 12 cm walls at its front edge turned up to 8 degrees) of 3 to 6 "
    "sauce packets of three kinds, emptied into a 3 x 3 grid beside it, any yaw; randomised "
    "tries only (--random N), and only when named with --only. So are all the bin "
    "experiments below.",
    "bin_b": "Piles as bin_a's of 4 to 9 pushpins (10 mm heads), into a 3 x 3 grid, any yaw, "
    "picked with seed 001's small nozzle (tool: nozzle).",
    "bin_c": "Piles as bin_a's of 2 to 5 cracker boxes of three kinds, into a 2 x 3 grid, "
    "long sides along the columns.",
    "bin_d": "Piles as bin_a's of 2 to 6 flat metal workpieces (a plate with a boss on its "
    "front), into a 2 x 3 grid, long sides along the columns, front up.",
    "bin_box": "Piles as bin_a's of 2 to 5 gelatin boxes, into a 2 x 3 grid, long sides "
    "along the columns (the experiment called bin_c before seed 001's cracker boxes existed; "
    "its piles are drawn under its own name, so they are not bin_c's old ones).",
    "two_stage_nuts": "Seed 000's picking task: exactly four M16 nuts into a returnable box, "
    "from random piles of 45 to 70 in a bin (top_app/experiments/two_stage_piles.py: a bench "
    "0.45 to 0.55 m high, the bin and the box about missions/two_stage_nuts.yaml's places), "
    "grabbed blind with the magnet at 25 N and released from 10 cm; randomised tries only "
    "(--random N), and only when named with --only. So are the two-stage experiments below.",
    "two_stage_bolts": "As two_stage_nuts with 60 to 100 M5 x 20 bolts (seed 002's, and "
    "seed 000's bolt), grabbed at 1.5 N (3 to 5 a grab, as seed 002's 2 to 5).",
    "two_stage_fixture": "two_stage_bolts's piles with seed 002's fixture (a grid of 3x3 to "
    "4x4 holes, turned up to 20 degrees, its marker on a post) where the box stood, every hole "
    "to fill: each bolt found lying alone on the work table, picked by its head at a force for "
    "one, let into the next open hole by touch, each hole checked by the hand camera.",
    "two_stage_nuts_single": "The single-stage baseline on two_stage_nuts's piles and seeds "
    "(settings two_stage_pick: from_pile): a nut at a time from the pile's depth, where the "
    "bin look's pick points say (states/two_stage_baseline.py), no work table.",
    "two_stage_nuts_high": "two_stage_nuts's piles and seeds released from 20 cm: how the "
    "release height changes how crowded the parts land, and the count.",
    "controller_faults": "Controller failures are drawn per executed trajectory at 0.067 (3 in "
    "the thesis's 45 tries); a try executes several trajectories, so more tries meet one "
    "than the thesis's 3 in 45.",
}


@dataclass(frozen=True)
class Try:
    id: int  # position in the run's order; results are reported in this order
    experiment: str
    series: str  # "fixed" (the thesis's layouts) or "random"
    index: int  # within the experiment's series, from 0
    label: str
    seed: int
    mission: dict[str, Any] | None  # None: drawn by :func:`realise` where the try runs
    #: how the layout was drawn, beside the mission (``TRY_NOTES``: the wild layouts'
    #: feasibility check, the thesis's pattern position)
    notes: dict[str, Any] = dataclasses.field(default_factory=dict)
    #: the variant it runs under (:mod:`top_app.experiments.variants`; "": the run's own) and
    #: the settings that variant overrides
    variant: str = ""
    overrides: dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def key(self) -> str:
        key = f"{self.experiment}/{self.series}/{self.index + 1}"
        return f"{key}@{self.variant}" if self.variant else key


#: the keys of a layout's ``extra`` that go with its try into the results
TRY_NOTES = ("feasibility", "position")


def _same(label: str, objects: Callable[[], list[dict]], target: str = "card", **kw) -> Fixed:
    """One layout repeated (the thesis's experiments 2 to 5)."""
    return lambda n: [Layout(label, L.world(objects(), **kw), target) for _ in range(n)]


def _rand(objects: Callable[[np.random.Generator], list[dict]], target="card", **kw) -> Random:
    return lambda rng: Layout("random", L.world(objects(rng), **kw), target)


def _exp1(n: int) -> list[Layout]:
    return [Layout(label, L.world([c]), extra={"position": k}) for label, k, c in L.positions(n)]


def _faults(n: int) -> list[Layout]:
    faults = {"faults": {"controller_failure_rate": THESIS_FAULT_RATE}}
    return [
        Layout(label, L.world([c]), extra={**faults, "position": k})
        for label, k, c in L.positions(n, False)
    ]


def _faults_random(rng: np.random.Generator) -> Layout:
    faults = {"faults": {"controller_failure_rate": THESIS_FAULT_RATE}}
    return Layout("random", L.world(L.random_card(rng)), extra=faults)


def _coins(surface: str, **world: Any) -> Fixed:
    """A coin of ``surface`` at the pattern positions, one position per try in turn."""

    def layouts(n: int) -> list[Layout]:
        return [
            Layout(
                f"pos {i % 5 + 1}",
                L.world([L.obj("coin", *L.THESIS_POSITIONS[i % 5], surface=surface)], **world),
                "coin",
            )
            for i in range(n)
        ]

    return layouts


def _random_coin(surface: str) -> Callable[[np.random.Generator], list[dict]]:
    return lambda rng: [L.Desk(rng).draw("coin", L.CARD_X, L.CARD_Y, surface=surface)]


def _edges(type_: str) -> Fixed:
    return lambda n: [Layout(label, L.world([o]), type_) for label, o in L.edge_objects(type_)(n)]


def _card_on_box(n: int) -> list[Layout]:
    return [Layout("on the box", L.world(L.card_on_box(L.alternate(k)))) for k in range(n)]


def _crossing_card(rng: np.random.Generator) -> list[dict]:
    return L.random_card(rng, x=(L.CROSSING_CLEAR_X, 0.14))


BOX_WORLD = {"storage_box": L.STORAGE_BOX}
PERSON_WORLD = {"person": {"at": "handover"}}
CROSSING_WORLD = {"events": [L.CROSSING]}
LAY_DOWN_CARD = [L.card((-0.05, 0.05), 90, "front")]
#: the close look for cards and boxes too (the default looks only at objects under 4 cm)
LOOK_AT_ALL = {"close_look_below_m": 0.12}

EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        Experiment("exp1_card", "1. card only, five pattern positions (Table 5.1)", _exp1,
                   _rand(L.random_card), thesis=True),
        Experiment("exp2_obstacles", "2. card with spam and mustard aside (Table 5.2)",
                   _same("layout 2", L.exp2_objects), _rand(L.random_beside("card")), thesis=True),
        Experiment("exp3_spam_front", "3. spam in front of the card, mustard aside (Table 5.3)",
                   _same("layout 3", L.exp3_objects), _rand(L.random_spam_front), thesis=True),
        Experiment("exp4_box", "4. gelatin box with spam and mustard aside (Table 5.4)",
                   _same("layout 4", L.exp4_objects, "box"),
                   _rand(L.random_beside("box"), "box"), thesis=True),
        Experiment("exp5_tilted", "5. card on the desk tilted by 10 degrees (Tables 5.5, 5.6)",
                   _same("tilted", lambda: [L.card((-0.05, 0.05), 90)], tilt_deg=10.0),
                   _rand(L.random_card, tilt_deg=10.0), thesis=True),
        Experiment("coin", "embossed coin at the pattern positions", _coins("embossed"),
                   _rand(_random_coin("embossed"), "coin")),
        Experiment("coin_smooth", "smooth-faced coin picked and laid into the storage box",
                   _coins("smooth", **BOX_WORLD),
                   _rand(_random_coin("smooth"), "coin", **BOX_WORLD), then="lay_down"),
        Experiment("edge_card", "card near the desk's edges", _edges("card"),
                   _rand(L.random_at_edge("card")), variants={"look": LOOK_AT_ALL}),
        Experiment("edge_box", "gelatin box near the desk's edges", _edges("box"),
                   _rand(L.random_at_edge("box"), "box"), variants={"look": LOOK_AT_ALL}),
        Experiment("card_on_box", "card lying on the gelatin box", _card_on_box,
                   _rand(L.random_card_on_box)),
        Experiment("crowded", "crowded desk: card, two boxes, coin, spam, mustard",
                   _same("crowded", L.crowded_objects), _rand(L.random_crowded)),
        Experiment("person_crossing", "a person crosses in front of the desk during the pick",
                   _same("crossing", lambda: [L.card((0.04, 0.05), 90)], **CROSSING_WORLD),
                   _rand(_crossing_card, **CROSSING_WORLD)),
        Experiment("controller_faults", "card only, controller failures at 0.067 per motion",
                   _faults, _faults_random),
        Experiment("lay_down", "card picked and laid into the storage box",
                   _same("to the box", lambda: list(LAY_DOWN_CARD), **BOX_WORLD),
                   _rand(L.random_card, **BOX_WORLD), then="lay_down"),
        Experiment("handover", "card picked and handed to a person",
                   _same("to the person", lambda: list(LAY_DOWN_CARD), **PERSON_WORLD),
                   _rand(L.random_card, **PERSON_WORLD), then="handover"),
        Experiment("wild", "layouts nobody tuned for: any table, room and task list",
                   lambda n: [], wild.random_wild, then="mixed", lazy=True),
        Experiment("bin_a", "bin picking, seed 001's A: sauce packets into a grid, any yaw",
                   lambda n: [], bin_piles.random_bin_a, then="place", default=False),
        Experiment("bin_b", "bin picking, seed 001's B: pushpins into a grid, any yaw",
                   lambda n: [], bin_piles.random_bin_b, then="place", default=False),
        Experiment("bin_c", "bin picking, seed 001's C: cracker boxes into a grid, "
                   "orientation required",
                   lambda n: [], bin_piles.random_bin_c, then="place", default=False),
        Experiment("bin_c_random", "bin_c's piles picked in a random order, not highest first",
                   lambda n: [], bin_piles.random_bin_c, then="place", default=False,
                   settings={"bin_order": "random"}, twin="bin_c"),
        Experiment("bin_c_straight", "bin_c's piles with straight approaches only, no tilts",
                   lambda n: [], bin_piles.random_bin_c, then="place", default=False,
                   settings={"bin_tilts": False}, twin="bin_c"),
        Experiment("bin_d", "bin picking, seed 001's D: metal workpieces into a grid, "
                   "orientation and face required",
                   lambda n: [], bin_piles.random_bin_d, then="place", default=False),
        Experiment("bin_box", "bin picking: TOP's gelatin boxes into a grid, orientation "
                   "required (the objects the bin work was first measured on)",
                   lambda n: [], bin_piles.random_bin_boxes, then="place", default=False),
        Experiment("two_stage_nuts", "two-stage picking, seed 000: exactly four nuts from a "
                   "pile into the returnable box", lambda n: [], two_stage_piles.random_nuts,
                   then="two_stage", default=False),
        Experiment("two_stage_bolts", "two-stage picking, seeds 000 and 002: exactly four M5 "
                   "bolts into the returnable box", lambda n: [], two_stage_piles.random_bolts,
                   then="two_stage", default=False),
        Experiment("two_stage_fixture", "two-stage picking, seed 002: every hole of a "
                   "fixture filled with M5 bolts", lambda n: [], two_stage_piles.random_fixture,
                   then="two_stage", default=False),
        Experiment("two_stage_nuts_high", "two_stage_nuts's piles released from 20 cm, not "
                   "10 cm", lambda n: [], two_stage_piles.random_nuts_high, then="two_stage",
                   default=False, twin="two_stage_nuts"),
        Experiment("two_stage_nuts_single", "two_stage_nuts's piles picked from the pile's "
                   "depth, one at a time (the single-stage baseline)", lambda n: [],
                   two_stage_piles.random_nuts, then="two_stage", default=False,
                   settings={"two_stage_pick": "from_pile"}, twin="two_stage_nuts"),
    )
}  # fmt: skip


EXPERIMENTS = {n: dataclasses.replace(e, note=NOTES.get(n, e.note)) for n, e in EXPERIMENTS.items()}


def try_seed(base_seed: int, experiment: str, series: str, index: int) -> int:
    """A seed from the try's name: stable across runs, --only and any number of workers."""
    key = f"{experiment}/{series}/{index}".encode()
    return (base_seed * 1_000_003 + zlib.crc32(key)) % 2**31


@cache
def settings() -> dict[str, Any]:
    """The robot's settings (planner, budgets, detection threshold, approach offset) from
    missions/thesis_exp1_card.yaml, so the experiments run what the thesis missions run."""
    from top_app.missions.loader import load_yaml

    return dict(load_yaml(SETTINGS_FILE).get("settings") or {})


@cache
def lab_map() -> dict[str, Any]:
    """maps/lab.yaml, inlined into every try so that results.json holds whole missions."""
    from top_app.missions.loader import load_yaml

    return load_yaml(MAP_FILE)


def mission(exp: Experiment, layout: Layout, series: str, index: int, seed: int) -> dict:
    """The try as a mission file's content; a deep copy, so no two tries share a part (YAML
    would write shared parts as anchors, and a change to one would change the other)."""
    faults = {"controller_failure_rate": 0.0, **layout.extra.get("faults", {})}
    tasks = layout.extra.get("tasks") or [{"pick": layout.target, "then": exp.then}]
    # the hand's tool only where a layout names one: every other try's mission as it was
    tool = {"tool": layout.extra["tool"]} if "tool" in layout.extra else {}
    return copy.deepcopy(
        {
            "name": f"{exp.name}-{series}-{index + 1:03d}",
            "seed": seed,
            "map": layout.extra.get("map") or lab_map(),
            "world": layout.world,
            "faults": faults,
            "settings": {**settings(), **exp.settings},
            **tool,
            "tasks": tasks,
        }
    )


def with_overrides(spec: dict, t: Try) -> dict:
    """The mission of ``t``'s variant: its name marked, its settings overridden."""
    if not t.variant:
        return spec
    settings = {**spec.get("settings", {}), **t.overrides}
    return {**spec, "name": f"{spec['name']}-{t.variant}", "settings": settings}


def describe(layout: Layout) -> str:
    """A randomised layout in a few words: where the target lies."""
    for o in layout.world["objects"]:
        if o.get("name", o["type"]) == layout.target:
            (x, y), yaw = o["at"], o.get("yaw_deg", 0.0)
            side = f", {o['side']}" if "side" in o and o["type"] == "card" else ""
            where = "" if o["on"] == "desk" else f" on the {o['on']}"
            return f"({x:+.2f}, {y:+.2f}) {yaw:.0f} deg{side}{where}"
    return "random"


def build_tries(
    names: Sequence[str] | None = None, trials: int = 5, random: int = 0, base_seed: int = 0
) -> list[Try]:
    """The tries of the named experiments (all by default), in catalog order: the fixed
    layouts (``trials`` each; per position in experiment 1), then ``random`` randomised ones."""
    unknown = [n for n in names or () if n not in EXPERIMENTS]
    if unknown:
        raise KeyError(f"unknown experiment(s) {', '.join(unknown)}; known: {known()}")
    wanted = [e for n, e in EXPERIMENTS.items() if (n in names if names else e.default)]
    tries: list[Try] = []
    for exp in wanted:
        for series, count in (("fixed", trials), ("random", random)):
            if count <= 0:
                continue
            layouts = exp.fixed(count) if series == "fixed" else [None] * count
            for index, layout in enumerate(layouts):
                seed = try_seed(base_seed, exp.seed_name, series, index)
                t = Try(len(tries), exp.name, series, index, "random", seed, None)
                if layout is not None:
                    t = _with_layout(t, exp, layout)
                tries.append(t if exp.lazy and layout is None else realise(t))
    return with_builtin_variants(tries)


#: the built-in variants' names (a ``--variant`` may not take one)
BUILTIN_VARIANTS = frozenset(v for e in EXPERIMENTS.values() for v in e.variants)


def builtin_variants(tries: Sequence[Try]) -> dict[str, str]:
    """The built-in variants among ``tries``, each said in words (for report.md)."""
    used: dict[str, dict[str, None]] = {}
    for t in tries:
        if t.variant in BUILTIN_VARIANTS:
            used.setdefault(t.variant, {})[t.experiment] = None
    return {
        name: f"built in: {EXPERIMENTS[next(iter(exps))].variants[name]} over the tries of "
        + ", ".join(exps)
        for name, exps in used.items()
    }


def with_builtin_variants(tries: Sequence[Try]) -> list[Try]:
    """The tries, then a copy of each under each of its experiment's built-in variants (the
    same layout and seed, the variant's settings over its own; ids after the rest)."""
    out = list(tries)
    names = dict.fromkeys(v for t in tries for v in EXPERIMENTS[t.experiment].variants)
    for name in names:
        for t in tries:
            settings = EXPERIMENTS[t.experiment].variants.get(name)
            if settings is None:
                continue
            out.append(variant_copy(t, len(out), name, settings))
    return out


def variant_copy(t: Try, id: int, variant: str, settings: dict[str, Any]) -> Try:
    """``t`` again as try ``id`` of ``variant``: the same layout and seed, ``settings`` over
    its own (a mission drawn already gets them here, a lazy one where it is drawn)."""
    copy = dataclasses.replace(t, id=id, variant=variant, overrides=dict(settings))
    if copy.mission is not None:
        copy = dataclasses.replace(copy, mission=with_overrides(copy.mission, copy))
    return copy


def realise(t: Try) -> Try:
    """The try with its mission: a randomised layout drawn from the try's seed (kept apart
    from the simulation's), the same wherever and whenever it is drawn."""
    if t.mission is not None:
        return t
    exp = EXPERIMENTS[t.experiment]
    drawn = exp.random(np.random.default_rng([t.seed, 0x1A7]))
    label = drawn.label if drawn.label != "random" else describe(drawn)
    return _with_layout(t, exp, Layout(label, drawn.world, drawn.target, drawn.extra))


def _with_layout(t: Try, exp: Experiment, layout: Layout) -> Try:
    spec = with_overrides(mission(exp, layout, t.series, t.index, t.seed), t)
    notes = {k: v for k, v in layout.extra.items() if k in TRY_NOTES}
    return dataclasses.replace(t, label=layout.label, mission=spec, notes=notes)


def known() -> str:
    return ", ".join(EXPERIMENTS)
