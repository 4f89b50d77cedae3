"""Plain data describing one sampled scene, before and independent of any pybullet client.

Why separate: the sampler decides everything from a seeded generator and the renderer only
builds what it is told, so an image is reproducible from its seed alone, whichever worker (and
whichever client history) renders it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from top_app.robot.object_classes import DETECTOR_CLASSES, WORK_TABLE_CLASSES

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
RGBA = tuple[float, float, float, float]

#: the detector classes, in category-id order: TOP's three, then seed 001's bin objects
TARGET_KINDS = DETECTOR_CLASSES
CATALOG_KINDS = (*TARGET_KINDS, "spam", "mustard")
#: the work table's classes (seed 002's CNN: the whole bolt, and its head), in id order
WORK_TABLE_KINDS = WORK_TABLE_CLASSES


@dataclass(frozen=True)
class Placed:
    """One body of the scene: a catalog object (``kind`` in CATALOG_KINDS) or a primitive.

    ``size`` is the full extent along the body axes; for primitives ``shape`` is ``box``,
    ``cylinder`` (diameter, diameter, length) or ``sphere`` (diameter, ...). ``role`` is
    ``target`` (labelled), ``distractor``, ``occluder`` (placed to hide part of a target) or
    ``decoy`` (a card-like flat rectangle or a coin-like disc that must stay unlabelled).
    ``on`` is ``table`` or the index of the placed body it lies on.
    """

    kind: str
    role: str
    position: Vec3
    quaternion: Quat
    size: Vec3
    shape: str = "box"
    side: str | None = None
    surface: str | None = None
    rgba: RGBA = (1.0, 1.0, 1.0, 1.0)
    on: str | int = "table"
    local_xy: tuple[float, float] = (0.0, 0.0)  # position in the table-top frame
    yaw: float = 0.0  # radians, about the support's normal

    @property
    def is_target(self) -> bool:
        return self.role == "target"


@dataclass(frozen=True)
class Table:
    """A table at the world origin: top centre at ``height`` before the tilt about it."""

    length: float
    width: float
    height: float
    yaw: float
    tilt_axis: str
    tilt_deg: float
    texture_seed: int | None
    rgba: RGBA
    leg_rgba: RGBA


@dataclass(frozen=True)
class Room:
    """Floor and four walls; a texture seed reuses a table texture for the floor."""

    floor_rgba: RGBA
    floor_texture_seed: int | None
    wall_distances: tuple[float, float, float, float]  # +x, -x, +y, -y from the table centre
    wall_rgbas: tuple[RGBA, RGBA, RGBA, RGBA]


@dataclass(frozen=True)
class Lighting:
    """TinyRenderer light parameters of ``p.getCameraImage``."""

    direction: Vec3
    color: Vec3
    distance: float
    ambient: float
    diffuse: float
    specular: float
    shadow: bool


@dataclass(frozen=True)
class Camera:
    """The head camera's optical frame in the world (x right, y down, z forward)."""

    position: Vec3
    quaternion: Quat
    look_at: Vec3
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int


@dataclass
class SceneSpec:
    """Everything needed to render one image; ``plan`` names the hard cases aimed for."""

    table: Table
    room: Room
    lighting: Lighting
    camera: Camera
    bodies: list[Placed] = field(default_factory=list)
    plan: list[str] = field(default_factory=list)
