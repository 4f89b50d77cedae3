"""The object types a mission can place, and a loader that puts one into a pybullet client.

Why a catalog: sizes, masses and suction properties (from ``shared/notes/hsr-facts.md``) live in
one place; ``models/objects/build_models.py`` writes the URDF and OBJ files from these entries and
a test checks the committed files still match, so physics, rendering and planning agree. What a
type is (frames, compounds, inertia) is in ``object_type.py``; the steel parts of the two-stage
picking (seeds 000 and 002) in ``steel_parts.py``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import pybullet as p

from top_app.sim import textures
from top_app.sim.object_type import (
    MODELS_DIR,
    ObjectType,
    Part,
    SuctionSurface,
    Vec3,
    _entry,
    _extent_mm,
    _part,
)
from top_app.sim.steel_parts import STEEL_PARTS

__all__ = ["CATALOG", "MODELS_DIR", "ObjectType", "Part", "load_object", "object_type"]
LOAD_FLAGS = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER


def _printed(name: str, size_mm: Vec3, mass: float, faces: str, notes: str) -> ObjectType:
    """A printed box of seed 001's bins, its own detector class; texture key = name."""
    tex = (("front", name),)
    return _entry(name, size_mm, mass, "box", f"{name}.urdf", "flat", faces, tex, name, notes=notes)


SACHET = "the two large faces (front print or back print up); the 5 mm rims are crimped seams"
CRACKERS = "all six faces are flat; the large front and back faces are the intended grasp"
#: seed 001's four bin experiments (docs/bin-picking.md) bring sauce sachets, cracker boxes,
#: metal workpieces and pushpins; the printed ones: (name, size mm, mass kg, faces, notes)
# fmt: off
PRINTED = (
    ("sauce_ketchup", (70.0, 45.0, 5.0), 0.012, SACHET,
     "ketchup sachet lying flat: red print on +z, ingredients on -z"),
    ("sauce_egg", (62.0, 50.0, 5.0), 0.011, SACHET,
     "salted-egg sauce sachet lying flat: yellow/orange print on +z, the back on -z"),
    ("sauce_pepper", (56.0, 40.0, 4.0), 0.008, SACHET,
     "pepper sachet lying flat: black/white print on +z, the back on -z"),
    ("cracker_saltine", (100.0, 62.0, 26.0), 0.100, CRACKERS,
     "small saltine cracker box lying flat: brand on +z, nutrition facts on -z"),
    ("cracker_cheese", (92.0, 68.0, 24.0), 0.095, CRACKERS,
     "small cheese cracker box lying flat: brand on +z, nutrition facts on -z"),
    ("cracker_wheat", (104.0, 56.0, 28.0), 0.105, CRACKERS,
     "small wheat cracker box lying flat: brand on +z, nutrition facts on -z"),
)
# fmt: on
WORKPIECE_PARTS = (
    _part("box", (80.0, 50.0, 6.0)),  # the plate, centred at the origin
    _part("box", (30.0, 30.0, 8.0), (18.0, 0.0, 7.0)),  # the boss on its front (+z)
)
PUSHPIN_PARTS = (
    _part("cylinder", (10.0, 10.0, 3.0)),  # the head, centred at the origin
    _part("cylinder", (1.0, 1.0, 8.0), (0.0, 0.0, -5.5)),  # the needle below it (-z)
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
            shiny=True,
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
        *(_printed(*row) for row in PRINTED),
        _entry(
            "workpiece",
            _extent_mm(WORKPIECE_PARTS),
            0.084,
            "box",
            "workpiece.urdf",
            "flat",
            "the back, the plate's front beside the boss and the boss's 30 x 30 mm top",
            (("front", "workpiece"),),
            "workpiece",
            parts=WORKPIECE_PARTS,
            notes="seed 001's texture-less aluminium workpiece, the geometry of "
            "top_app/perception/registration/workpiece.py: an 80 x 50 x 6 mm plate with a "
            "30 x 30 x 8 mm boss on its front (+z) at x = 18 mm; origin at the PLATE's centre, "
            "not the bounding box's (that is 4 mm above it: bounds_centre_m); front and back "
            "look alike, only the shape tells them apart",
        ),
        _entry(
            "pushpin",
            _extent_mm(PUSHPIN_PARTS),
            0.0006,
            "cylinder",
            "pushpin.urdf",
            "flat",
            "the head's flat 10 mm top in principle; the HSR's 18 mm cup overhangs it, no seal",
            (("front", "pushpin"),),
            "pushpin",
            parts=PUSHPIN_PARTS,
            notes="texture-less metal pushpin: a 10 x 3 mm head and a 1 x 8 mm needle along -z; "
            "origin at the HEAD's centre (the bounding box's is 4 mm below it); two collision "
            "cylinders, so it rolls on its side",
        ),
        *STEEL_PARTS,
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
    # a type with a link per part (a bolt's shank): the first link's mesh is the whole part,
    # and pybullet draws the others' collision shapes (untextured, white) unless hidden
    for link in range(p.getNumJoints(body, physicsClientId=client_id)):
        p.changeVisualShape(body, link, rgbaColor=[1, 1, 1, 0], physicsClientId=client_id)
    return body
