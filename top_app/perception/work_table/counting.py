"""How many parts a region holds, from its area over a single part's (seed 000, section 3.4).

Before picking, single parts are laid on the table in several poses and each one's region area
is measured the way ``regions`` measures a released pile; their mean is the single part's
area. A region then holds ``max(1, round(area / mean))`` parts. The samples' histogram is kept
for the report (the seed's Fig. 8): a wide one warns that a part projects onto the table in
more than one shape, and then counts of several-part regions are unreliable (insight 3).

Parts that touch or cross fill the gaps between them once the mask is closed and its holes
filled, so a region of several parts is larger than their single areas added up: M5 bolts in
heaps took 1.2 to 1.5 times as much each, and every heap of five and more was counted one or
two too many. ``heap_factor`` (each several-part region's area over its parts' single areas,
learnt from drops of several parts as the single area is from drops of one) divides the
ratio of a region that is plainly more than one part (``SEVERAL_FROM`` single areas or more).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from top_app.perception.work_table.regions import Region, table_regions

#: the histogram's bins when ``from_samples`` is not told
HISTOGRAM_BINS = 10
#: a region of this many single areas or more holds several parts (under it, one)
SEVERAL_FROM = 1.5


@dataclass(frozen=True)
class SingleAreaModel:
    """A single part's area learnt from samples: mean, spread and their histogram, in
    ``unit`` (``px`` for a fixed camera's picture, ``m2`` on the table: what the robot keeps,
    so one model serves every scan height)."""

    mean: float
    std: float  # population standard deviation (0 for one sample)
    n_samples: int
    histogram_edges: tuple[float, ...]  # numpy.histogram's bin edges, len(counts) + 1
    histogram_counts: tuple[int, ...]
    unit: str = "px"
    #: a several-part region's area per part over the single area (1: parts add up exactly)
    heap_factor: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mean) and self.mean > 0):
            raise ValueError(f"single-part mean area must be finite and > 0, got {self.mean}")
        if not (math.isfinite(self.std) and self.std >= 0):
            raise ValueError(f"single-part area std must be finite and >= 0, got {self.std}")
        if not (math.isfinite(self.heap_factor) and self.heap_factor >= 1.0):
            raise ValueError(f"heap factor must be finite and >= 1, got {self.heap_factor}")
        if self.n_samples < 1:
            raise ValueError(f"n_samples must be >= 1, got {self.n_samples}")
        if len(self.histogram_edges) != len(self.histogram_counts) + 1:
            raise ValueError(
                f"histogram has {len(self.histogram_edges)} edges for "
                f"{len(self.histogram_counts)} counts; expected one edge more than counts"
            )

    @classmethod
    def from_samples(
        cls, areas: Iterable[float], *, bins: int = HISTOGRAM_BINS, unit: str = "px"
    ) -> SingleAreaModel:
        """Learn from single-part areas (px); ValueError on none, or on a NaN, infinite or
        non-positive one (a lost part or a failed segmentation, not an area)."""
        a = np.asarray(list(areas), dtype=float)
        if a.ndim != 1 or a.size == 0:
            raise ValueError("need at least one single-part area sample (a flat list of px)")
        bad = ~np.isfinite(a) | (a <= 0)
        if bad.any():
            raise ValueError(
                "single-part areas must be finite and > 0; bad samples at "
                f"{np.flatnonzero(bad).tolist()}: {a[bad].tolist()}"
            )
        counts, edges = np.histogram(a, bins=bins)
        return cls(
            mean=float(a.mean()),
            std=float(a.std()),
            n_samples=int(a.size),
            histogram_edges=tuple(float(e) for e in edges),
            histogram_counts=tuple(int(c) for c in counts),
            unit=unit,
        )

    def ratio(self, area: float) -> float:
        """The area in single parts, unrounded: far from a whole number, the count is doubtful."""
        if not (math.isfinite(area) and area >= 0):
            raise ValueError(f"region area must be finite and >= 0, got {area}")
        return area / self.mean

    def count(self, area: float) -> int:
        """Parts in a region of ``area``: the seed's rounding, at least one (a region is
        there because something is); halves round up, not to even. A region of several
        parts is counted by its ratio over ``heap_factor``, and at least two."""
        ratio = self.ratio(area)
        if ratio < SEVERAL_FROM:
            return 1
        return max(2, math.floor(ratio / self.heap_factor + 0.5))

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers, for YAML or JSON."""
        return {
            "mean": self.mean,
            "std": self.std,
            "n_samples": self.n_samples,
            "unit": self.unit,
            "heap_factor": self.heap_factor,
            "histogram": {
                "edges": list(self.histogram_edges),
                "counts": list(self.histogram_counts),
            },
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SingleAreaModel:
        """The model ``to_dict`` wrote; ValueError naming the missing or bad key."""
        try:
            hist = data["histogram"]
            return cls(
                mean=float(data["mean"]),
                std=float(data["std"]),
                n_samples=int(data["n_samples"]),
                histogram_edges=tuple(float(e) for e in hist["edges"]),
                histogram_counts=tuple(int(c) for c in hist["counts"]),
                unit=str(data.get("unit", "px")),
                heap_factor=float(data.get("heap_factor", 1.0)),
            )
        except KeyError as e:
            raise ValueError(f"single-area model is missing key {e}") from None
        except (TypeError, ValueError) as e:
            raise ValueError(f"bad single-area model: {e}") from None


def estimate_counts(regions: Sequence[Region], model: SingleAreaModel) -> list[int]:
    """Each region's part count, in the regions' order."""
    return [model.count(r.area_px) for r in regions]


def single_part_areas(
    pairs: Iterable[tuple[np.ndarray, np.ndarray]], **region_options: Any
) -> list[float]:
    """The area of the one part in each (before, after) pair, measured by ``table_regions``
    with ``region_options``; ValueError naming the pair that does not show exactly one region
    (a speck or a split part would teach a wrong area)."""
    areas: list[float] = []
    for i, (before, after) in enumerate(pairs):
        found = table_regions(before, after, **region_options)
        if len(found) != 1:
            raise ValueError(f"single-part pair {i} shows {len(found)} regions, not 1")
        areas.append(float(found[0].area_px))
    return areas
