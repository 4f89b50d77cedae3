"""The checks of seed 002's fixtures (``world.fixtures``): a name of its own, a table it
stands on wholly (its marker's post too), clear of the bins there."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from top_app.missions.fixture_geometry import post_reach_m
from top_app.missions.loader import MissionError
from top_app.missions.schema import BinSpec, FixtureSpec, MissionSpec


def fixture_corners(f: FixtureSpec) -> np.ndarray:
    """The block's footprint with its post, in its table's top frame."""
    length, width, _ = f.block_size()
    lo, hi = -width / 2, width / 2 + post_reach_m()
    local = np.array([[length / 2, hi], [-length / 2, hi], [-length / 2, lo], [length / 2, lo]])
    yaw = math.radians(f.yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + np.array(f.at)


def check_fixtures(spec: MissionSpec, taken: set[str], path: Path) -> None:
    from top_app.missions.checks import bin_corners, overlaps

    tables = {t.name: t for t in spec.world.tables}
    seen = set(taken) | {b.name for b in spec.world.bins}
    bins: list[BinSpec] = list(spec.world.bins)
    for i, f in enumerate(spec.world.fixtures):
        key = f"world.fixtures[{i}]"
        if f.name in seen:
            raise MissionError(path, f"duplicate name {f.name!r}", f"{key}.name")
        seen.add(f.name)
        if f.on not in tables:
            raise MissionError(path, f"a fixture stands on a table, not {f.on!r} (tables: "
                                     f"{', '.join(tables) or 'none'})", f"{key}.on")  # fmt: skip
        outline = fixture_corners(f)
        half = np.array(tables[f.on].size[:2]) / 2
        if (np.abs(outline) > half + 1e-9).any():
            raise MissionError(path, f"the fixture (and its marker's post) at {list(f.at)} does "
                                     f"not stand wholly on {f.on!r} (x within +-{half[0]:.3f}, "
                                     f"y within +-{half[1]:.3f})", f"{key}.at")  # fmt: skip
        for b in bins:
            if b.on == f.on and overlaps(outline, bin_corners(b)):
                raise MissionError(path, f"the fixture overlaps bin {b.name!r}", f"{key}.at")
        if f.hole_m >= f.pitch_m:
            raise MissionError(path, f"holes {f.hole_m} m wide do not fit {f.pitch_m} m apart",
                               f"{key}.hole_m")  # fmt: skip
