"""What one object type is: its size, mass, collision primitives and surface properties.

Why a module of its own: the catalog (``object_catalog.py``) is data, many entries long; the
type's geometry (bounds, centre of mass, inertia of a compound) and the helpers the entries are
written with live here, and ``steel_parts.py`` adds its entries with the same helpers.

Body frames: origin at the geometric centre (also the centre of mass), ``size_m`` is the full
extent along the body x, y, z axes, +z is the face that is up when loaded with identity rotation.
Compound types (``parts``: the workpiece, the pushpin, the bolt) keep their own frame, named in
their notes; ``size_m`` is then the bounding extent and ``bounds_centre_m`` the bounding box's
centre. A ``hex`` part is a regular hexagonal prism (a nut) with its corners on the x axis:
``size_m`` is (across corners, across flats, height).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from scipy.spatial.transform import Rotation

MODELS_DIR = Path(__file__).resolve().parents[2] / "models" / "objects"
Shape = Literal["box", "cylinder", "hex"]
SuctionSurface = Literal["flat", "embossed", "curved"]
Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Part:
    """One primitive of a compound type: full ``size_m`` (a cylinder's is d, d, length, its
    axis along z) with its centre at ``offset_m`` in the body frame. ``bore_m``: the diameter
    of a hole along z (a nut's thread), drawn in the mesh; the collision shape is the solid
    hull (a part lying on a hole rests on its rim either way)."""

    shape: Shape
    size_m: Vec3
    offset_m: Vec3 = (0.0, 0.0, 0.0)
    bore_m: float = 0.0

    @property
    def volume(self) -> float:
        x, y, z = self.size_m
        if self.shape == "cylinder":
            return math.pi * x * x * z / 4
        if self.shape == "hex":
            return 3 * math.sqrt(3) / 8 * x * x * z  # side x / 2: 3 sqrt(3) / 2 side^2 z
        return x * y * z


def _primitive_inertia(shape: Shape, size: Vec3, m: float) -> Vec3:
    """Principal moments of a solid box, z-axis cylinder or hexagonal prism about its centre
    (a regular hexagon of side a: its polar moment is 5/12 m a^2, half of it about an axis in
    its plane)."""
    x, y, z = size
    if shape == "hex":
        polar = 5 / 12 * m * (x / 2) ** 2
        side = polar / 2 + m * z * z / 12
        return (side, side, polar)
    if shape == "cylinder":
        r = x / 2
        side = m * (3 * r * r + z * z) / 12
        return (side, side, m * r * r / 2)
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def _vec(a: Iterable[float]) -> Vec3:
    x, y, z = (float(v) for v in a)
    return (x, y, z)


def _bounds(parts: Sequence[Part]) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest corner of the parts' bounding box in the body frame."""
    lo = np.min([np.subtract(q.offset_m, np.divide(q.size_m, 2)) for q in parts], axis=0)
    hi = np.max([np.add(q.offset_m, np.divide(q.size_m, 2)) for q in parts], axis=0)
    return lo, hi


@dataclass(frozen=True)
class ObjectType:
    """One kind of object; ``textures`` maps a visual variant (side or surface) to a texture key.

    ``surface`` is the chosen visual surface variant where the type has several (the coin:
    ``"embossed"`` or ``"smooth"``); ``suction_surface`` follows it, so suction physics can look
    at the ``ObjectType`` it loaded with and refuse to seal an embossed coin.
    """

    name: str
    size_m: tuple[float, float, float]
    mass_kg: float
    shape: Shape
    urdf: Path
    suction_surface: SuctionSurface
    sealable_faces: str
    textures: tuple[tuple[str, str], ...]
    is_target_class: bool
    detector_class: str | None
    lateral_friction: float = 0.5
    surface: str | None = None
    notes: str = ""
    #: primitives of a compound type (collision shapes, merged mesh); empty: one ``shape``
    #: of ``size_m`` centred at the origin
    parts: tuple[Part, ...] = ()
    #: steel a magnet holds: the share of the 25 mm face that its flattest side covers (a
    #: bolt's 8.5 mm head an eighth, a nut's ring most of it); 0: not ferromagnetic
    magnet_share: float = 0.0
    #: its +-z faces are flat and lie flush on a magnet's face when the field draws it there
    #: (a nut's; a bolt's round shank has no such side)
    flat_on_magnet: bool = False
    #: a part that hangs from a magnet caught at its head (a bolt): its origin's distance
    #: below the head's top along +z, the head spanning +-that about the origin
    hang_top_m: float | None = None
    #: how much it bounces (Bullet multiplies it by the surface's: a table's is 0.5, a
    #: bin's 0); 0 for the paper, card and printed objects, which do not
    restitution: float = 0.0
    #: Bullet's sleep threshold for it (its squared speeds summed, held for 2 s), where its
    #: contacts keep it jittering over the default (hex hulls in a pile); None: the default
    sleep_threshold: float | None = None
    #: a specular surface the depth camera mostly fails on (dropouts and wrong depth)
    shiny: bool = False
    #: rolling and spinning friction (m): what keeps a round part on its side from rolling
    #: for ever on pybullet's ideal contact; 0 leaves pybullet's default
    rolling_friction: float = 0.0
    #: each part its own link, with its share of the mass, fixed to the first (which must sit
    #: at the origin): the centre of mass where the solid's is, the base pose still the first
    #: part's frame. A bolt's is 7.3 mm down its shank from the head's centre; with all the
    #: mass at the head's centre (one link), a bolt stood on its head up to 60 degrees off
    #: upright and balanced on the head's rim after a push (a real one tips at 23 degrees)
    links_by_part: bool = False
    #: its body frame stands on end (a bolt's axis along z) where it lies on its side: a
    #: mission's table placement lays it down, the axis along its yaw, the head at +x
    placed_on_side: bool = False

    @property
    def solid_parts(self) -> tuple[Part, ...]:
        """The collision primitives: the parts of a compound, else the one ``shape``."""
        return self.parts or (Part(self.shape, self.size_m),)

    @property
    def texture_keys(self) -> tuple[str, ...]:
        """Every texture key this type may use."""
        return tuple(key for _, key in self.textures)

    def texture_key(self, variant: str | None = None) -> str:
        """Texture key for a variant (``front``/``back`` for the card); the first by default."""
        table = dict(self.textures)
        if variant is None:
            return self.textures[0][1]
        if variant not in table:
            raise ValueError(f"{self.name} has no texture variant {variant!r}: {list(table)}")
        return table[variant]

    @property
    def placed_rotation(self) -> Rotation:
        """Body frame in a table placement's frame before its yaw: on its side, the body's +z
        along +x, or as it is."""
        return (
            Rotation.from_euler("y", 90, degrees=True)
            if self.placed_on_side
            else Rotation.identity()
        )

    @property
    def placed_size_m(self) -> Vec3:
        """The bounding box's size as placed on a table (before the yaw)."""
        return _vec(np.abs(self.placed_rotation.as_matrix()) @ np.asarray(self.size_m))

    @property
    def bounds_centre_m(self) -> Vec3:
        """Centre of the bounding box in the body frame: the origin unless a compound's frame
        is elsewhere (its lowest point in the body frame is ``bounds_centre_m - size_m / 2``)."""
        if not self.parts:
            return (0.0, 0.0, 0.0)
        lo, hi = _bounds(self.parts)
        return _vec(np.round((lo + hi) / 2, 9))

    def centre_of_mass_m(self) -> Vec3:
        """The solid's centre of mass (uniform density) in the body frame.

        The simulator puts the centre of mass at the body origin (see ``urdf`` in
        build_models.py), except for a type with ``links_by_part``: for the workpiece that is
        4.2 mm off along x and 1.6 mm along z.
        """
        if not self.parts:
            return (0.0, 0.0, 0.0)
        vols = np.array([q.volume for q in self.parts])
        centre = vols @ np.array([q.offset_m for q in self.parts]) / vols.sum()
        return _vec(centre)

    def part_masses(self) -> tuple[float, ...]:
        """Each part's share of the mass (uniform density: by volume)."""
        vols = np.array([q.volume for q in self.parts])
        return tuple(float(m) for m in self.mass_kg * vols / vols.sum())

    def part_inertia(self, k: int) -> Vec3:
        """Part ``k``'s principal moments about its own centre, with its share of the mass."""
        q = self.parts[k]
        return _primitive_inertia(q.shape, q.size_m, self.part_masses()[k])

    def inertia_diagonal(self) -> Vec3:
        """Principal moments about the centre for a solid of this shape and mass.

        A compound's: each part's moments about the compound's centre of mass (mass split by
        volume, parallel-axis theorem); the products of inertia the boss's offset makes (the
        workpiece's ixz is 4.5 % of its iyy) are dropped, since pybullet would turn the body's
        inertial frame, and with it the base pose, onto the principal axes.
        """
        if not self.parts:
            return _primitive_inertia(self.shape, self.size_m, self.mass_kg)
        vols = np.array([q.volume for q in self.parts])
        masses = self.mass_kg * vols / vols.sum()
        com = np.array(self.centre_of_mass_m())
        total = np.zeros(3)
        for q, m in zip(self.parts, masses, strict=True):
            d = np.subtract(q.offset_m, com)
            total += np.array(_primitive_inertia(q.shape, q.size_m, float(m)))
            total += m * (d @ d - d * d)  # parallel axes: m (|d|^2 - d_k^2) about axis k
        return _vec(total)


def _metres(mm: Sequence[float]) -> Vec3:
    return _vec(round(v / 1000.0, 7) for v in mm)


def _part(
    shape: Shape, size_mm: Vec3, offset_mm: Vec3 = (0.0, 0.0, 0.0), bore_mm: float = 0.0
) -> Part:
    return Part(shape, _metres(size_mm), _metres(offset_mm), round(bore_mm / 1000.0, 7))


def _extent_mm(parts: Sequence[Part]) -> Vec3:
    """A compound's bounding extent (mm), for ``_entry``."""
    lo, hi = _bounds(parts)
    return _vec(round(float(v) * 1000.0, 4) for v in hi - lo)


def _entry(
    name: str,
    size_mm: tuple[float, float, float],
    mass: float,
    shape: Shape,
    urdf: str,
    suction: SuctionSurface,
    faces: str,
    tex: tuple[tuple[str, str], ...],
    detector: str | None,
    **kw: Any,
) -> ObjectType:
    x, y, z = _metres(size_mm)
    return ObjectType(
        name,
        (x, y, z),
        mass,
        shape,
        MODELS_DIR / urdf,
        suction,
        faces,
        tex,
        detector is not None,
        detector,
        **kw,
    )
