"""Seed 000's work table from drawn top-down pictures: released steel nuts' regions and counts.

A light, faintly grained table is drawn once (the picture before the release) and again with
hex nuts on it (after), each picture with its own camera noise. A nut is a grey hexagon with
its bore showing the table and a specular patch as bright as the table, which the threshold
alone misses: the halation the seed closes and fills.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import cv2
import numpy as np
import pytest

from top_app.perception.work_table.counting import (
    SingleAreaModel,
    estimate_counts,
    single_part_areas,
)
from top_app.perception.work_table.regions import Region, table_mask, table_regions
from top_app.robot.part_models import part_model

H, W = 240, 320
R = 14.0  # the nut's circumradius (px)
METAL = np.array([112, 114, 120], dtype=np.float32)
GLARE = np.array([248, 248, 248], dtype=np.float32)  # within the threshold of the table
SHIFT = 4  # fillPoly's fractional bits: nuts at sub-pixel centres


def table(seed: int = 0) -> np.ndarray:
    """A light grey table with faint streaks (float, no camera noise yet)."""
    rng = np.random.default_rng(seed)
    g = cv2.GaussianBlur(rng.normal(0, 8, (H, W)).astype(np.float32), (0, 0), 9.0, 1.5)
    return np.stack([226 + g, 223 + g, 216 + g], -1)


def hexagon(mask: np.ndarray, centre: tuple[float, float], angle_deg: float) -> None:
    """Draw a filled hexagon of circumradius R into ``mask`` (uint8)."""
    a = math.radians(angle_deg) + np.arange(6) * math.pi / 3
    pts = np.stack([centre[0] + R * np.cos(a), centre[1] + R * np.sin(a)], 1)
    cv2.fillPoly(mask, [np.round(pts * (1 << SHIFT)).astype(np.int32)], 1, cv2.LINE_8, SHIFT)


def drawn_area(x: float, y: float, angle: float) -> int:
    """The pixels the hexagon covers as drawn (about 550: its outline's pixels count whole)."""
    mask = np.zeros((H, W), np.uint8)
    hexagon(mask, (x, y), angle)
    return int(mask.sum())


def picture(
    nuts: list[tuple[float, float, float]],
    *,
    seed: int = 0,
    band: bool = False,
    speck: tuple[int, int] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(before, after) uint8 RGB of the table and of ``nuts`` = (x, y, angle_deg) on it;
    ``band`` adds a 3 px glare streak across every nut, through its bore."""
    base = table()
    body = np.zeros((H, W), np.uint8)
    bore = np.zeros((H, W), np.uint8)
    glare = np.zeros((H, W), np.uint8)
    for x, y, angle in nuts:
        hexagon(body, (x, y), angle)
        cv2.circle(bore, (round(x), round(y)), 5, 1, -1)
        t = math.radians(angle + 30)  # a patch between the bore and a flat
        px, py = x + 8.5 * math.cos(t), y + 8.5 * math.sin(t)
        cv2.ellipse(glare, (round(px), round(py)), (3, 2), angle + 120, 0, 360, 1, -1)
        if band:
            cv2.rectangle(
                glare, (round(x - R - 1), round(y) - 1), (round(x + R + 1), round(y) + 1), 1, -1
            )
    after = base.copy()
    metal = (body == 1) & (bore == 0)
    after[metal] = METAL
    after[metal & (glare == 1)] = GLARE
    if speck is not None:
        after[speck[1] : speck[1] + 3, speck[0] : speck[0] + 3] = METAL
    rng = np.random.default_rng(seed + 1000)
    noisy = [
        np.clip(im + rng.normal(0, 2.0, im.shape), 0, 255).astype(np.uint8) for im in (base, after)
    ]
    return noisy[0], noisy[1]


def nearest(regions: list[Region], x: float, y: float) -> Region:
    return min(regions, key=lambda r: math.dist(r.centroid_px, (x, y)))


SINGLES = [(60.0, 60.0, 0.0), (250.3, 50.7, 17.0), (80.6, 190.2, 41.0)]
PAIR = [(170.0, 120.0, 0.0), (194.0, 121.5, 12.0)]  # touching: flat to flat, a little turned
CLUSTER = [(250.0, 185.0, 5.0), (274.0, 186.0, 35.0), (262.0, 206.0, 20.0)]


@pytest.fixture(scope="module")
def model() -> SingleAreaModel:
    """Learnt from one nut laid at twelve rotations and as many places, as the seed does by hand."""
    rng = np.random.default_rng(7)
    pairs = [
        picture([(rng.uniform(40, 280), rng.uniform(40, 200), angle)], seed=i)
        for i, angle in enumerate(range(0, 60, 5))
    ]
    return SingleAreaModel.from_samples(single_part_areas(pairs))


def test_a_lone_shiny_nut_is_one_whole_region_despite_its_glare_and_bore():
    before, after = picture([(150.4, 110.6, 23.0)])
    (r,) = table_regions(before, after)
    # bore and glare patch filled
    assert r.area_px == pytest.approx(drawn_area(150.4, 110.6, 23.0), rel=0.02)
    assert math.dist(r.centroid_px, (150.4, 110.6)) < 0.7
    _, _, w, h = r.bbox
    assert 26 <= w <= 30 and 24 <= h <= 30
    assert r.full_mask((H, W))[110, 150]  # the bore counts
    assert r.pixels().shape == (r.area_px, 2)
    assert set(r.summary()) == {"label", "area_px", "centroid_px", "bbox"}
    json.dumps(r.summary())
    # the threshold alone leaves the bore and the glare out
    raw = table_mask(before, after, close_px=0, fill=False)
    assert raw.sum() < 0.85 * r.area_px


def test_closing_bridges_a_glare_streak_that_cuts_a_nut_in_two():
    before, after = picture([(160.0, 120.0, 0.0)], band=True)
    assert len(table_regions(before, after, close_px=0)) == 2
    (r,) = table_regions(before, after)
    assert r.area_px == pytest.approx(drawn_area(160.0, 120.0, 0.0), rel=0.05)  # tips blunted


def test_the_model_learns_a_single_nuts_area_over_rotations(model):
    assert model.n_samples == 12
    drawn = np.mean([drawn_area(160.0, 120.0, a) for a in range(0, 60, 5)])
    assert model.mean == pytest.approx(drawn, rel=0.02)
    assert model.std < 0.03 * model.mean
    assert sum(model.histogram_counts) == 12
    assert len(model.histogram_edges) == len(model.histogram_counts) + 1


def test_separated_touching_and_clustered_nuts_are_counted(model):
    before, after = picture(SINGLES + PAIR + CLUSTER, seed=3, speck=(20, 220))
    regions = table_regions(before, after)
    assert len(regions) == 5  # the speck is dropped
    assert [r.label for r in regions] == list(range(5))
    counts = dict(zip([r.label for r in regions], estimate_counts(regions, model), strict=True))
    for x, y, _ in SINGLES:
        r = nearest(regions, x, y)
        assert counts[r.label] == 1
        assert math.dist(r.centroid_px, (x, y)) < 0.7
    pair = nearest(regions, *np.mean([p[:2] for p in PAIR], 0))
    cluster = nearest(regions, *np.mean([p[:2] for p in CLUSTER], 0))
    assert counts[pair.label] == 2
    assert counts[cluster.label] == 3
    assert model.ratio(cluster.area_px) == pytest.approx(3.0, abs=0.25)
    assert sum(counts.values()) == 8


def test_nothing_released_gives_no_regions_and_inputs_are_checked():
    before, after = picture([])
    assert table_regions(before, after) == []
    rgba = np.dstack([after, np.full((H, W), 255, np.uint8)])
    b2, a2 = picture([(100.0, 100.0, 0.0)])
    assert len(table_regions(np.dstack([b2, rgba[..., 3]]), np.dstack([a2, rgba[..., 3]]))) == 1
    with pytest.raises(ValueError, match="differ in shape"):
        table_regions(before, after[:-1])
    with pytest.raises(ValueError, match="uint8"):
        table_regions(before.astype(float), after)


def test_single_part_areas_refuses_a_pair_without_exactly_one_region():
    pairs = [picture([(100.0, 100.0, 0.0)]), picture([(60.0, 60.0, 0.0), (200.0, 150.0, 9.0)])]
    with pytest.raises(ValueError, match="pair 1 shows 2 regions"):
        single_part_areas(pairs)


@pytest.mark.parametrize(
    "bad", [[], [float("nan")], [500.0, 0.0], [500.0, -3.0], [float("inf")], [[500.0, 510.0]]]
)
def test_the_model_rejects_bad_samples(bad):
    with pytest.raises(ValueError):
        SingleAreaModel.from_samples(bad)


def test_the_model_counts_by_rounding_and_survives_a_round_trip(model):
    m = SingleAreaModel.from_samples([500.0, 520.0, 480.0])
    assert m.mean == 500.0
    assert [m.count(a) for a in (0, 100, 249, 250, 749, 750, 1500)] == [1, 1, 1, 1, 1, 2, 3]
    with pytest.raises(ValueError):
        m.count(float("nan"))
    text = json.dumps(model.to_dict())
    assert SingleAreaModel.from_dict(json.loads(text)) == model
    with pytest.raises(ValueError, match="missing key"):
        SingleAreaModel.from_dict({"mean": 500.0})
    with pytest.raises(ValueError):
        SingleAreaModel.from_dict({**m.to_dict(), "mean": -1.0})


def test_a_heap_is_counted_by_its_area_per_part_and_a_single_part_as_before():
    """Touching parts fill the gaps between them: with a heap factor of 1.2, five parts'
    region of 6 single areas is five, not six; under 1.5 single areas a region is one part,
    over it at least two; an old model without the factor reads as 1."""
    plain = SingleAreaModel.from_samples([500.0])
    heaps = replace(plain, heap_factor=1.2)
    assert [heaps.count(a) for a in (400, 740, 760, 1250, 1550, 3000)] == [1, 1, 2, 2, 3, 5]
    assert [plain.count(a) for a in (740, 760, 1250, 3000)] == [1, 2, 3, 6]
    back = SingleAreaModel.from_dict(json.loads(json.dumps(heaps.to_dict())))
    assert back == heaps
    old = {k: v for k, v in plain.to_dict().items() if k != "heap_factor"}
    assert SingleAreaModel.from_dict(old).heap_factor == 1.0
    with pytest.raises(ValueError, match="heap factor"):
        replace(plain, heap_factor=0.8)


def test_the_shipped_parts_know_their_heap_factors():
    """Learnt by `top calibrate-parts` from drops of 2 to 8 parts: bolts cross and fill the
    gaps between them (each takes more than its single area in a heap), nuts hardly."""
    bolt, nut = part_model("bolt"), part_model("nut")
    assert 1.1 < bolt.heap_factor < 1.4
    assert 1.0 <= nut.heap_factor < bolt.heap_factor
