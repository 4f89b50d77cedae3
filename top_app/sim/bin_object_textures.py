"""Textures of seed 001's bin objects: printed sauce sachets and cracker boxes, bare metal.

Why a module of its own: ``textures.py`` holds the drawing machinery and is full. This one is
data (face drawings in ``textures.product_atlas``'s primitive language) plus the one drawing
that language cannot make, brushed metal, and it imports nothing from TOP: ``textures.py``
imports it and registers every key here in ``OBJECT_TEXTURES``, so there is no import cycle
and no registry that depends on who was imported first.

Front and back prints differ (+z the front, -z a nutrition or ingredients block), so a
detector or a scorer can tell which side is up; the workpiece and the pushpin are
texture-less: the same grained grey on every face, front and back alike in an image; so
are the two-stage picking's nut and bolt.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np

RGB = tuple[int, int, int]
Prim = tuple  # (kind, (x0, y0, x1, y1) as fractions of the face, colour[, text])
Face = tuple[RGB, list[Prim]]
Size = tuple[float, float, float]
WHITE, BLACK, CREAM = (255, 255, 255), (20, 20, 20), (250, 244, 228)
ALUMINIUM, STEEL = (178, 181, 186), (150, 153, 160)
ZINC, BRIGHT_STEEL = (196, 200, 206), (168, 171, 176)
METAL_PX = (768, 512)  # the whole 3 x 2 atlas: every cell shows the same brushed grain


def _seams(colour: RGB, n: int = 7) -> list[Prim]:
    """Crimped seam: ``n`` ridges across a sachet's thin rim."""
    return [("rect", ((i + 0.25) / n, 0.0, (i + 0.75) / n, 1.0), colour) for i in range(n)]


def _crimp_ends(colour: RGB) -> list[Prim]:
    """The sealed ends of a sachet's large face: two bands of ridges."""
    ridges = [("rect", (x, 0.0, x + 0.012, 1.0), colour) for x in np.arange(0.01, 0.08, 0.024)]
    return [*ridges, *[("rect", (1 - x1, y0, 1 - x0, y1), c) for _, (x0, y0, x1, y1), c in ridges]]


def _facts(ink: RGB, title: str, lines: int = 5) -> list[Prim]:
    """A nutrition or ingredients block: a framed panel, its title and lines of small print."""
    rows = [
        ("rect", (0.18, 0.36 + 0.09 * i, 0.5 + 0.06 * (i % 3), 0.4 + 0.09 * i), ink)
        for i in range(lines)
    ]
    return [
        ("frame", (0.12, 0.1, 0.88, 0.9), ink),
        ("text", (0.18, 0.14, 0.82, 0.3), ink, title),
        *rows,
    ]


def _sachet(
    bg: RGB, front: list[Prim], back_bg: RGB, back: list[Prim], seam: RGB
) -> dict[str, Face]:
    """A sachet's six faces: printed front and back with crimped ends, ridged thin rims."""
    rim = (seam, _seams(bg))
    return {
        "+z": (bg, [*front, *_crimp_ends(seam)]),
        "-z": (back_bg, [*back, *_crimp_ends(seam)]),
        "+x": rim,
        "-x": rim,
        "+y": rim,
        "-y": rim,
    }


def _carton(
    bg: RGB, front: list[Prim], back_bg: RGB, back: list[Prim], side: Face, end: Face
) -> dict[str, Face]:
    """A carton's six faces: front (+z), back (-z), long sides (+-y) and ends (+-x)."""
    return {"+z": (bg, front), "-z": (back_bg, back), "+x": end, "-x": end, "+y": side, "-y": side}


def _cracker(box: tuple[float, float, float, float], colour: RGB, hole: RGB) -> list[Prim]:
    """A square cracker drawn at ``box``: the biscuit and its docking holes."""
    x0, y0, x1, y1 = box
    w, h = x1 - x0, y1 - y0
    holes = [
        (
            "ellipse",
            (
                x0 + w * (i + 0.4) / 3,
                y0 + h * (j + 0.4) / 3,
                x0 + w * (i + 0.6) / 3,
                y0 + h * (j + 0.6) / 3,
            ),
            hole,
        )
        for i in range(3)
        for j in range(3)
    ]
    return [("rect", box, colour), ("frame", box, hole), *holes]


# fmt: off
KETCHUP_RED, TOMATO, LEAF = (196, 28, 30), (232, 52, 40), (40, 140, 50)
KETCHUP = _sachet(
    KETCHUP_RED,
    [("ellipse", (0.14, 0.12, 0.86, 0.6), WHITE),
     ("text", (0.2, 0.24, 0.8, 0.48), KETCHUP_RED, "KETCHUP"),
     ("ellipse", (0.36, 0.64, 0.54, 0.92), TOMATO),
     ("ellipse", (0.42, 0.6, 0.48, 0.68), LEAF),
     ("text", (0.58, 0.7, 0.84, 0.86), WHITE, "9 g")],
    CREAM,
    [*_facts(KETCHUP_RED, "INGREDIENTS", 4),
     ("text", (0.18, 0.74, 0.6, 0.86), KETCHUP_RED, "TOMATO")],
    (150, 20, 22),
)
EGG_YELLOW, EGG_ORANGE, YOLK = (250, 196, 36), (238, 118, 20), (246, 150, 20)
SALTED_EGG = _sachet(
    EGG_YELLOW,
    [("rect", (0.0, 0.08, 1.0, 0.4), EGG_ORANGE),
     ("text", (0.12, 0.12, 0.88, 0.36), WHITE, "SALTED EGG"),
     ("ellipse", (0.14, 0.48, 0.42, 0.92), WHITE),
     ("ellipse", (0.22, 0.6, 0.34, 0.8), YOLK),
     ("text", (0.48, 0.56, 0.9, 0.82), EGG_ORANGE, "SAUCE")],
    (255, 238, 196),
    [*_facts(EGG_ORANGE, "NUTRITION"), ("ring", (0.66, 0.4, 0.84, 0.72), EGG_ORANGE)],
    (200, 150, 20),
)
PEPPER_BLACK, CORN = (28, 26, 26), (120, 112, 104)
PEPPER = _sachet(
    PEPPER_BLACK,
    [("rect", (0.1, 0.14, 0.9, 0.5), WHITE),
     ("text", (0.16, 0.18, 0.84, 0.46), PEPPER_BLACK, "PEPPER"),
     *[("ellipse", (0.2 + 0.12 * i, 0.62 + 0.08 * (i % 2), 0.27 + 0.12 * i, 0.72 + 0.08 * (i % 2)),
        CORN) for i in range(6)]],
    (240, 240, 240),
    [*_facts(PEPPER_BLACK, "BLACK PEPPER", 4)],
    (70, 70, 70),
)
SALTINE_BLUE, BISCUIT, BAKED = (30, 78, 168), (226, 190, 128), (150, 104, 50)
SALTINE_SIDE = (SALTINE_BLUE, [("text", (0.1, 0.2, 0.9, 0.8), WHITE, "SALTINE")])
SALTINE = _carton(
    SALTINE_BLUE,
    [("rect", (0.0, 0.06, 1.0, 0.34), WHITE),
     ("text", (0.1, 0.1, 0.9, 0.3), SALTINE_BLUE, "SALTINE"),
     *_cracker((0.2, 0.44, 0.48, 0.9), BISCUIT, BAKED),
     *_cracker((0.54, 0.44, 0.82, 0.9), BISCUIT, BAKED),
     ("text", (0.3, 0.36, 0.7, 0.42), WHITE, "CRISPY CO.")],
    WHITE,
    _facts(SALTINE_BLUE, "NUTRITION FACTS", 6),
    SALTINE_SIDE,
    (SALTINE_BLUE, [("rect", (0.1, 0.3, 0.9, 0.7), WHITE)]),
)
CHEESE_ORANGE, CHEDDAR, CRUST = (242, 128, 24), (252, 214, 60), (110, 46, 12)
CHEESE_SIDE = (CHEESE_ORANGE, [("text", (0.1, 0.2, 0.9, 0.8), CRUST, "CHEDDAR")])
CHEESE = _carton(
    CHEESE_ORANGE,
    [("text", (0.1, 0.06, 0.9, 0.3), CRUST, "CHEDDAR"),
     ("text", (0.25, 0.32, 0.75, 0.42), WHITE, "CHEESE BITES"),
     ("ellipse", (0.12, 0.48, 0.88, 0.94), CHEDDAR),
     *_cracker((0.3, 0.56, 0.48, 0.86), (236, 150, 40), CRUST),
     *_cracker((0.52, 0.56, 0.7, 0.86), (236, 150, 40), CRUST)],
    CHEDDAR,
    _facts(CRUST, "NUTRITION FACTS", 6),
    CHEESE_SIDE,
    (CRUST, [("ring", (0.3, 0.2, 0.7, 0.8), CHEDDAR)]),
)
WHEAT_GREEN, STRAW, KRAFT = (52, 112, 48), (214, 170, 90), (204, 172, 124)
WHEAT_SIDE = (WHEAT_GREEN, [("text", (0.1, 0.2, 0.9, 0.8), CREAM, "WHEAT")])
WHEAT = _carton(
    WHEAT_GREEN,
    [("text", (0.12, 0.06, 0.88, 0.3), CREAM, "WHOLE WHEAT"),
     ("rect", (0.0, 0.34, 1.0, 0.4), STRAW),
     *[("ellipse", (0.2 + 0.1 * i, 0.5 + 0.06 * (i % 2), 0.26 + 0.1 * i, 0.62 + 0.06 * (i % 2)),
        STRAW) for i in range(7)],
     ("rect", (0.47, 0.62, 0.49, 0.94), STRAW),
     ("text", (0.25, 0.86, 0.75, 0.95), CREAM, "STONE BAKED")],
    KRAFT,
    _facts(BLACK, "NUTRITION FACTS", 6),
    WHEAT_SIDE,
    (STRAW, [("text", (0.15, 0.3, 0.85, 0.7), WHEAT_GREEN, "WHEAT")]),
)
#: texture key -> (the box's full size in metres, faces, seed, pixels per mm), drawn by
#: ``textures.product_atlas``; the sizes are the catalog's (a test checks)
PRINTED: dict[str, tuple[Size, dict[str, Face], int, float]] = {
    "sauce_ketchup": ((0.070, 0.045, 0.005), KETCHUP, 101, 8.0),
    "sauce_egg": ((0.062, 0.050, 0.005), SALTED_EGG, 102, 8.0),
    "sauce_pepper": ((0.056, 0.040, 0.004), PEPPER, 103, 8.0),
    "cracker_saltine": ((0.100, 0.062, 0.026), SALTINE, 104, 5.0),
    "cracker_cheese": ((0.092, 0.068, 0.024), CHEESE, 105, 5.0),
    "cracker_wheat": ((0.104, 0.056, 0.028), WHEAT, 106, 5.0),
}
# fmt: on


def brushed_metal(base: RGB, seed: int, size_px: tuple[int, int] = METAL_PX) -> np.ndarray:
    """Plain brushed metal: fine streaks along the image's x and a little grain, no print.

    One image for the whole atlas, so every face (and the front and the back) look alike.
    """
    rng = np.random.default_rng(seed)
    w, h = size_px
    # white noise averaged along 41 px keeps 1/sqrt(41) of its spread: about 4 grey levels
    streaks = cv2.blur(rng.normal(0.0, 25.0, (h, w)).astype(np.float32), (41, 1))
    sheen = np.linspace(1.04, 0.96, h, dtype=np.float32)[:, None]  # a soft light gradient
    grain = rng.normal(0.0, 2.0, (h, w)).astype(np.float32)
    img = np.array(base, np.float32) * sheen[..., None] + (streaks + grain)[..., None]
    return np.clip(img, 0, 255).astype(np.uint8)


METAL: dict[str, Callable[[], np.ndarray]] = {
    "workpiece": lambda: brushed_metal(ALUMINIUM, 107),
    "pushpin": lambda: brushed_metal(STEEL, 108),
    # the two-stage picking's parts (top_app/sim/steel_parts.py): zinc-plated, and bright
    "nut": lambda: brushed_metal(ZINC, 109),
    "bolt": lambda: brushed_metal(BRIGHT_STEEL, 110),
}
