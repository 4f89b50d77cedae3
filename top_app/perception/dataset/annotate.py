"""Instance labels from the renderer's segmentation: masks, visibility, occluders and tags.

Why a second render per target: a visible fraction needs the pixel count the target would
cover with nothing in front of it. The target alone is moved to an empty spot together with
the camera and rendered in a crop around its silhouette, on the same pixel grid as the full
image, so the count is exact and costs about a millisecond.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from top_app.perception.dataset import geometry
from top_app.perception.dataset.renderer import Rendered, SceneRenderer
from top_app.perception.dataset.spec import SceneSpec

MIN_PIXELS = 15  # fewer visible pixels: not a positive (iscrowd=1, ignored in evaluation)
MIN_VISIBLE_FRACTION = 0.15
OCCLUDED_TAG_BELOW = 0.7  # "occlusion": a labelled target at most 70 % visible
FAR_M = 1.0
LOOKALIKE_M = 0.25  # a card and a box this close: the thesis's box-or-card confusion
TILTED_DEG = 1.0


@dataclass
class Instance:
    """One target's label: its visible mask and the extra keys of its annotation."""

    kind: str
    mask: np.ndarray
    ignore: bool
    extra: dict = field(default_factory=dict)


def _union(a: tuple[int, int, int, int] | None, mask: np.ndarray) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(mask)
    b = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
    if a is None:
        return b
    return min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])


def label(
    spec: SceneSpec, rendered: Rendered, renderer: SceneRenderer
) -> tuple[list[Instance], int]:
    """Instances of every target with at least one visible pixel, and how many had none."""
    cam = spec.camera
    kind_of = {uid: b.kind for uid, b in zip(rendered.ids, spec.bodies, strict=True)}
    instances: list[Instance] = []
    hidden = 0
    for i, (body, uid) in enumerate(zip(spec.bodies, rendered.ids, strict=True)):
        if not body.is_target:
            continue
        mask = rendered.seg == uid
        visible = int(mask.sum())
        if visible == 0:
            hidden += 1
            continue
        roi = _union(geometry.silhouette_bbox(body, cam, pad=3), mask)
        x0, y0, x1, y1 = roi
        solo = renderer.solo_mask(uid, body, cam, roi)
        unoccluded = max(int(solo.sum()), visible)
        fraction = visible / unoccluded
        hiders = rendered.seg[y0:y1, x0:x1][solo & ~mask[y0:y1, x0:x1]]
        ids, counts = np.unique(hiders, return_counts=True)
        share: dict[str, int] = {}
        for hid, n in zip(ids.tolist(), counts.tolist(), strict=True):
            name = kind_of.get(hid, "scene")
            share[name] = share.get(name, 0) + n
        on_top = {b.kind for b in spec.bodies if b.on == i}
        occluded_by = sorted(k for k, n in share.items() if n >= 0.02 * unoccluded)
        distance = float(np.linalg.norm(np.subtract(body.position, cam.position)))
        ignore = visible < MIN_PIXELS or fraction < MIN_VISIBLE_FRACTION
        extra = {
            "visible_fraction": round(fraction, 4),
            "visible_pixels": visible,
            "unoccluded_pixels": unoccluded,
            "distance_m": round(distance, 4),
            "stacked": body.on != "table",
            "side": body.side,
            "surface": body.surface,
            "occluded_by": occluded_by,
            "covered_only_by_stack": bool(occluded_by) and set(occluded_by) <= on_top,
            "position": [round(c, 5) for c in body.position],
            "ignore_reason": None
            if not ignore
            else ("tiny" if visible < MIN_PIXELS else "mostly_hidden"),
        }
        instances.append(Instance(body.kind, mask, ignore, extra))
    return instances, hidden


def tags(spec: SceneSpec, instances: list[Instance], rendered: Rendered) -> list[str]:
    """The hard cases an image really shows, measured on its labels (not on the plan)."""
    pos = [i for i in instances if not i.ignore]
    out: list[str] = []
    if any(
        i.extra["visible_fraction"] <= OCCLUDED_TAG_BELOW and not i.extra["covered_only_by_stack"]
        for i in pos
    ):
        out.append("occlusion")
    if any(i.extra["stacked"] for i in pos):
        out.append("stacked")
    cards = [
        np.array(i.extra["position"]) for i in pos if i.kind == "card" and not i.extra["stacked"]
    ]
    boxes = [np.array(i.extra["position"]) for i in pos if i.kind == "box"]
    if any(np.linalg.norm(c - b) < LOOKALIKE_M for c in cards for b in boxes):
        out.append("lookalike")
    if any(i.extra["distance_m"] > FAR_M for i in pos):
        out.append("far")
    if abs(spec.table.tilt_deg) > TILTED_DEG:
        out.append("tilted")
    if any(i.kind == "coin" for i in pos):
        out.append("coin")
    decoys = [uid for uid, b in zip(rendered.ids, spec.bodies, strict=True) if b.role == "decoy"]
    if decoys and np.isin(rendered.seg, decoys).sum() >= MIN_PIXELS:
        out.append("decoy")
    return out
