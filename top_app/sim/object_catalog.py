"""The object types a mission can place, and a loader that puts one into a pybullet client.

Why a catalog: sizes, masses and suction properties (from ``shared/notes/hsr-facts.md``) live in
one place; ``models/objects/build_models.py`` writes the URDF and OBJ files from these entries and
a test checks the committed files still match, so physics, rendering and planning agree.

Body frames: origin at the geometric centre (also the centre of mass), ``size_m`` is the full
extent along the body x, y, z axes, +z is the face that is up when loaded with identity rotation.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import pybullet as p

from top_app.sim import textures

MODELS_DIR = Path(__file__).resolve().parents[2] / "models" / "objects"
LOAD_FLAGS = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER
Shape = Literal["box", "cylinder"]
SuctionSurface = Literal["flat", "embossed", "curved"]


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

    def inertia_diagonal(self) -> tuple[float, float, float]:
        """Principal moments about the centre for a solid of this shape and mass."""
        x, y, z = self.size_m
        m = self.mass_kg
        if self.shape == "cylinder":
            r = x / 2
            side = m * (3 * r * r + z * z) / 12
            return (side, side, m * r * r / 2)
        return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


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
    **kw: str,
) -> ObjectType:
    x, y, z = (round(v / 1000.0, 7) for v in size_mm)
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


CATALOG: dict[str, ObjectType] = {
    t.name: t
    for t in (
        _entry(
            "card",
            (86.0, 54.0, 0.8),
            0.005,
            "box",
            "card.urdf",
            "flat",
            "either large face (86 x 54 mm, flat and smooth): the one facing up",
            (("front", "card_front_up"), ("back", "card_back_up")),
            "card",
            notes="ID-1 card; side='back' loads it back side up (same body pose)",
        ),
        _entry(
            "box",
            (85.0, 73.0, 28.0),
            0.097,
            "box",
            "gelatin_box.urdf",
            "flat",
            "all six faces are flat; the 85 x 73 mm top is the intended grasp",
            (("front", "gelatin_box"),),
            "box",
            notes="YCB 009 gelatin box lying flat; collision equals the visual 85 x 73 x 28 "
            "mm (YCB's collision box is 83.2 x 67.1 x 24.0) so a seal on the drawn face is "
            "a seal on the physical one",
        ),
        _entry(
            "coin",
            (23.0, 23.0, 2.3),
            0.0075,
            "cylinder",
            "coin.urdf",
            "embossed",
            "the two 23 mm caps; embossed relief does not seal, smooth caps do",
            (("embossed", "coin_embossed"), ("smooth", "coin_smooth")),
            "coin",
            surface="embossed",
            notes="axis along z; the thesis could not hold a euro coin",
        ),
        _entry(
            "spam",
            (95.6, 51.6, 77.5),
            0.370,
            "box",
            "spam.urdf",
            "flat",
            "flat lid (95.6 x 51.6 mm) in principle; a distractor, never grasped",
            (("front", "spam"),),
            None,
            notes="YCB 010 can standing upright: 77.5 mm tall, label on the 95.6 mm faces",
        ),
        _entry(
            "mustard",
            (90.0, 52.2, 160.3),
            0.603,
            "box",
            "mustard.urdf",
            "curved",
            "none reliably (a curved bottle; the box is a simplification); a distractor",
            (("front", "mustard"),),
            None,
            notes="YCB 006 bottle standing upright, 160.3 mm tall, label on the 90 mm faces",
        ),
    )
}
ALIASES = {"gelatin_box": "box"}
SURFACES: dict[str, dict[str, SuctionSurface]] = {
    "coin": {"embossed": "embossed", "smooth": "flat"}
}


def known_names() -> list[str]:
    """Catalog names and aliases, for messages and CLIs."""
    return [*CATALOG, *ALIASES]


def object_type(name: str, surface: str | None = None) -> ObjectType:
    """The catalog entry for ``name`` (or an alias), with ``surface`` chosen where it varies."""
    key = ALIASES.get(name, name)
    if key not in CATALOG:
        raise KeyError(f"unknown object type {name!r}; known: {', '.join(known_names())}")
    entry = CATALOG[key]
    if surface is None:
        return entry
    options = SURFACES.get(key, {})
    if surface not in options:
        raise ValueError(f"{key} has no surface {surface!r}; options: {list(options) or 'none'}")
    return dataclasses.replace(entry, surface=surface, suction_surface=options[surface])


def load_object(
    client_id: int,
    type_name: str,
    position: Sequence[float],
    orientation_quat: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    *,
    side: str = "front",
    surface: str | None = None,
    texture_dir: Path | None = None,
    global_scaling: float = 1.0,
    texture_ids: dict[str, int] | None = None,
) -> int:
    """Load one object into ``client_id`` with its texture applied; returns the body id.

    ``side`` picks the card face that is up (``"front"``/``"back"``; other types only have
    ``"front"``), ``surface`` the coin variant. Textures come from ``texture_dir`` (default:
    ``textures.default_cache_dir()``) and are generated there on first use.

    Loading a texture costs about 40 ms and a few MB of renderer memory. Pass one
    ``texture_ids`` dict per client (PNG path -> texture id) to reuse them; clear it after
    ``resetSimulation``, which frees the client's textures (old ids then render white).
    """
    if side not in ("front", "back"):
        raise ValueError(f"side must be 'front' or 'back', not {side!r}")
    ot = object_type(type_name, surface)
    if ot.surface is not None:  # the coin: variants are surfaces, both caps are drawn
        if side != "front":
            raise ValueError(f"{ot.name} has no side variants; use surface=")
        variant = ot.surface
    else:
        variant = side
    png = textures.texture_path(ot.texture_key(variant), texture_dir)
    body = p.loadURDF(
        str(ot.urdf),
        list(position),
        list(orientation_quat),
        flags=LOAD_FLAGS,
        globalScaling=global_scaling,
        physicsClientId=client_id,
    )
    ids = {} if texture_ids is None else texture_ids
    if str(png) not in ids:
        ids[str(png)] = p.loadTexture(str(png), physicsClientId=client_id)
    tex = ids[str(png)]
    p.changeVisualShape(
        body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=client_id
    )
    return body
