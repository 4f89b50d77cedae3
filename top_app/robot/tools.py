"""The tools the hand can carry: the HSR's own suction cup, seed 001's small nozzle and seed
002's electromagnet.

A mission names its tool (``tool: suction | nozzle``); the simulator loads the hand with that
tool's geometry (its URDF) and seal, and the robot's software plans its seals with the same
figures: a seal needs a flat patch as wide as the tool's lip, and what it holds follows from
the area the lip encloses. One tool per mission: the HSR has no tool changer.

The nozzle is seed 001's answer to pushpins (their 10 mm heads are narrower than the HSR's
18 mm cup): a tube of 7 mm outer diameter whose 4 mm bore takes a pin's 1 mm needle, so a pin
lying head down, needle up, is sealed on the underside of its head around the needle. Its
smaller area holds less (the seed: the small nozzle weakens the airflow).

The electromagnet (seeds 000 and 002: 25 mm across, 50 N at most, its force set per stage)
holds steel by its face instead of a seal: ``kind`` says which the robot commands (suction on
and off, or a force), and what it holds it tells by the wrist's weighing, not by a pressure
sensor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from top_app.robot.description import URDF
from top_app.robot.seal_loads import CUP_HOLD_N, CUP_RIM_RADIUS_M


@dataclass(frozen=True)
class Tool:
    """A vacuum tool's lip (its seal) and the force it holds with at full vacuum; a magnet's
    face and its force at most."""

    name: str
    rim_radius_m: float  # the lip's outer radius: the patch a seal needs (a magnet's face)
    bore_radius_m: float  # the open bore inside the lip (0: a cup, closed to the centre)
    hold_n: float  # the holding force at full vacuum, on a full seal (a magnet: at most)
    urdf: Path  # the robot's model with this tool on the hand
    kind: Literal["vacuum", "magnet"] = "vacuum"

    @property
    def is_magnet(self) -> bool:
        return self.kind == "magnet"

    @property
    def lip_area_m2(self) -> float:
        return math.pi * self.rim_radius_m**2


#: the nozzle's tube, as ``models/robot/build_urdf.py`` builds it
NOZZLE_RIM_RADIUS_M = 0.0035
NOZZLE_BORE_RADIUS_M = 0.002

SUCTION = Tool("suction", CUP_RIM_RADIUS_M, 0.0, CUP_HOLD_N, URDF)
NOZZLE = Tool(
    "nozzle",
    NOZZLE_RIM_RADIUS_M,
    NOZZLE_BORE_RADIUS_M,
    # the same vacuum over the area the lip encloses: 0.45 N, 75 times a pushpin's weight
    CUP_HOLD_N * (NOZZLE_RIM_RADIUS_M / CUP_RIM_RADIUS_M) ** 2,
    URDF.with_name("hsr_like_nozzle.urdf"),
)
#: seed 002's magnet, as ``models/robot/build_urdf.py`` builds it (its face the cup's rim)
MAGNET_FACE_RADIUS_M = 0.0125
MAGNET = Tool(
    "magnet",
    MAGNET_FACE_RADIUS_M,
    0.0,
    50.0,  # seed 002: the maximal retention
    URDF.with_name("hsr_like_magnet.urdf"),
    kind="magnet",
)
TOOLS: dict[str, Tool] = {t.name: t for t in (SUCTION, NOZZLE, MAGNET)}
TOOL_NAMES: tuple[str, ...] = tuple(TOOLS)


def tool(name: str) -> Tool:
    """The tool called ``name`` (a mission's ``tool``)."""
    try:
        return TOOLS[name]
    except KeyError:
        raise ValueError(f"unknown tool {name!r}; the tools are {', '.join(TOOL_NAMES)}") from None
