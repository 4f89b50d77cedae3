"""What the robot knows of the steel parts it picks two-stage: each one's mass (its weighing's
unit), its height lying on a table (how low the magnet may go) and the single part's area on
the table learnt from trials (seed 000's calibration), read from the shipped file."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

PARTS_FILE = Path(__file__).resolve().parents[2] / "models" / "two_stage" / "parts.yaml"


@dataclass(frozen=True)
class PartModel:
    name: str
    mass_kg: float
    lying_height_m: float
    single_area_m2: float  # the learnt mean
    single_area: dict[str, Any]  # the learnt model as written (its spread and histogram)
    length_m: float = 0.0  # along its axis (a bolt's, head's top to the shank's tip)
    head_h_m: float = 0.0  # a head's height, by which it hangs from the magnet (0: none)
    #: a several-part region's area per part over the single area (learnt, as the area is)
    heap_factor: float = 1.0


@functools.cache
def part_models(path: Path = PARTS_FILE) -> dict[str, PartModel]:
    data = yaml.safe_load(path.read_text())
    return {
        name: PartModel(
            name,
            float(entry["mass_kg"]),
            float(entry["lying_height_m"]),
            float(entry["single_area"]["mean"]),
            entry["single_area"],
            float(entry.get("length_m", 0.0)),
            float(entry.get("head_h_m", 0.0)),
            float(entry["single_area"].get("heap_factor", 1.0)),
        )
        for name, entry in data.items()
    }


def part_model(name: str) -> PartModel:
    models = part_models()
    if name not in models:
        raise KeyError(f"no part model for {name!r} in {PARTS_FILE} (known: {', '.join(models)})")
    return models[name]
