"""Cross-reference checks of a mission: what lies on what, which names exist, what fits.

Pydantic checks each value alone; these check the world as a whole, so an object on a missing
table, an unknown object type, an object hanging off its table or two objects in one place
are reported before anything is simulated.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from top_app.missions.bin_checks import check_bin_task
from top_app.missions.loader import MissionError
from top_app.missions.schema import FLOOR, BinSpec, FillSpec, MissionSpec, ObjectSpec

_EPS = 1e-6


def object_names(spec: MissionSpec) -> list[str]:
    """Each object's name: its ``name`` or ``<type>``, ``<type>_2``, ... in file order."""
    names, counts = [], {}
    for obj in spec.world.objects:
        if obj.name:
            names.append(obj.name)
            continue
        counts[obj.type] = counts.get(obj.type, 0) + 1
        names.append(obj.type if counts[obj.type] == 1 else f"{obj.type}_{counts[obj.type]}")
    return names


def fill_names(spec: MissionSpec) -> list[tuple[str, FillSpec, str]]:
    """(bin, fill entry, name) for every object dropped into a bin, in the order they are
    dropped: ``<bin>_<type>_<k>``, k counting from 1 per bin and type."""
    out = []
    for b in spec.world.bins:
        counts: dict[str, int] = {}
        for fill in b.fill:
            for _ in range(fill.count):
                counts[fill.type] = counts.get(fill.type, 0) + 1
                out.append((b.name, fill, f"{b.name}_{fill.type}_{counts[fill.type]}"))
    return out


def footprint(obj: ObjectSpec, size: tuple[float, float, float]) -> np.ndarray:
    """Corners of the object's footprint in its support's top frame (``at`` placements)."""
    assert obj.at is not None
    yaw = math.radians(obj.yaw_deg or 0.0)
    c, s = math.cos(yaw), math.sin(yaw)
    hx, hy = size[0] / 2, size[1] / 2
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return local @ np.array([[c, s], [-s, c]]) + np.array(obj.at)


def overlaps(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test for two convex quadrilaterals."""
    for poly in (a, b):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() <= pb.min() + _EPS or pb.max() <= pa.min() + _EPS:
                return False
    return True


def check_mission(spec: MissionSpec, path: Path) -> None:

    world = spec.world
    tables = {}
    for i, table in enumerate(world.tables):
        if table.name in tables:
            raise MissionError(
                path, f"duplicate table name {table.name!r}", f"world.tables[{i}].name"
            )
        tables[table.name] = table
    names = object_names(spec)
    by_name: dict[str, int] = {}
    for i, name in enumerate(names):
        if name in by_name or name in tables:
            raise MissionError(path, f"duplicate name {name!r}", f"world.objects[{i}]")
        by_name[name] = i

    sizes = []
    for i, obj in enumerate(world.objects):
        key = f"world.objects[{i}]"
        kind = _kind(obj.type, obj.surface, key, path)
        if obj.side == "back" and "back" not in dict(kind.textures):
            raise MissionError(
                path,
                f"a {obj.type} has no back side to show: 'side: back' applies to "
                f"{', '.join(_two_sided())} only",
                f"{key}.side",
            )
        sizes.append(kind.placed_size_m)
        if obj.on not in tables and obj.on not in by_name:
            raise MissionError(
                path,
                f"{obj.on!r} is neither a table nor an object "
                f"(tables: {', '.join(tables) or 'none'}; objects: "
                f"{', '.join(names)})",
                f"{key}.on",
            )
        if obj.on == names[i]:
            raise MissionError(path, "an object cannot lie on itself", f"{key}.on")

    _check_support_chains(spec, names, path)
    _check_fit(spec, names, sizes, tables, path)
    _check_bins(spec, set(names) | set(tables), tables, path)
    from top_app.missions.fixture_checks import check_fixtures

    check_fixtures(spec, set(names) | set(tables), path)
    _check_people_and_tasks(spec, names, path)


def _two_sided() -> list[str]:
    """The object types whose back is drawn apart from their front (``side: back``)."""
    from top_app.sim.object_catalog import CATALOG

    return [name for name, kind in CATALOG.items() if "back" in dict(kind.textures)]


def _kind(type_name: str, surface: str | None, key: str, path: Path):
    """The catalog's object type of ``type_name`` (``key``: where the mission names it); a
    surface is a coin's only."""
    from top_app.sim.object_catalog import SURFACES, object_type

    try:
        kind = object_type(type_name)
    except KeyError as exc:
        raise MissionError(path, str(exc.args[0]), f"{key}.type") from None
    if surface is not None and kind.name not in SURFACES:  # the pushpin is a cylinder too
        raise MissionError(
            path, f"'surface' applies to coins only, not {type_name!r}", f"{key}.surface"
        )
    return kind


def _check_support_chains(spec: MissionSpec, names: list[str], path: Path) -> None:
    index = {n: i for i, n in enumerate(names)}
    for i, obj in enumerate(spec.world.objects):
        seen, on = {names[i]}, obj.on
        while on in index:
            if on in seen:
                raise MissionError(
                    path,
                    f"objects support each other in a loop through {on!r}",
                    f"world.objects[{i}].on",
                )
            seen.add(on)
            on = spec.world.objects[index[on]].on


def _check_fit(spec, names, sizes, tables, path) -> None:
    index = {n: i for i, n in enumerate(names)}
    placed: dict[str, list[tuple[int, np.ndarray]]] = {}
    for i, obj in enumerate(spec.world.objects):
        key = f"world.objects[{i}]"
        if obj.on in tables:
            length, width = tables[obj.on].size[0], tables[obj.on].size[1]
        else:
            base = sizes[index[obj.on]]
            length, width = base[0], base[1]
        half = np.array([length / 2, width / 2])
        if obj.region is not None:
            lo, hi = np.array(obj.region[0]), np.array(obj.region[1])
            if (lo < -half - _EPS).any() or (hi > half + _EPS).any():
                raise MissionError(
                    path,
                    f"region {[list(c) for c in obj.region]} reaches "
                    f"beyond the top of {obj.on!r} (x within +-{half[0]:.3f}, "
                    f"y within +-{half[1]:.3f})",
                    f"{key}.region",
                )
            continue
        corners = footprint(obj, sizes[i])
        if (np.abs(np.array(obj.at)) > half - _EPS).any():  # an overhang is fine, a fall is not
            raise MissionError(
                path,
                f"at {list(obj.at)} the {obj.type}'s centre is not over the top of "
                f"{obj.on!r} ({length:.3f} x {width:.3f} m: x within +-{half[0]:.3f}, "
                f"y within +-{half[1]:.3f}); it would fall",
                f"{key}.at",
            )
        for j, other in placed.get(obj.on, []):
            if overlaps(corners, other):
                raise MissionError(
                    path,
                    f"the {obj.type} overlaps {names[j]!r} on "
                    f"{obj.on!r}; stack it with on: {names[j]}",
                    f"{key}.at",
                )
        placed.setdefault(obj.on, []).append((i, corners))


def bin_corners(b: BinSpec) -> np.ndarray:
    """The bin's outer footprint in its support's top frame."""
    ox, oy, _ = b.outer_size()
    yaw = math.radians(b.yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[ox, oy], [-ox, oy], [-ox, -oy], [ox, -oy]]) / 2
    return local @ np.array([[c, s], [-s, c]]) + np.array(b.at)


def _check_bins(spec: MissionSpec, taken: set[str], tables: dict, path: Path) -> None:
    """Names unique, the support a table (or the floor) the bin stands on wholly, bins apart,
    and every fill type known and small enough to lie flat inside its bin."""

    corners: dict[str, list[tuple[str, np.ndarray]]] = {}
    seen = set(taken)
    for i, b in enumerate(spec.world.bins):
        key = f"world.bins[{i}]"
        if b.name in seen or b.name == FLOOR:
            raise MissionError(path, f"duplicate name {b.name!r}", f"{key}.name")
        seen.add(b.name)
        if b.on != FLOOR and b.on not in tables:
            raise MissionError(
                path,
                f"a bin stands on the floor or a table, not {b.on!r} "
                f"(tables: {', '.join(tables) or 'none'})",
                f"{key}.on",
            )
        outline = bin_corners(b)
        if b.on in tables:
            half = np.array(tables[b.on].size[:2]) / 2
            if (np.abs(outline) > half + _EPS).any():
                raise MissionError(
                    path,
                    f"the bin ({b.outer_size()[0]:.3f} x {b.outer_size()[1]:.3f} m outside) at "
                    f"{list(b.at)} does not stand wholly on {b.on!r} (x within +-{half[0]:.3f}, "
                    f"y within +-{half[1]:.3f})",
                    f"{key}.at",
                )
        for other, theirs in corners.get(b.on, []):
            if overlaps(outline, theirs):
                raise MissionError(path, f"the bin overlaps bin {other!r}", f"{key}.at")
        corners.setdefault(b.on, []).append((b.name, outline))
        for j, fill in enumerate(b.fill):
            fkey = f"{key}.fill[{j}]"
            kind = _kind(fill.type, fill.surface, fkey, path)
            if sorted(kind.size_m[:2])[-1] > min(b.inner_size[:2]):
                raise MissionError(
                    path,
                    f"a {fill.type} ({kind.size_m[0]:.3f} x {kind.size_m[1]:.3f} m) does not fit "
                    f"in the bin ({b.inner_size[0]:.3f} x {b.inner_size[1]:.3f} m inside)",
                    f"{fkey}.type",
                )
    names = [name for _, _, name in fill_names(spec)]
    for name in names:
        if name in taken:
            raise MissionError(
                path,
                f"{name!r} names an object already and an object the bin is filled with",
                "world.bins",
            )


def _check_people_and_tasks(spec: MissionSpec, names: list[str], path: Path) -> None:
    person = spec.world.person
    if person is not None and isinstance(person.at, str) and person.at not in spec.map.waypoints:
        raise MissionError(
            path,
            f"unknown waypoint {person.at!r} (waypoints: {', '.join(sorted(spec.map.waypoints))})",
            "world.person.at",
        )
    types = {o.type for o in spec.world.objects}
    for i, task in enumerate(spec.tasks):
        if task.pick_from is not None:
            check_bin_task(spec, task, f"tasks[{i}]", path)
            continue
        target = task.pick or task.find
        verb = "pick" if task.pick else "find"
        if target not in types and target not in names:
            raise MissionError(
                path,
                f"no object {target!r} in the world (objects: {', '.join(names) or 'none'})",
                f"tasks[{i}].{verb}",
            )
        if task.then == "lay_down" and spec.world.storage_box is None:
            raise MissionError(path, "then: lay_down needs world.storage_box", f"tasks[{i}].then")
        if task.then == "lay_down" and spec.map.drop_point is None:
            raise MissionError(path, "then: lay_down needs map.drop_point", f"tasks[{i}].then")
        if task.then == "handover" and spec.map.handover_point is None:
            raise MissionError(path, "then: handover needs map.handover_point", f"tasks[{i}].then")
        holding = [k for k, t in enumerate(spec.tasks[:i]) if t.pick and t.then == "hold"]
        if task.pick and holding:
            raise MissionError(
                path,
                f"tasks[{holding[0]}] ends holding its {spec.tasks[holding[0]].pick} on the "
                f"cup, so the cup is taken for this pick (only the last pick may hold)",
                f"tasks[{i}].pick",
            )


#: a marker turned further than this from the drop point is not read from there
MARKER_VIEW_DEG = 60.0


def warnings(spec: MissionSpec) -> list[str]:
    """What a mission allows but a user should know: a storage box whose marker faces away
    from the drop point (the robot then finds the box by its shape or walks round it)."""
    out = []
    box, m = spec.world.storage_box, spec.map
    if box is not None and m.drop_point is not None:
        wp = m.waypoints[m.drop_point]
        angle = _turned_away((box.x, box.y), box.yaw_deg, (wp.x, wp.y))
        if angle is not None:
            out.append(
                f"world.storage_box: its marker {box.marker_id} faces {angle:.0f} degrees "
                f"away from the drop point {m.drop_point!r} (more than "
                f"{MARKER_VIEW_DEG:.0f}): the robot will not read it from there, and "
                "will find the box by its shape or walk round it"
            )
    bins = {b.name: (i, b) for i, b in enumerate(spec.world.bins)}
    tables = {t.name: t for t in spec.world.tables}
    for task in spec.tasks:
        if task.pick_from is None or task.pick_from not in bins:
            continue
        i, b = bins[task.pick_from]
        xy, yaw = np.array(b.at, float), b.yaw_deg
        if b.on in tables:  # the bin's place and heading in the map frame
            t = tables[b.on]
            c, s_ = math.cos(math.radians(t.yaw_deg)), math.sin(math.radians(t.yaw_deg))
            xy = np.array([t.x, t.y]) + np.array([[c, -s_], [s_, c]]) @ xy
            yaw += t.yaw_deg
        wp = m.waypoints[task.stand_at]
        angle = _turned_away(tuple(xy), yaw, (wp.x, wp.y))
        if angle is not None:
            out.append(
                f"world.bins[{i}]: the marker {b.marker_id} of {b.name!r} faces {angle:.0f} "
                f"degrees away from {task.stand_at!r}, where the robot looks into it (more "
                f"than {MARKER_VIEW_DEG:.0f}): it will look for the bin by its shape"
            )
    return out


def _turned_away(at: tuple[float, float], yaw_deg: float, seen_from: tuple[float, float]):
    """How far a box's front (-x) wall, where its marker is, faces away from ``seen_from``
    (degrees) where that is more than ``MARKER_VIEW_DEG``; else None."""
    yaw = math.radians(yaw_deg)
    facing = np.array([-math.cos(yaw), -math.sin(yaw)])  # the front wall's outward normal
    to_seen = np.array(seen_from, float) - np.array(at, float)
    if np.linalg.norm(to_seen) < 1e-6:
        return None
    cos = float(facing @ to_seen / np.linalg.norm(to_seen))
    angle = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
    return angle if angle > MARKER_VIEW_DEG else None
