"""The map being edited in the menu: a draft that may be incomplete, a MapSpec when saved.

A map file must name a start and at least one viewpoint, but a map built from nothing in the
menu passes through states that are not yet valid maps; the draft holds those, and the robot's
:class:`RobotMap` is rebuilt from it after every change so the next command uses what the user
sees. Saving validates through :class:`MapSpec` and writes the ``maps/`` format, so a saved map
loads again with :func:`top_app.missions.loader.load_map`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydantic import ValidationError

from states.context import RobotMap
from states.context import Waypoint as RobotWaypoint
from top_app.menu.parsing import BadValue
from top_app.missions.schema import MapSpec, Waypoint
from top_app.robot.types import Pose2D

NAME = re.compile(r"^[A-Za-z0-9_\-]+$")


class MapEditError(BadValue):
    """An edit or a save that the map format does not allow; the message says why."""


def robot_waypoint(name: str, wp: Waypoint) -> RobotWaypoint:
    gaze = None if wp.gaze is None else tuple(float(v) for v in wp.gaze)
    return RobotWaypoint(name, Pose2D(wp.x, wp.y, math.radians(wp.yaw_deg)), gaze)


def robot_map_of(spec: MapSpec) -> RobotMap:
    """What the robot is given of a map file (as ``setup.robot_map`` does for a mission)."""
    return MapDraft.from_spec(spec).robot_map()


@dataclass
class MapDraft:
    waypoints: dict[str, Waypoint] = field(default_factory=dict)
    start: str | None = None
    viewpoints: list[str] = field(default_factory=list)
    drop_point: str | None = None
    handover_point: str | None = None
    source: str = "new map"  # where it came from, for INFO

    @staticmethod
    def from_spec(spec: MapSpec, source: str = "mission map") -> MapDraft:
        return MapDraft(
            dict(spec.waypoints),
            spec.start,
            list(spec.viewpoints),
            spec.drop_point,
            spec.handover_point,
            source,
        )

    # -- edits -----------------------------------------------------------------------------------
    def add_waypoint(
        self, name: str, pose: Pose2D, gaze: tuple[float, float, float] | None = None
    ) -> Waypoint:
        """Add (or replace) ``name`` at ``pose``; the first waypoint also becomes the start."""
        check_name(name)
        values = [pose.x, pose.y, pose.yaw, *(gaze or ())]
        if not all(math.isfinite(v) for v in values):
            raise MapEditError(f"waypoint {name!r}: the pose and gaze must be finite numbers")
        wp = Waypoint(
            x=round(pose.x, 4),
            y=round(pose.y, 4),
            yaw_deg=round(math.degrees(pose.yaw), 2),
            gaze=None if gaze is None else tuple(round(float(v), 4) for v in gaze),
        )
        self.waypoints[name] = wp
        if self.start is None:
            self.start = name
        return wp

    def set_viewpoints(self, names: list[str]) -> None:
        if not names:
            raise MapEditError("give at least one viewpoint")
        self._known(*names)
        self.viewpoints = list(names)

    def set_drop_point(self, name: str | None) -> None:
        if name is not None:
            self._known(name)
        self.drop_point = name

    def set_handover_point(self, name: str | None) -> None:
        if name is not None:
            self._known(name)
        self.handover_point = name

    def set_start(self, name: str) -> None:
        self._known(name)
        self.start = name

    def _known(self, *names: str) -> None:
        unknown = [n for n in names if n not in self.waypoints]
        if unknown:
            have = ", ".join(self.waypoints) or "none yet"
            raise MapEditError(f"unknown waypoint(s) {', '.join(unknown)} (waypoints: {have})")

    # -- views -----------------------------------------------------------------------------------
    def robot_map(self) -> RobotMap:
        return RobotMap(
            {n: robot_waypoint(n, wp) for n, wp in self.waypoints.items()},
            tuple(self.viewpoints),
            self.drop_point,
            self.handover_point,
        )

    def summary(self) -> str:
        views = ", ".join(self.viewpoints) or "none"
        return (
            f"{self.source}: {len(self.waypoints)} waypoint(s), start {self.start or '-'}, "
            f"viewpoints {views}, drop point {self.drop_point or '-'}, "
            f"handover point {self.handover_point or '-'}"
        )

    def describe_waypoints(self) -> list[str]:
        lines = []
        for name, wp in self.waypoints.items():
            gaze = "" if wp.gaze is None else f"  gaze {list(wp.gaze)}"
            roles = [
                role
                for role, on in (
                    ("start", name == self.start),
                    ("viewpoint", name in self.viewpoints),
                    ("drop", name == self.drop_point),
                    ("handover", name == self.handover_point),
                )
                if on
            ]
            tag = f"  ({', '.join(roles)})" if roles else ""
            lines.append(f"{name}: x={wp.x:.3f} y={wp.y:.3f} yaw={wp.yaw_deg:.1f} deg{gaze}{tag}")
        return lines

    # -- saving ----------------------------------------------------------------------------------
    def to_spec(self) -> MapSpec:
        """The draft as a valid map, or :class:`MapEditError` naming what is missing."""
        if not self.waypoints:
            raise MapEditError("the map has no waypoints yet")
        if not self.viewpoints:
            raise MapEditError("the map has no viewpoints yet (set the viewpoint order)")
        data = {
            "waypoints": self.waypoints,
            "start": self.start,
            "viewpoints": self.viewpoints,
            "drop_point": self.drop_point,
            "handover_point": self.handover_point,
        }
        try:
            return MapSpec.model_validate(data)
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            raise MapEditError(first["msg"].removeprefix("Value error, ")) from None

    def to_yaml(self) -> str:
        """The ``maps/`` format: one flow mapping per waypoint, as the hand-written maps."""
        data = self.to_spec().model_dump(exclude_none=True)
        for name, wp in data["waypoints"].items():
            if "gaze" in wp:
                wp["gaze"] = list(wp["gaze"])
            data["waypoints"][name] = _Flow(wp)
        text = yaml.dump(data, Dumper=_MapDumper, sort_keys=False, default_flow_style=None)
        return "# a map written by `top menu` (MAP_SETTINGS)\n" + text

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        text = self.to_yaml()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise MapEditError(f"cannot write {path}: {exc.strerror or exc}") from None
        return path


class _Flow(dict):
    """A mapping written on one line."""


class _MapDumper(yaml.SafeDumper):
    pass


_MapDumper.add_representer(
    _Flow, lambda d, data: d.represent_mapping("tag:yaml.org,2002:map", data, flow_style=True)
)


def check_name(name: str) -> str:
    if not NAME.match(name):
        raise MapEditError(
            f"waypoint name {name!r}: use letters, digits, '_' and '-' only (no spaces)"
        )
    return name
