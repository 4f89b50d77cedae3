"""The close look's rectangle locator: re-locate a card or a box's top face from the hover.

Why: near a table's edge the head camera's depth of a card breaks up where the table ends, so
its first estimate comes out short and a few millimetres off; from the hover the hand camera
sees the card 120 pixels long. The hand camera has no depth, but the face's size is known and
so is its plane (the first estimate's), so the image is warped onto that plane (a homography),
where the face is an exact rectangle of known size in millimetres. Its pose on the plane (two
offsets and a turn) is searched for the outline best supported by colour edges across it, then
fitted to sub-pixel edge points by robust least squares.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.ndimage import map_coordinates
from scipy.optimize import least_squares

from top_app.perception.close_look.plane import plane_axes
from top_app.perception.pointcloud import project
from top_app.robot.types import CameraFrame

RES_M = 0.0005  # the plane view's pixel (the hand camera sees 0.7 mm per pixel at the hover)
SEARCH_M = 0.03  # how far from the first estimate the face's centre may be
TURN_DEG = 20.0  # and how far its sides may be turned from the estimate's (a partial mask)
SAMPLES_PER_SIDE = 24
MIN_SUPPORT = 0.5  # share of the visible outline that must show an edge across it
#: in each direction one side must show this much: only then are both offsets measured
MIN_SIDE = 0.4
MIN_EDGE = 6.0  # colour change per plane pixel that counts as an edge (wood grain: 1 to 2)
SNAP_PX = 4  # sub-pixel edge points are looked for this far across the found outline
DARK = 40  # the robot's own parts in view (the fingers) are black and touch the image border
#: outward normals of the sides in the face's own frame: +long, +short, -long, -short
NORMALS = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@dataclass(frozen=True)
class RectangleFix:
    """The re-located centre of a rectangular top face (map frame), its long side's yaw."""

    position: np.ndarray
    yaw: float
    pixel: tuple[float, float]
    support: float  # share of the visible outline with an edge across it
    sides: tuple[float, ...]  # the same, per side (+long, +short, -long, -short)
    visible: float  # share of the outline in view (not behind a finger, inside the image)
    residual_px: float  # RMS of the sub-pixel edge points about the fitted outline
    points: int

    def summary(self) -> dict:
        return {
            "pixel": [round(self.pixel[0], 1), round(self.pixel[1], 1)],
            "yaw_deg": round(math.degrees(self.yaw), 2),
            "support": round(self.support, 3),
            "sides": [round(s, 2) for s in self.sides],
            "visible": round(self.visible, 2),
            "residual_px": round(self.residual_px, 2),
            "points": self.points,
        }


def robot_in_view(rgb: np.ndarray) -> np.ndarray:
    """The robot's own parts in the hand camera's view (its fingers): black regions that touch
    the image border, grown by two pixels so their outline's edge counts as hidden."""
    dark = (rgb.max(axis=2) < DARK).astype(np.uint8)
    _, labels = cv2.connectedComponents(dark)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    own = np.isin(labels, border[border > 0])
    return cv2.dilate(own.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)


class _PlaneView:
    """The image warped onto the face's plane around the prior, ``RES_M`` per pixel, rows and
    columns along the prior's short and long side; its Lab colour gradients."""

    def __init__(self, frame: CameraFrame, prior: np.ndarray, a: np.ndarray, b: np.ndarray,
                 half_m: float) -> None:  # fmt: skip
        self.size = 2 * math.ceil(half_m / RES_M) + 1
        self.prior, self.a, self.b = prior, a, b
        self.c0 = (self.size - 1) / 2
        corners = np.array([[0, 0], [self.size - 1, 0], [self.size - 1, self.size - 1],
                            [0, self.size - 1]], np.float32)  # fmt: skip
        u, v, z = project(self.to_map(corners), frame)
        self.ok = bool(np.all(np.isfinite(u)) and np.all(z > 0.02))
        if not self.ok:
            return
        h = cv2.getPerspectiveTransform(corners, np.column_stack([u, v]).astype(np.float32))
        flags, shape = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, (self.size, self.size)
        view = cv2.warpPerspective(frame.rgb, h, shape, flags=flags)
        usable = (~robot_in_view(frame.rgb)).astype(np.uint8)
        nearest = cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP
        usable = cv2.warpPerspective(usable, h, shape, flags=nearest, borderValue=0)
        # the view's own border (the image's edge, the fingers' outline) is no object's edge:
        # the blur, the gradient and the coarse widening reach three pixels into it
        self.valid = cv2.erode(usable, np.ones((7, 7), np.uint8)) > 0
        lab = cv2.cvtColor(view, cv2.COLOR_RGB2LAB).astype(np.float32)
        lab = cv2.GaussianBlur(lab, (0, 0), 1.0)
        self.gx = cv2.Sobel(lab, cv2.CV_32F, 1, 0, ksize=3) / 8.0
        self.gy = cv2.Sobel(lab, cv2.CV_32F, 0, 1, ksize=3) / 8.0
        ex, ey = np.linalg.norm(self.gx, axis=2), np.linalg.norm(self.gy, axis=2)
        # an edge stands out from the view's typical change (wood grain; a printed face's
        # letters would set a percentile above a pale side's edge)
        self.strong = max(MIN_EDGE, 4.0 * float(np.median(np.hypot(ex, ey)[self.valid])))
        # for the grid searches: the edge across a side along either axis, widened by half a
        # grid step each way, so that the grid cannot step over it (3 mm, then 1 mm)
        self.across = {
            width: (
                cv2.dilate(ex, np.ones((width, width))),
                cv2.dilate(ey, np.ones((width, width))),
            )
            for width in (3, 7)
        }

    def to_map(self, px: np.ndarray) -> np.ndarray:
        s, t = (np.asarray(px, float) - self.c0).T * RES_M
        return self.prior + np.outer(s, self.a) + np.outer(t, self.b)

    def pixels(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nearest pixel (column, row; clipped into the view) of points (..., 2) in view
        coordinates, and whether each is inside the view and usable."""
        xi, yi = np.round(pts[..., 0]).astype(int), np.round(pts[..., 1]).astype(int)
        inside = (xi >= 0) & (xi < self.size) & (yi >= 0) & (yi < self.size)
        xi, yi = np.clip(xi, 0, self.size - 1), np.clip(yi, 0, self.size - 1)
        return xi, yi, inside & self.valid[yi, xi]

    def across_at(self, pts: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """The colour change along ``normal`` (per point) at sub-pixel points (x, y)."""
        coords = [pts[:, 1], pts[:, 0]]
        out = np.zeros(len(pts))
        for ch in range(3):
            gx = map_coordinates(self.gx[..., ch], coords, order=1, mode="nearest")
            gy = map_coordinates(self.gy[..., ch], coords, order=1, mode="nearest")
            out += (gx * normal[:, 0] + gy * normal[:, 1]) ** 2
        return np.sqrt(out)


def _outline(centres: np.ndarray, turns: np.ndarray, half: np.ndarray):
    """Outline samples of rectangles (centres (N, 2) px, turns (N,) rad, half-sizes px):
    points (N, 4, S, 2) and their sides' outward normals (N, 4, 2); the corners are left out,
    where a side's edge turns into the next one's."""
    c, s = np.cos(turns)[:, None, None], np.sin(turns)[:, None, None]
    tau = np.linspace(-0.85, 0.85, SAMPLES_PER_SIDE)
    along = np.array([half[1], half[0], half[1], half[0]])[:, None] * tau  # (4, S)
    tangent = NORMALS[:, ::-1] * np.array([-1.0, 1.0])  # each normal turned by 90 degrees
    local = (NORMALS * half[[0, 1, 0, 1], None])[:, None, :] + along[..., None] * tangent[:, None]
    lx, ly = local[..., 0], local[..., 1]  # (4, S)
    x = c * lx - s * ly + centres[:, 0, None, None]
    y = s * lx + c * ly + centres[:, 1, None, None]
    nx, ny = NORMALS[:, 0], NORMALS[:, 1]
    c, s = c[:, :, 0], s[:, :, 0]
    return np.stack([x, y], -1), np.stack([c * nx - s * ny, s * nx + c * ny], -1)


def _rate(view: _PlaneView, centres: np.ndarray, turns: np.ndarray, half: np.ndarray,
          width: int = 3):  # fmt: skip
    """Per candidate: supported samples (N, 4) and visible samples (N, 4) per side, with the
    edges widened to ``width`` pixels."""
    pts, _ = _outline(centres, turns, half)
    xi, yi, visible = view.pixels(pts)
    ends = (np.arange(4) % 2 == 0)[:, None]  # the sides across the long axis: edges across x
    ex, ey = view.across[width]
    edge = np.where(ends, ex[yi, xi], ey[yi, xi])
    supported = visible & (edge > view.strong)
    return supported.sum(axis=2), visible.sum(axis=2)


def _grid(view: _PlaneView, half: np.ndarray, around: np.ndarray, span_px: float,
          step_mm: float, turns_deg: np.ndarray) -> tuple[np.ndarray, float, int]:  # fmt: skip
    """The best-supported pose on a grid of ``step_mm`` within ``span_px`` of ``around``
    (a tie: the one nearest the prior), with its count of supported samples."""
    step = step_mm / 1000 / RES_M
    offs = np.arange(-span_px, span_px + 1e-9, step)
    ox, oy, tt = (g.ravel() for g in np.meshgrid(offs, offs, np.radians(turns_deg), indexing="ij"))
    centres = np.column_stack([ox, oy]) + around
    supported, _ = _rate(view, centres, tt, half, width=7 if step_mm > 1 else 3)
    count = supported.sum(axis=1)
    k = int(np.argmax(count - 1e-3 * np.hypot(*(centres - view.c0).T) / step))
    return centres[k], float(tt[k]), int(count[k])


def _search(view: _PlaneView, half: np.ndarray, search_px: float) -> tuple[np.ndarray, float, int]:
    """The best-supported pose: on a 3 mm, 2.5 degree grid, then on a 1 mm grid around it."""
    turns = np.arange(-TURN_DEG, TURN_DEG + 1e-9, 2.5)
    centre, turn, _ = _grid(view, half, np.array([view.c0, view.c0]), search_px, 3.0, turns)
    near = math.degrees(turn) + np.array([-1.25, 0.0, 1.25])
    return _grid(view, half, centre, 3.0 / 1000 / RES_M, 1.0, near)


def _accepted(supported: np.ndarray, visible: np.ndarray) -> bool:
    """Whether an outline is the face's: most of what is visible of it has an edge, every side
    that is visible (a third of it or more) has one, and so does a side in each direction, so
    that both offsets are measured (a side hidden by a finger is excused)."""
    per_side = supported / np.maximum(visible, 1)
    shown = visible >= SAMPLES_PER_SIDE / 3
    good = shown & (per_side >= MIN_SIDE)
    both = good[[0, 2]].any() and good[[1, 3]].any()
    return bool(supported.sum() >= MIN_SUPPORT * max(visible.sum(), 1) and both
                and (good | ~shown).all())  # fmt: skip


def _snap(view: _PlaneView, centre: np.ndarray, turn: float, half: np.ndarray):
    """Sub-pixel edge points near the outline: along each visible sample's normal, the
    strongest colour change within ``SNAP_PX``, interpolated by a parabola; (points, sides)."""
    pts, normals = _outline(centre[None], np.array([turn]), half)
    pts, normals = pts[0].reshape(-1, 2), np.repeat(normals[0], SAMPLES_PER_SIDE, axis=0)
    side = np.repeat(np.arange(4), SAMPLES_PER_SIDE)
    steps = np.arange(-SNAP_PX, SNAP_PX + 1, 1.0)
    probe = pts[:, None, :] + steps[None, :, None] * normals[:, None, :]
    flat = probe.reshape(-1, 2)
    ok = view.pixels(flat)[2].reshape(probe.shape[:2]).all(axis=1)
    edge = view.across_at(flat, np.repeat(normals, len(steps), axis=0)).reshape(probe.shape[:2])
    k = np.argmax(edge, axis=1)
    rows = np.arange(len(pts))
    inner = (k > 0) & (k < len(steps) - 1)
    keep = ok & inner & (edge[rows, k] > view.strong)
    e0, e1, e2 = (edge[rows, np.clip(k + d, 0, len(steps) - 1)] for d in (-1, 0, 1))
    denom = e0 - 2 * e1 + e2
    sub = np.where(np.abs(denom) > 1e-9, 0.5 * (e0 - e2) / np.where(denom == 0, 1, denom), 0.0)
    found = pts + (steps[k] + np.clip(sub, -0.5, 0.5))[:, None] * normals
    return found[keep], side[keep]


def _fit(points: np.ndarray, sides: np.ndarray, centre: np.ndarray, turn: float,
         half: np.ndarray) -> tuple[np.ndarray, float, float]:  # fmt: skip
    """The rectangle of the known size through the edge points (robust least squares):
    centre, turn, RMS residual of the points within a pixel."""
    offset = half[[0, 1, 0, 1]][sides]

    def residual(p: np.ndarray) -> np.ndarray:
        c, s = math.cos(p[2]), math.sin(p[2])
        n = NORMALS[sides] @ np.array([[c, s], [-s, c]])
        return np.einsum("ij,ij->i", points - p[:2], n) - offset

    fit = least_squares(residual, [*centre, turn], loss="soft_l1", f_scale=0.5)
    r = residual(fit.x)
    near = np.abs(r) < 1.0
    rms = float(np.sqrt(np.mean(r[near] ** 2))) if near.any() else float("inf")
    return fit.x[:2], float(fit.x[2]), rms


def locate_rectangle(
    frame: CameraFrame,
    prior: np.ndarray,
    normal: np.ndarray,
    yaw: float,
    size_m: tuple[float, float],
    search_m: float = SEARCH_M,
) -> RectangleFix | None:
    """The ``size_m`` (long, short) rectangle lying on the plane through ``prior`` (the first
    estimate of the face's centre) with ``normal``, its long side near ``yaw``, as seen in
    ``frame`` (a camera without depth); None where no outline near the prior is supported in
    both directions."""
    if frame.dropped or frame.rgb is None:
        return None
    prior = np.asarray(prior, float)
    a, b = plane_axes(normal, yaw)
    view = _PlaneView(frame, prior, a, b, max(size_m) / 2 + search_m + 0.006)
    if not view.ok or not view.valid.any():
        return None
    # the long side near the prior's, or across it: a near-square face's first estimate (a box
    # whose far half the head camera saw badly) can come out turned by 90 degrees
    found = []
    for quarter in (0, 1):
        half = np.asarray(size_m, float)[:: 1 - 2 * quarter] / 2 / RES_M
        found.append((*_search(view, half, search_m / RES_M), half, quarter))
    centre, turn, _, half, quarter = max(found, key=lambda f: f[2])
    supported, visible = _rate(view, centre[None], np.array([turn]), half)
    if not _accepted(supported[0], visible[0]):
        return None
    per_side = supported[0] / np.maximum(visible[0], 1)
    support = float(supported.sum() / max(visible.sum(), 1))
    residual = float("nan")
    points = 0
    for _ in range(2):  # snap to the edges, fit, and snap again around the fit
        pts, sides = _snap(view, centre, turn, half)
        if len(pts) < SAMPLES_PER_SIDE or len(set(sides % 2)) < 2:
            break
        fitted, fitted_turn, rms = _fit(pts, sides, centre, turn, half)
        if np.hypot(*(fitted - centre)) > SNAP_PX or abs(fitted_turn - turn) > math.radians(3):
            break  # the fit ran off: the grid's pose stands
        centre, turn, residual, points = fitted, fitted_turn, rms, len(pts)
    (position,) = view.to_map(centre[None])
    long_side = turn + quarter * math.pi / 2
    direction = math.cos(long_side) * a + math.sin(long_side) * b
    fixed_yaw = (math.atan2(direction[1], direction[0]) + math.pi / 2) % math.pi - math.pi / 2
    u, v, _ = project(position[None], frame)
    shown = float(visible.sum() / (4 * SAMPLES_PER_SIDE))
    return RectangleFix(position, fixed_yaw, (float(u[0]), float(v[0])), support,
                        tuple(float(s) for s in per_side), shown, residual, points)  # fmt: skip
