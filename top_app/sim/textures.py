"""Deterministic generated textures for the simulated objects, markers and tables.

Why generated: nothing may be downloaded at run time and the detector is trained on our own
renders, so every image is drawn here from cv2 primitives and Hershey text (compiled into OpenCV)
with seeded randomness only. Images are RGB uint8; PNGs are written once into a cache folder.

pybullet's primitive boxes and cylinders have unusable texture coordinates, so the objects use
generated OBJ visual meshes (``models/objects``) whose UVs address a 3 x 2 atlas of face cells in
the order ``BOX_FACES``; ``FACE_AXES`` says which body axes are a face image's right and up.
"""

from __future__ import annotations

import os
import tempfile
import uuid
from collections.abc import Callable, Mapping
from functools import partial
from pathlib import Path

import cv2
import numpy as np

from top_app.sim import bin_object_textures

ARUCO_DICT = cv2.aruco.DICT_4X4_50  # the detector must use the same dictionary
ATLAS_COLS, ATLAS_ROWS = 3, 2
BOX_FACES = ("+z", "-z", "+x", "-x", "+y", "-y")  # atlas cell i: column i % 3, row i // 3
FACE_AXES: dict[str, tuple[tuple[int, int, int], tuple[int, int, int]]] = {
    "+z": ((1, 0, 0), (0, 1, 0)),  # (image right, image up); right x up = outward normal
    "-z": ((1, 0, 0), (0, -1, 0)),
    "+x": ((0, 1, 0), (0, 0, 1)),
    "-x": ((0, -1, 0), (0, 0, 1)),
    "+y": ((-1, 0, 0), (0, 0, 1)),
    "-y": ((1, 0, 0), (0, 0, 1)),
}
CARD_PX = (688, 432)  # ID-1 card, 8 px per mm
MARKER_SIDE_PX, MARKER_BORDER_PX = 360, 60  # marker textures: black square, white margin
CACHE_ENV = "TOP_TEXTURE_DIR"
Image = np.ndarray
RGB = tuple[int, int, int]
Pt, Box, Size = tuple[int, int], tuple[int, int, int, int], tuple[float, float, float]
WHITE, BLACK, DARK = (255, 255, 255), (0, 0, 0), (35, 35, 45)
TU_BLUE = (0, 102, 153)
SIMPLEX, DUPLEX, PLAIN = cv2.FONT_HERSHEY_SIMPLEX, cv2.FONT_HERSHEY_DUPLEX, cv2.FONT_HERSHEY_PLAIN
NAMES = ("MAX MUSTERMANN", "ANNA HUBER", "LUKAS GRUBER", "SOPHIE WAGNER", "ELIAS BAUER")


def default_cache_dir() -> Path:
    """Where textures live unless a caller says otherwise (``$TOP_TEXTURE_DIR`` overrides)."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path(tempfile.gettempdir()) / "top-textures-v1"


def _canvas(w: int, h: int, color: RGB) -> Image:
    return np.full((h, w, 3), color, np.uint8)


def _text(img: Image, s: str, box: Box, color: RGB, thick: int = 2, font: int = DUPLEX) -> None:
    """Draw ``s`` as large as fits in ``box`` = (x0, y0, x1, y1), centred."""
    x0, y0, x1, y1 = box
    (tw, th), base = cv2.getTextSize(s, font, 1.0, thick)
    scale = min((x1 - x0) / tw, (y1 - y0) / (th + base))
    (tw, th), base = cv2.getTextSize(s, font, scale, thick)
    org = (x0 + (x1 - x0 - tw) // 2, y0 + (y1 - y0 + th) // 2)
    cv2.putText(img, s, org, font, scale, color, thick, cv2.LINE_AA)


def _put(
    img: Image, s: str, org: Pt, scale: float, color: RGB, thick: int = 1, font: int = SIMPLEX
) -> None:
    """Hershey text at a baseline origin."""
    cv2.putText(img, s, org, font, scale, color, thick, cv2.LINE_AA)


def _noise(img: Image, rng: np.random.Generator, amp: float) -> Image:
    """Add mild seeded grain so flat colours do not look synthetic."""
    n = rng.normal(0.0, amp, img.shape[:2])[..., None]
    return np.clip(img.astype(np.float32) + n, 0, 255).astype(np.uint8)


def _emblem(img: Image, c: Pt, r: int, fg: RGB, bg: RGB) -> None:
    """A simple geometric logo: disc, triangle and bar."""
    x, y = c
    cv2.circle(img, c, r, fg, -1, cv2.LINE_AA)
    tri = np.array([[x - r // 2, y + r // 2], [x + r // 2, y + r // 2], [x, y - r // 2]], np.int32)
    cv2.fillPoly(img, [tri], bg, cv2.LINE_AA)
    cv2.rectangle(img, (x - r // 8, y - r // 6), (x + r // 8, y + r // 2), fg, -1)


def _face_photo(w: int, h: int, rng: np.random.Generator) -> Image:
    """A passport-photo-like drawing: background, shoulders, head, hair, eyes, mouth."""
    ph = _canvas(w, h, (200, 215, 232))
    skin = tuple(int(v) for v in rng.choice([(230, 195, 165), (200, 160, 125), (150, 110, 80)]))
    hair = tuple(int(v) for v in rng.choice([(60, 40, 25), (25, 20, 20), (170, 130, 70)]))
    cx, cy = w // 2, int(h * 0.42)
    cv2.ellipse(ph, (cx, h + 10), (int(w * 0.48), int(h * 0.3)), 0, 0, 360, (50, 70, 110), -1)
    cv2.ellipse(ph, (cx, cy - 8), (int(w * 0.3), int(h * 0.3)), 0, 0, 360, hair, -1)
    cv2.ellipse(ph, (cx, cy + 6), (int(w * 0.25), int(h * 0.26)), 0, 0, 360, skin, -1)
    for dx in (-1, 1):
        cv2.circle(ph, (cx + dx * w // 10, cy), 5, DARK, -1, cv2.LINE_AA)
    cv2.ellipse(ph, (cx, cy + h // 8), (w // 10, h // 30), 0, 0, 180, (150, 60, 60), 3)
    return ph


def id_card_front(seed: int = 0) -> Image:
    """ID-1 card front: header band with logo, photo, dark text blocks and a chip."""
    rng = np.random.default_rng(seed)
    w, h = CARD_PX
    img = _canvas(w, h, WHITE)
    img[:96] = TU_BLUE
    _emblem(img, (62, 48), 34, WHITE, TU_BLUE)
    _text(img, "TU WIEN", (112, 18, 380, 78), WHITE, 3)
    _put(img, "UNIVERSITY CARD", (440, 58), 0.8, WHITE, 2)
    img[124:340, 36:196] = _face_photo(160, 216, rng)
    cv2.rectangle(img, (36, 124), (196, 340), DARK, 2)
    _text(img, "STUDENT", (226, 122, 470, 170), DARK, 3)
    _put(img, str(rng.choice(NAMES)), (226, 214), 1.0, DARK, 2, DUPLEX)
    _put(img, f"Matr.-Nr. {int(rng.integers(10**7, 10**8)):08d}", (226, 256), 0.85, DARK, 2)
    _put(img, "Valid until 09/2026", (226, 292), 0.7, DARK, 1)
    for i in range(3):
        x1 = 226 + int(rng.integers(180, 300))
        cv2.rectangle(img, (226, 316 + 16 * i), (x1, 324 + 16 * i), (120, 120, 130), -1)
    cv2.rectangle(img, (560, 300), (640, 360), (212, 175, 55), -1)
    for x in (587, 613):
        cv2.line(img, (x, 300), (x, 360), (150, 120, 30), 2)
    cv2.line(img, (560, 330), (640, 330), (150, 120, 30), 2)
    img[400:] = TU_BLUE
    return _noise(img, rng, 2.0)


def id_card_back(seed: int = 0) -> Image:
    """Card back: magnetic stripe, signature panel, barcode, small print, hologram disc."""
    rng = np.random.default_rng(seed + 1000)
    w, h = CARD_PX
    img = _canvas(w, h, (246, 246, 246))
    img[36:112] = (28, 28, 30)
    cv2.rectangle(img, (36, 140), (460, 196), (225, 232, 245), -1)
    for x in range(36, 420, 12):
        cv2.line(img, (x, 196), (x + 40, 140), (200, 210, 235), 1)
    _put(img, "Signature", (40, 214), 0.5, DARK)
    x = 36
    while x < 380:
        bw = int(rng.integers(2, 7))
        if rng.random() < 0.55:
            img[260:340, x : x + bw] = BLACK
        x += bw + int(rng.integers(1, 4))
    _put(img, f"{int(rng.integers(10**11, 10**12))}", (60, 366), 0.7, DARK, 1)
    for i, line in enumerate(
        ("If found, please return to:", "TU Wien, Karlsplatz 13", "1040 Wien, Austria")
    ):
        _put(img, line, (36, 396 + 16 * i), 0.45, DARK)
    for r, col in ((52, (190, 190, 200)), (38, (215, 200, 225)), (22, (200, 225, 215))):
        cv2.circle(img, (580, 300), r, col, -1, cv2.LINE_AA)
    _emblem(img, (580, 300), 16, TU_BLUE, (200, 225, 215))
    return _noise(img, rng, 2.0)


def face_px(size_m: Size, face: str, px_per_mm: float) -> tuple[int, int]:
    """Pixel (width, height) of a box face image with the face's true aspect."""
    right, up = FACE_AXES[face]
    w = sum(abs(a) * s for a, s in zip(right, size_m, strict=True)) * 1000.0
    h = sum(abs(a) * s for a, s in zip(up, size_m, strict=True)) * 1000.0
    return max(2, round(w * px_per_mm)), max(2, round(h * px_per_mm))


def atlas(faces: Mapping[str, Image], cell: int, fill: RGB = WHITE) -> Image:
    """Pack face images (resized to square cells) into the 3 x 2 atlas the OBJ meshes address."""
    out = _canvas(cell * ATLAS_COLS, cell * ATLAS_ROWS, fill)
    for i, face in enumerate(BOX_FACES):
        if face in faces:
            r, c = divmod(i, ATLAS_COLS)
            img = cv2.resize(faces[face], (cell, cell), interpolation=cv2.INTER_AREA)
            out[r * cell : (r + 1) * cell, c * cell : (c + 1) * cell] = img
    return out


def card_atlas(side_up: str = "front", seed: int = 0) -> Image:
    """Card atlas: the ``side_up`` image on the top face, the other side on the bottom.

    The bottom image reads upright once the card is turned over about its long (x) axis.
    """
    front, back = id_card_front(seed), id_card_back(seed)
    top, bottom = (front, back) if side_up == "front" else (back, front)
    return atlas({"+z": top, "-z": bottom}, 512)


# A face drawing is a list of primitives: (kind, (x0, y0, x1, y1) as fractions of the face,
# colour[, text]); kinds: text, rect, frame (outline), ellipse (filled in the box), ring.
Prim = tuple
Face = tuple[RGB, list[Prim]]
# fmt: off
RED, PINK, BLUE, YELLOW = (196, 24, 56), (240, 140, 165), (22, 52, 140), (250, 204, 20)
MUSTARD, CAP, TIN = (246, 200, 10), (205, 25, 30), (165, 170, 180)
GELATIN_SIDE = (RED, [("text", (0.08, 0.2, 0.92, 0.8), WHITE, "GELATIN")])
GELATIN = {
    "+z": (RED, [("text", (0.08, 0.08, 0.92, 0.3), WHITE, "GELATIN"),
                 ("text", (0.25, 0.32, 0.75, 0.42), WHITE, "DESSERT"),
                 ("ellipse", (0.17, 0.52, 0.83, 0.8), PINK),
                 ("ellipse", (0.4, 0.55, 0.6, 0.77), (220, 20, 40)),
                 ("ellipse", (0.44, 0.52, 0.56, 0.58), (40, 150, 50)),
                 ("text", (0.3, 0.86, 0.7, 0.94), WHITE, "3 OZ (85g)")]),
    "-z": (PINK, [("text", (0.08, 0.08, 0.92, 0.2), WHITE, "NUTRITION FACTS"),
                  *[("rect", (0.1, 0.3 + 0.07 * i, 0.5 + 0.08 * i, 0.34 + 0.07 * i), WHITE)
                    for i in range(4)],
                  ("text", (0.1, 0.7, 0.9, 0.84), RED, "STRAWBERRY")]),
    "+x": GELATIN_SIDE, "-x": GELATIN_SIDE, "+y": GELATIN_SIDE, "-y": GELATIN_SIDE,
}
SPAM_LABEL = (BLUE, [("text", (0.08, 0.06, 0.92, 0.26), YELLOW, "POTTED MEAT"),
                     ("rect", (0.25, 0.34, 0.75, 0.68), (235, 140, 150)),
                     ("frame", (0.25, 0.34, 0.75, 0.68), (170, 70, 80)),
                     ("rect", (0.0, 0.76, 1.0, 1.0), YELLOW),
                     ("text", (0.2, 0.8, 0.8, 0.95), BLUE, "CLASSIC")])
SPAM_SIDE = (BLUE, [("text", (0.08, 0.4, 0.92, 0.6), YELLOW, "MEAT")])
SPAM = {
    "+z": (TIN, [("frame", (0.02, 0.03, 0.98, 0.97), (120, 125, 135)),
                 ("ring", (0.12, 0.33, 0.3, 0.67), (200, 200, 205))]),
    "-z": (BLUE, []), "+x": SPAM_SIDE, "-x": SPAM_SIDE, "+y": SPAM_LABEL, "-y": SPAM_LABEL,
}
MUSTARD_SIDE = (MUSTARD, [("rect", (0.0, 0.0, 1.0, 0.14), CAP)])
MUSTARD_LABEL = (MUSTARD, [("rect", (0.0, 0.0, 1.0, 0.14), CAP),
                           ("ellipse", (0.06, 0.35, 0.94, 0.75), WHITE),
                           ("text", (0.12, 0.47, 0.88, 0.58), CAP, "MUSTARD"),
                           ("text", (0.17, 0.6, 0.83, 0.66), CAP, "CLASSIC YELLOW"),
                           ("rect", (0.12, 0.8, 0.88, 0.86), CAP)])
MUSTARD_FACES = {
    "+z": (MUSTARD, [("ellipse", (0.31, 0.17, 0.69, 0.83), CAP)]), "-z": ((220, 180, 10), []),
    "+x": MUSTARD_SIDE, "-x": MUSTARD_SIDE, "+y": MUSTARD_LABEL, "-y": MUSTARD_LABEL,
}
# fmt: on


def _paint(size_px: tuple[int, int], bg: RGB, prims: list[Prim], rng: np.random.Generator) -> Image:
    """Draw one face from its primitive list, then add grain."""
    w, h = size_px
    img = _canvas(w, h, bg)
    for kind, (x0, y0, x1, y1), col, *text in prims:
        a, b = (int(x0 * w), int(y0 * h)), (int(x1 * w), int(y1 * h))
        centre, axes = (
            ((a[0] + b[0]) // 2, (a[1] + b[1]) // 2),
            ((b[0] - a[0]) // 2, (b[1] - a[1]) // 2),
        )
        if kind == "text":
            _text(img, text[0], (*a, *b), col, max(1, w // 160))
        elif kind in ("rect", "frame"):
            cv2.rectangle(img, a, b, col, -1 if kind == "rect" else max(2, w // 100))
        else:
            thick = -1 if kind == "ellipse" else max(2, w // 120)
            cv2.ellipse(img, centre, axes, 0, 0, 360, col, thick, cv2.LINE_AA)
    return _noise(img, rng, 3.0)


def product_atlas(
    size_m: Size, faces: dict[str, Face], seed: int, ppm: float, cell: int = 384
) -> Image:
    """Atlas of a box-shaped product from per-face drawings at the faces' true aspect."""
    rng = np.random.default_rng(seed)
    drawn = {f: _paint(face_px(size_m, f, ppm), bg, prims, rng) for f, (bg, prims) in faces.items()}
    return atlas(drawn, cell, faces["+z"][0])


def gelatin_box_atlas(seed: int = 0) -> Image:
    """YCB 009-like gelatin box lying flat (85 x 73 x 28 mm): red/pink with white label text."""
    return product_atlas((0.085, 0.073, 0.028), GELATIN, seed + 9, 6.0)


def spam_atlas(seed: int = 0) -> Image:
    """YCB 010-like potted meat can standing upright (95.6 x 51.6 x 77.5 mm): blue, yellow."""
    return product_atlas((0.0956, 0.0516, 0.0775), SPAM, seed + 10, 5.0)


def mustard_atlas(seed: int = 0) -> Image:
    """YCB 006-like mustard bottle upright (90.0 x 52.2 x 160.3 mm): yellow, red/white label."""
    return product_atlas((0.090, 0.0522, 0.1603), MUSTARD_FACES, seed + 6, 4.0)


def _metal_disc(cell: int, base: RGB, rng: np.random.Generator) -> tuple[Image, np.ndarray]:
    """A shaded metallic disc filling a square cell, lit from the upper left; also the radius."""
    yy, xx = np.mgrid[0:cell, 0:cell].astype(np.float32)
    u, v = (xx - cell / 2) / (cell / 2), (yy - cell / 2) / (cell / 2)
    r = np.sqrt(u * u + v * v)
    shade = 0.85 + 0.2 * (1 - np.clip(r, 0, 1)) - 0.12 * (u + v) / 1.4
    img = np.clip(np.array(base, np.float32) * shade[..., None], 0, 255).astype(np.uint8)
    return _noise(img, rng, 4.0), r


def _coin_relief(cell: int, face: str) -> np.ndarray:
    """Mask of the raised design: rim ring, 12 stars, and a numeral or a map-like motif."""
    m = np.zeros((cell, cell, 3), np.uint8)
    c = cell // 2
    cv2.circle(m, (c, c), c - 10, WHITE, 6, cv2.LINE_AA)
    for k in range(12):
        a = 2 * np.pi * k / 12
        p = (int(c + 0.72 * c * np.cos(a)), int(c + 0.72 * c * np.sin(a)))
        cv2.drawMarker(m, p, WHITE, cv2.MARKER_STAR, cell // 18, 2, cv2.LINE_AA)
    if face == "+z":
        _text(m, "1", (c - c // 4, c - c * 9 // 16, c + c // 4, c + c * 7 // 16), WHITE, 9)
    else:
        cv2.ellipse(m, (c, c - c // 6), (c * 11 // 32, c * 7 // 32), 30, 0, 360, WHITE, 5)
        _text(m, "EURO", (c - c // 3, c + c // 6, c + c // 3, c + c * 3 // 8), WHITE, 3)
    return m[:, :, 0] > 127


def coin_atlas(surface: str = "embossed", seed: int = 0) -> Image:
    """Coin atlas: obverse disc (+z), reverse disc (-z) and the edge band; embossed or smooth.

    Emboss look: the raised design drawn in a highlight colour shifted up-left, a shadow colour
    shifted down-right, then the base colour on top.
    """
    rng = np.random.default_rng(seed + 23)
    cell, base = 256, ((184, 134, 62) if surface == "embossed" else (196, 160, 96))
    hi, lo = tuple(min(255, int(c * 1.35)) for c in base), tuple(int(c * 0.55) for c in base)
    faces: dict[str, Image] = {}
    for face in ("+z", "-z"):
        img, r = _metal_disc(cell, base, rng)
        if surface == "embossed":
            relief = _coin_relief(cell, face)
            for col, d in ((hi, -2), (lo, 2), (base, 0)):
                img[np.roll(relief, (d, d), axis=(0, 1))] = col
        img[r > 1.0] = base
        faces[face] = img
    edge = _canvas(cell, cell, base)
    if surface == "embossed":
        edge[:, ::6] = lo
    faces["+x"] = _noise(edge, rng, 4.0)
    return atlas(faces, cell, base)


def marker_square_fraction(
    side_px: int = MARKER_SIDE_PX, border_px: int = MARKER_BORDER_PX
) -> float:
    """Edge of the black marker square over the edge of the whole texture (0.75 by default).

    A plate of edge ``L`` showing this texture carries a marker of edge ``L * fraction``: the
    length a pose estimator needs.
    """
    return side_px / (side_px + 2 * border_px)


def aruco_marker(
    marker_id: int, side_px: int = MARKER_SIDE_PX, border_px: int = MARKER_BORDER_PX
) -> Image:
    """An ``ARUCO_DICT`` marker (black square ``side_px``) inside a white quiet zone."""
    dictionary = cv2.aruco.getPredefinedDictionary(ARUCO_DICT)
    if not 0 <= marker_id < dictionary.bytesList.shape[0]:
        raise ValueError(f"marker id {marker_id} not in the dictionary (0..49)")
    m = cv2.aruco.generateImageMarker(dictionary, marker_id, side_px, borderBits=1)
    m = cv2.copyMakeBorder(m, *(4 * [border_px]), cv2.BORDER_CONSTANT, value=255)
    return cv2.cvtColor(m, cv2.COLOR_GRAY2RGB)


def table_texture(seed: int = 0, size_px: int = 512) -> Image:
    """Table tops for domain randomisation: seed % 4 picks light wood, dark wood, plain, colour."""
    rng = np.random.default_rng(seed + 77)
    kind = seed % 4
    if kind >= 2:
        col = (225, 225, 220) if kind == 2 else tuple(int(c) for c in rng.integers(60, 230, 3))
        return _noise(_canvas(size_px, size_px, col), rng, 3.0)
    base = np.array((196, 150, 100) if kind == 0 else (110, 70, 42), np.float32)
    low = cv2.resize(
        rng.random((6, 24)).astype(np.float32), (size_px, size_px), interpolation=cv2.INTER_CUBIC
    )
    xx = np.mgrid[0:size_px, 0:size_px][1].astype(np.float32) / size_px
    grain = np.sin(2 * np.pi * (xx * rng.uniform(18, 30) + 1.2 * low))
    img = base * (0.88 + 0.1 * grain)[..., None]
    planks = int(rng.integers(3, 6))
    for k in range(1, planks):
        img[:, k * size_px // planks] *= 0.6
    return _noise(np.clip(img, 0, 255).astype(np.uint8), rng, 3.0)


#: texels of pybullet's default checker on a GEOM_PLANE (measured on its TinyRenderer images):
#: 1 m squares, blue where floor(x) + floor(y) is even, white where it is odd
FLOOR_WHITE, FLOOR_BLUE = (255, 255, 255), (173, 199, 255)


def floor_checker(square_px: int = 1) -> Image:
    """One 2 x 2 period of pybullet's floor checker, ``square_px`` texels per square.

    pybullet flips textures vertically on load, so the blue squares sit on the anti-diagonal
    here and on the diagonal of texture space: texel (0, 0) is the square at even x and even y.
    """
    n = square_px
    img = _canvas(2 * n, 2 * n, FLOOR_WHITE)
    img[n:, :n] = FLOOR_BLUE
    img[:n, n:] = FLOOR_BLUE
    return img


OBJECT_TEXTURES: dict[str, Callable[[], Image]] = {
    "card_front_up": lambda: card_atlas("front"),
    "card_back_up": lambda: card_atlas("back"),
    "gelatin_box": gelatin_box_atlas,
    "spam": spam_atlas,
    "mustard": mustard_atlas,
    "coin_embossed": lambda: coin_atlas("embossed"),
    "coin_smooth": lambda: coin_atlas("smooth"),
    # seed 001's bin objects: drawn from bin_object_textures's data (it imports nothing here)
    **{key: partial(product_atlas, *args) for key, args in bin_object_textures.PRINTED.items()},
    **bin_object_textures.METAL,
}


def _cached(path: Path, make: Callable[[], Image]) -> Path:
    """Write ``make()`` to ``path`` unless it exists; atomic, so parallel writers are safe."""
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.stem}.{uuid.uuid4().hex[:12]}.tmp.png")
        if not cv2.imwrite(str(tmp), cv2.cvtColor(make(), cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write texture {tmp}")
        os.replace(tmp, path)
    return path


def texture_path(key: str, cache_dir: Path | None = None) -> Path:
    """The PNG for one object texture key, generated on first use."""
    if key not in OBJECT_TEXTURES:
        raise KeyError(f"unknown texture {key!r}; known: {', '.join(OBJECT_TEXTURES)}")
    return _cached(Path(cache_dir or default_cache_dir()) / f"{key}.png", OBJECT_TEXTURES[key])


def ensure_textures(cache_dir: Path | None = None) -> dict[str, Path]:
    """Write every texture the default objects use (only the missing ones); key -> path."""
    return {key: texture_path(key, cache_dir) for key in OBJECT_TEXTURES}


def marker_texture_path(
    cache_dir: Path | None,
    marker_id: int,
    side_px: int = MARKER_SIDE_PX,
    border_px: int = MARKER_BORDER_PX,
) -> Path:
    """The PNG of one ArUco marker, generated on first use."""
    name = f"aruco4x4_{marker_id}_{side_px}_{border_px}.png"
    return _cached(
        Path(cache_dir or default_cache_dir()) / name,
        lambda: aruco_marker(marker_id, side_px, border_px),
    )


def table_texture_path(cache_dir: Path | None, seed: int, size_px: int = 512) -> Path:
    """The PNG of one table-top variant, generated on first use."""
    return _cached(
        Path(cache_dir or default_cache_dir()) / f"table_{seed}_{size_px}.png",
        lambda: table_texture(seed, size_px),
    )


def floor_texture_path(cache_dir: Path | None, square_px: int = 1) -> Path:
    """The PNG of the floor checker (:func:`floor_checker`), generated on first use."""
    return _cached(
        Path(cache_dir or default_cache_dir()) / f"floor_checker_{square_px}.png",
        lambda: floor_checker(square_px),
    )
