"""The mission file schema (a contract: extend it, keep its keys and meanings).

Lengths in metres, angles in degrees, positions in the map frame unless stated. Every model
forbids unknown keys and NaN or infinite numbers, so a typo or a bad value is reported instead
of silently defaulted.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from top_app.planning import planners
from top_app.plugins import loading as plugins
from top_app.settings import DEFAULTS, Settings

#: the world's extent: every position lies within this many metres of the map's origin
WORLD_EXTENT_M = 100.0
#: the largest size of anything in the world (a table 10 m long is a long table)
MAX_SIZE_M = 10.0
#: seeds are what numpy, pybullet and OMPL all take (OMPL's setSeed overflows past 2**64 - 2)
MAX_SEED = 2**32 - 1

Finite = Annotated[float, Field(allow_inf_nan=False)]
Coordinate = Annotated[float, Field(ge=-WORLD_EXTENT_M, le=WORLD_EXTENT_M, allow_inf_nan=False)]
Size = Annotated[float, Field(gt=0, le=MAX_SIZE_M, allow_inf_nan=False)]
Seconds = Annotated[float, Field(ge=0, le=3600, allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Probability = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
Name = Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_\-]+$")]
XY = tuple[Coordinate, Coordinate]
XYZ = tuple[Coordinate, Coordinate, Coordinate]


class Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


# -- map -----------------------------------------------------------------------------------------
class Waypoint(Spec):
    """A named base pose; ``gaze`` is a point in the robot's base frame to look at there."""

    x: Coordinate
    y: Coordinate
    yaw_deg: Finite = 0.0
    gaze: XYZ | None = None


class MapSpec(Spec):
    waypoints: dict[Name, Waypoint]
    start: Name
    viewpoints: list[Name] = Field(min_length=1)
    drop_point: Name | None = None
    handover_point: Name | None = None

    @model_validator(mode="after")
    def _references(self) -> MapSpec:
        known = set(self.waypoints)
        refs = [("start", self.start)] + [
            (f"viewpoints[{i}]", v) for i, v in enumerate(self.viewpoints)
        ]
        refs += [
            (k, getattr(self, k))
            for k in ("drop_point", "handover_point")
            if getattr(self, k) is not None
        ]
        for key, name in refs:
            if name not in known:
                raise ValueError(
                    f"{key}: unknown waypoint {name!r} (waypoints: {', '.join(sorted(known))})"
                )
        return self


# -- world -------------------------------------------------------------------------------------
class TableSpec(Spec):
    """``size``: [length along its x, width along its y, height of the top]."""

    name: Name
    x: Coordinate
    y: Coordinate
    yaw_deg: Finite = 0.0
    size: tuple[Size, Size, Size]
    tilt_deg: Annotated[float, Field(ge=-30, le=30, allow_inf_nan=False)] = 0.0
    tilt_axis: Literal["x", "y"] = "y"  # tilting about y slopes the top along the table's x
    texture_seed: Annotated[int, Field(ge=0, le=MAX_SEED)] = 0


class StorageBoxSpec(Spec):
    x: Coordinate
    y: Coordinate
    yaw_deg: Finite = 0.0
    size: tuple[Size, Size, Size] = (0.3, 0.25, 0.2)
    marker_id: Annotated[int, Field(ge=0, le=49)] = 7  # ArUco DICT_4X4_50
    marker_size_m: Positive | None = None  # the printed black square; default 0.6 x min(h, w)

    def marker_side(self) -> float:
        """Side of the marker's black square, centred on the outside of the front (-x) wall:
        a fact the robot knows, like the map, to measure the box's pose from its marker."""
        return self.marker_size_m or 0.6 * min(self.size[1], self.size[2])

    @model_validator(mode="after")
    def _marker_fits(self) -> StorageBoxSpec:
        wall = min(self.size[1], self.size[2])
        # the black square fills 3/4 of the printed plate (textures.marker_square_fraction)
        if self.marker_size_m is not None and self.marker_size_m / 0.75 > wall:
            raise ValueError(
                f"marker_size_m {self.marker_size_m} with its white border does "
                f"not fit on the front wall ({self.size[1]} x {self.size[2]} m)"
            )
        return self


class ObjectSpec(Spec):
    """An object lying on a table or on another object (stacking).

    ``at`` is [x, y] in the top frame of what it lies on (origin at the centre of the top
    surface, x along its length); ``region`` is [[x_min, y_min], [x_max, y_max]] in that frame,
    sampled by the mission seed. Exactly one of the two is given.
    """

    type: Name
    name: Name | None = None
    on: Name
    at: XY | None = None
    region: tuple[XY, XY] | None = None
    yaw_deg: Finite | None = None  # None: 0 with ``at``, random with ``region``
    side: Literal["front", "back"] = "front"
    surface: Literal["smooth", "embossed"] | None = None

    @model_validator(mode="after")
    def _placement(self) -> ObjectSpec:
        if (self.at is None) == (self.region is None):
            raise ValueError("give exactly one of 'at' and 'region'")
        if self.region is not None:
            (x0, y0), (x1, y1) = self.region
            if not (x0 <= x1 and y0 <= y1):
                raise ValueError(
                    f"region corners must be [[x_min, y_min], [x_max, y_max]], "
                    f"got {[list(c) for c in self.region]}"
                )
        return self


class FillSpec(Spec):
    """``count`` objects of ``type`` that the mission drops into a bin from above."""

    type: Name
    count: Annotated[int, Field(ge=1, le=100)] = 1
    #: a card's printed face up as it is let go (random: either, by the mission seed)
    side: Literal["front", "back", "random"] = "random"
    surface: Literal["smooth", "embossed"] | None = None


FLOOR = "floor"  # what a bin stands on when it stands on no table


class BinSpec(Spec):
    """An open bin with walls (seed 001's is 585 x 385 x 300 mm inside), standing on the floor
    or on a table, an ArUco marker on the outside of its front (-x) wall; ``fill`` is dropped
    into it with physics before the robot starts, so piles are random (seeded), touching and
    stacked.

    ``at`` is [x, y] of the bin's centre in its support's top frame (the map frame on the
    floor); ``inner_size`` [length along its x, width, depth of the walls above its floor]."""

    name: Name
    on: Name = FLOOR
    at: XY
    yaw_deg: Finite = 0.0
    inner_size: tuple[Size, Size, Size] = (0.585, 0.385, 0.3)
    wall_m: Annotated[float, Field(gt=0, le=0.05, allow_inf_nan=False)] = 0.01
    marker_id: Annotated[int, Field(ge=0, le=49)] = 8  # ArUco DICT_4X4_50
    fill: list[FillSpec] = Field(default_factory=list)

    def outer_size(self) -> tuple[float, float, float]:
        lx, ly, h = self.inner_size
        return lx + 2 * self.wall_m, ly + 2 * self.wall_m, h + self.wall_m

    def marker_side(self) -> float:
        """Side of the marker's black square on the front wall: known to the robot."""
        return 0.6 * min(self.outer_size()[1], self.outer_size()[2])


class FixtureSpec(Spec):
    """Seed 002's fixture: a block with a grid of holes (16, 4 x 4) that each take a bolt
    hanging from its head, standing on a table, with an ArUco marker on a post beside it.

    ``at`` is [x, y] of the block's centre in its table's top frame; the holes are square
    (``hole_m`` a side: an M5 shank in a 7 mm hole, its 8.5 mm head resting on the edges),
    ``pitch_m`` apart, through a block ``depth_m`` high (deeper than the shank is long, so a
    bolt hangs from its head)."""

    name: Name
    on: Name
    at: XY
    yaw_deg: Finite = 0.0
    holes: tuple[Annotated[int, Field(ge=1, le=8)], Annotated[int, Field(ge=1, le=8)]] = (4, 4)
    pitch_m: Annotated[float, Field(ge=0.01, le=0.1, allow_inf_nan=False)] = 0.02
    hole_m: Annotated[float, Field(ge=0.002, le=0.05, allow_inf_nan=False)] = 0.007
    depth_m: Annotated[float, Field(ge=0.005, le=0.1, allow_inf_nan=False)] = 0.03
    marker_id: Annotated[int, Field(ge=0, le=49)] = 5

    def block_size(self) -> tuple[float, float, float]:
        """The block's length (along its x: the rows), width (the columns) and height."""
        rows, cols = self.holes
        return rows * self.pitch_m, cols * self.pitch_m, self.depth_m

    def hole_centres(self) -> list[tuple[float, float]]:
        """Each hole's centre in the block's frame, row by row from the near (-x) side."""
        rows, cols = self.holes
        return [((r - (rows - 1) / 2) * self.pitch_m, (c - (cols - 1) / 2) * self.pitch_m)
                for r in range(rows) for c in range(cols)]  # fmt: skip


class PersonSpec(Spec):
    """A person who takes what is held out to them, after ``take_delay_s``."""

    at: Name | XY
    take_delay_s: Seconds = 1.0
    pull_force_n: Annotated[float, Field(gt=0, le=200, allow_inf_nan=False)] = 6.0


class PersonCrossing(Spec):
    at_s: Seconds
    type: Literal["person_crossing"]
    from_: XY = Field(alias="from")
    to: XY
    speed: Annotated[float, Field(gt=0, le=5, allow_inf_nan=False)] = 0.8  # m/s: a run
    #: whether they stop and wait while the robot is within their personal space ahead;
    #: false: one who does not look (a test of the robot's own monitoring)
    stops_for_robot: bool = True


class WorldSpec(Spec):
    tables: list[TableSpec] = Field(default_factory=list)
    storage_box: StorageBoxSpec | None = None
    objects: list[ObjectSpec] = Field(default_factory=list)
    bins: list[BinSpec] = Field(default_factory=list)
    fixtures: list[FixtureSpec] = Field(default_factory=list)
    person: PersonSpec | None = None
    events: list[PersonCrossing] = Field(default_factory=list)


# -- faults, sim settings, robot settings, tasks ---------------------------------------------------
class FaultSpec(Spec):
    controller_failure_rate: Probability = 0.0  # per executed trajectory (thesis: 3 in 45)
    sensor_dropout_rate: Probability = 0.0  # per camera frame


class SimSpec(Spec):
    """Simulator settings; the defaults are the realistic ones."""

    physics_hz: Annotated[int, Field(ge=60, le=2000)] = 240
    head_camera: tuple[
        Annotated[int, Field(ge=32, le=1920)], Annotated[int, Field(ge=24, le=1080)]
    ] = (640, 480)
    depth_realism: bool = True
    suction_max_force_n: Positive = 3.0


#: the planners there are (``top_app.planning.planners``), the default first
PLANNER_NAMES = planners.CHOICES


def _planner(name: str) -> str:
    if name in PLANNER_NAMES:
        return name
    if not plugins.is_plugin(name):
        raise ValueError(f"unknown planner {name!r}: one of {', '.join(PLANNER_NAMES)}, or "
                         "your own as module:Class")  # fmt: skip
    return plugins.check("planner", name)


#: a built-in planner's name, or a planner plug-in (``module:Class``)
PlannerName = Annotated[str, AfterValidator(_planner)]


def _plugin(kind: str) -> Any:
    """A plug-in setting of ``kind``: ``builtin`` or ``module:Class``, loaded and checked."""
    return Annotated[str, AfterValidator(lambda ref: plugins.check(kind, ref))]


DetectorRef, GraspChooserRef = _plugin("detector"), _plugin("grasp_chooser")


class SettingsSpec(Spec):
    """What a mission may set of :class:`top_app.settings.Settings`, with its defaults."""

    planner: PlannerName = DEFAULTS.planner
    planning_time_s: Positive = DEFAULTS.planning_time_s
    planning_attempts: Annotated[int, Field(ge=1, le=50)] = DEFAULTS.planning_attempts
    detection_threshold: Probability = DEFAULTS.detection_threshold
    #: for objects the pick's close look verifies before the descent (coins)
    verified_detection_threshold: Probability = DEFAULTS.verified_detection_threshold
    approach_offset_m: Annotated[float, Field(ge=0.0, le=0.5, allow_inf_nan=False)] = (
        DEFAULTS.approach_offset_m
    )
    #: objects smaller than this get the hand camera's close look before the descent (0: never)
    close_look_below_m: Annotated[float, Field(ge=0.0, le=0.5, allow_inf_nan=False)] = (
        DEFAULTS.close_look_below_m
    )
    #: the order a bin task tries the pile's objects in
    bin_order: Literal["highest_first", "random"] = "highest_first"
    #: a bin pick may tilt the cup where no straight approach plans
    bin_tilts: bool = True
    #: how a two-stage task takes its parts (from_pile: the single-stage baseline)
    two_stage_pick: Literal["two_stage", "from_pile"] = "two_stage"
    #: a fixture's pick looks closer at its bolt first
    bolt_close_look: bool = False
    #: the head camera's detector, ``builtin`` or the user's ``module:Class``
    detector: DetectorRef = DEFAULTS.detector  # type: ignore[valid-type]
    #: the pick's grasp candidates, ``builtin`` or the user's ``module:Class``
    grasp_chooser: GraspChooserRef = DEFAULTS.grasp_chooser  # type: ignore[valid-type]

    def settings(self, seed: int) -> Settings:
        """The robot's settings: these, the rest at their defaults."""
        return Settings(**self.model_dump(), seed=seed)


class GridSpec(Spec):
    """Cells for placed objects, in the map frame (what the robot's map is in): ``origin`` the
    first cell's centre, columns along ``yaw_deg``, rows to their left, ``spacing_m`` apart."""

    origin: XY
    yaw_deg: Finite = 0.0
    columns: Annotated[int, Field(ge=1, le=20)] = 3
    rows: Annotated[int, Field(ge=1, le=20)] = 2
    spacing_m: Annotated[float, Field(ge=0.03, le=1.0, allow_inf_nan=False)] = 0.1

    @property
    def capacity(self) -> int:
        return self.columns * self.rows


class PlaceAtSpec(Spec):
    """Where a bin task puts what it picks: the grid's cells on ``table``, the robot standing
    at the waypoint ``stand_at``; ``orientation: required`` lays each object's long side
    along the grid's columns, ``free`` as it comes."""

    table: Name
    stand_at: Name
    pattern: Literal["grid"] = "grid"
    grid: GridSpec
    orientation: Literal["required", "free"] = "free"


class TwoStageSpec(Spec):
    """How a two-stage task (seeds 000 and 002) goes through its work table: the blind grab's
    magnet force, the release point on ``table`` (map x, y), its height and sweep, and the
    returnable box (a bin of the world, ``into``) the exact count goes into, all from the
    waypoint ``stand_at`` (the bin's own stand may differ: the task's ``stand_at``)."""

    table: Name
    stand_at: Name
    release_at: XY
    release_height_m: Annotated[float, Field(ge=0.02, le=0.3, allow_inf_nan=False)] = 0.1
    sweep_m: Annotated[float, Field(ge=0.0, le=0.3, allow_inf_nan=False)] = 0.15
    grab_force_n: Annotated[float, Field(gt=0.0, le=50.0, allow_inf_nan=False)] = 50.0
    into: Name | None = None  # seed 000: a returnable box (a bin of the world) ...
    fixture: Name | None = None  # ... or seed 002: a fixture of the world, a bolt a hole

    @model_validator(mode="after")
    def _one_target(self) -> TwoStageSpec:
        if (self.into is None) == (self.fixture is None):
            raise ValueError("a two-stage task fills either a box (into) or a fixture (fixture)")
        return self


class TaskSpec(Spec):
    """``{pick: OBJECT, then: ...}``, ``{find: OBJECT}`` or a bin task, ``{pick_from: BIN,
    stand_at: WAYPOINT, count: all | N, place_at: {...}}`` (seeds 001 and 003: the pile's
    objects one by one, highest first, into the grid)."""

    pick: Name | None = None
    find: Name | None = None
    pick_from: Name | None = None
    stand_at: Name | None = None  # a bin task's waypoint, from which the robot sees into the bin
    count: Annotated[int, Field(ge=1, le=400)] | Literal["all"] | None = None
    place_at: PlaceAtSpec | None = None
    #: instead of ``place_at``: the two-stage picking of steel parts (``tool: magnet``), an
    #: exact ``count`` of them into a returnable box through a work table
    two_stage: TwoStageSpec | None = None
    then: Literal["lay_down", "handover", "hold"] = "hold"

    @model_validator(mode="after")
    def _one_verb(self) -> TaskSpec:
        verbs = [v for v in (self.pick, self.find, self.pick_from) if v is not None]
        if len(verbs) != 1:
            raise ValueError(
                "a task is either {pick: OBJECT, then: ...}, {find: OBJECT} or "
                "{pick_from: BIN, stand_at: WAYPOINT, count: ..., place_at: {...}}"
            )
        if self.pick is None and "then" in self.model_fields_set:
            raise ValueError("'then' applies only to pick tasks")
        bin_keys = ("stand_at", "count", "place_at", "two_stage")
        if self.pick_from is None:
            given = [k for k in bin_keys if k in self.model_fields_set]
            if given:
                raise ValueError(f"{', '.join(given)} apply only to bin tasks (pick_from)")
        elif self.two_stage is not None:
            if self.place_at is not None:
                raise ValueError("a two-stage task fills its box: place_at does not apply")
            if self.stand_at is None or not isinstance(self.count, int):
                raise ValueError("a two-stage task needs stand_at and a count (a number)")
        else:
            missing = [k for k in ("stand_at", "place_at") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"a bin task (pick_from) needs {' and '.join(missing)}")
        return self

    @property
    def wanted(self) -> int | None:
        """A bin task's count (None: all there are, as far as the grid has room)."""
        return None if self.count in (None, "all") else int(self.count)


class MissionSpec(Spec):
    name: Name
    seed: Annotated[int, Field(ge=0, le=MAX_SEED)] = 0
    map: MapSpec
    world: WorldSpec
    faults: FaultSpec = Field(default_factory=FaultSpec)
    sim: SimSpec = Field(default_factory=SimSpec)
    settings: SettingsSpec = Field(default_factory=SettingsSpec)
    #: the vacuum tool on the hand (``top_app/robot/tools.py``'s ``TOOLS``, which a test keeps
    #: these names): the HSR's 18 mm cup, seed 001's small nozzle for pushpins, or seed 002's
    #: electromagnet for steel parts
    tool: Literal["suction", "nozzle", "magnet"] = "suction"
    #: none is a valid mission: a world for ``top menu`` and ``top scene``; ``top run`` has
    #: nothing to do in it and says so (outcome succeeded, no tasks)
    tasks: list[TaskSpec] = Field(default_factory=list)
