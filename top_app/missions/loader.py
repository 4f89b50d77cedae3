"""Load mission and map files; every error names the file, the key and the value.

YAML is parsed with a loader that rejects duplicate keys (plain ``safe_load`` silently keeps
the last one), pydantic checks types and ranges, and :mod:`top_app.missions.checks` checks what
refers to what (objects on tables, waypoints, tasks).
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from top_app.missions.errors import MissionError
from top_app.missions.schema import MapSpec, MissionSpec

__all__ = ["MAX_FILE_BYTES", "Mission", "MissionError", "load_map", "load_mission", "load_yaml"]


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate mapping keys and reads booleans as YAML 1.2 does.

    YAML 1.1 reads ``on``, ``off``, ``yes`` and ``no`` as booleans, which would turn the
    schema's ``on: desk`` into ``True: desk``; here only true and false are booleans.
    """


_StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)


def _mapping_without_duplicates(loader: _StrictLoader, node: yaml.MappingNode) -> dict:
    seen: dict[Any, yaml.Node] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node)
        if key in seen:
            mark = key_node.start_mark
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"duplicate key {key!r} (first at line {seen[key].start_mark.line + 1})",
                mark,
            )
        seen[key] = key_node
    return loader.construct_mapping(node)


_StrictLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates
)


#: mission and map files larger than this are refused unread: a thousand tasks take 50 kB
MAX_FILE_BYTES = 2_000_000


def read_text(path: Path) -> str:
    """The file's text; MissionError (naming the file) for anything that is not a readable
    UTF-8 text file of at most MAX_FILE_BYTES: missing, a folder, a symlink loop, unreadable,
    too large, binary or another encoding."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise MissionError(path, "file not found") from None
    except (OSError, ValueError) as exc:  # a symlink loop, a name too long, a NUL in the name
        raise MissionError(
            path, f"cannot read it: {getattr(exc, 'strerror', None) or exc}"
        ) from None
    if not stat.S_ISREG(info.st_mode):
        raise MissionError(
            path, "not a file" if not stat.S_ISDIR(info.st_mode) else "a folder, not a file"
        )
    if info.st_size > MAX_FILE_BYTES:
        raise MissionError(
            path,
            f"{info.st_size / 1e6:.1f} MB, over the {MAX_FILE_BYTES / 1e6:.0f} MB limit "
            "of a mission or map file",
        )
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MissionError(path, f"cannot read it: {exc.strerror or exc}") from None
    if b"\0" in data:
        raise MissionError(path, "binary data, not a YAML text file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MissionError(
            path, f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start}"
        ) from None


def load_yaml(path: Path) -> Any:
    text = read_text(path)
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise MissionError(path, f"malformed YAML: {where}{problem}") from None
    except RecursionError:  # deeply nested brackets
        raise MissionError(path, "malformed YAML: nested too deeply") from None


def _loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _model_at(model: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The pydantic model class that owns the last key of ``loc``, to list its allowed keys."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int) or not (
            isinstance(current, type) and issubclass(current, BaseModel)
        ):
            continue
        field = current.model_fields.get(part)
        if field is None:
            return None
        current = _unwrap(field.annotation)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _unwrap(annotation: Any) -> Any:
    for arg in getattr(annotation, "__args__", ()) or ():
        inner = _unwrap(arg)
        if isinstance(inner, type) and issubclass(inner, BaseModel):
            return inner
    return annotation


def _format(error: dict[str, Any], model: type[BaseModel]) -> tuple[str, str]:
    loc = tuple(error["loc"])
    key = _loc(loc)
    if error["type"] == "extra_forbidden":
        owner = _model_at(model, loc)
        allowed = sorted(f.alias or n for n, f in owner.model_fields.items()) if owner else []
        hint = f" (allowed: {', '.join(allowed)})" if allowed else ""
        return key, f"unknown key {loc[-1]!r}{hint}"
    msg = error["msg"].removeprefix("Value error, ")
    value = error.get("input")
    if error["type"] in ("value_error", "missing") or isinstance(value, dict):
        return key, msg
    shown = repr(value)
    return key, f"{msg} (got {shown if len(shown) <= 80 else shown[:77] + '...'})"


def validate(data: Any, model: type[BaseModel], path: Path, prefix: tuple[Any, ...] = ()) -> Any:
    """Validate ``data`` against ``model``; raise MissionError for the first problem."""
    if not isinstance(data, dict):
        raise MissionError(path, f"expected a mapping at the top level, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        key, message = _format(errors[0], model)
        more = f" (and {len(errors) - 1} more problem(s))" if len(errors) > 1 else ""
        full_key = _loc(prefix + tuple(errors[0]["loc"])) if prefix else key
        raise MissionError(path, message + more, full_key or None) from None


def load_map(path: str | Path, data: Any = None) -> MapSpec:
    """The map in ``path``; ``data``: its YAML, when the caller has read it already."""
    path = Path(path)
    return validate(load_yaml(path) if data is None else data, MapSpec, path)


@dataclass(frozen=True)
class Mission:
    """A validated mission and where it came from."""

    spec: MissionSpec
    path: Path
    map_path: Path | None  # None for an inline map


def load_mission(path: str | Path, data: Any = None) -> Mission:
    """The mission in ``path``; ``data``: its YAML, when the caller has read it already."""
    from top_app.missions.checks import check_mission

    path = Path(path)
    if data is None:
        data = load_yaml(path)
    if not isinstance(data, dict):
        raise MissionError(path, f"expected a mapping at the top level, got {type(data).__name__}")
    map_path = None
    if isinstance(data.get("map"), str):
        map_path = Path(os.path.abspath(path.parent / data["map"]))  # no resolve(): a loop raises
        if not os.path.lexists(map_path):
            raise MissionError(
                path, f"map file {data['map']!r} not found (looked for {map_path})", "map"
            )
        map_data = load_yaml(map_path)
        validate(map_data, MapSpec, map_path)  # errors name the map file
        data = {**data, "map": map_data}
    spec = validate(data, MissionSpec, path)
    check_mission(spec, path)
    return Mission(spec, path, map_path)
