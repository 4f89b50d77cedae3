"""Loading a plug-in named ``module:Class``: import it, build it, check it against its kind's
protocol, and say exactly what is wrong when it does not fit.

A mission's validation loads every plug-in it names once (so a bad one is exit 2 before the
world is built); a run then gets its own fresh instances (:func:`instance`, emptied by
:func:`new_run`), so one run's state never leaks into the next and a seed gives the same
result. The module is imported as Python finds it, with the working directory on the path
last (as ``python -m`` would find a file there): on a Ray cluster it must be installed on,
or shipped to, every node.
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
import sys
from typing import Any

from top_app.plugins.protocols import KINDS

#: the built-in component's name in every plug-in setting
BUILTIN = "builtin"
_REF = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")
_instances: dict[tuple[str, str], Any] = {}


class PluginError(ValueError):
    """A plug-in that cannot be used (a ValueError, so that a mission's validation reports it
    under its setting, with the file and the value)."""


def is_plugin(name: str) -> bool:
    """Whether a setting's value names a plug-in (``module:Class``) rather than a built-in."""
    return ":" in name


def _import(ref: str) -> type:
    if not _REF.match(ref):
        raise PluginError(f"{ref!r} is not a plug-in path: write module:Class (mypkg.mod:MyClass)")
    module_name, _, attr = ref.partition(":")
    here = os.getcwd()
    if here not in sys.path:
        sys.path.append(here)
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise PluginError(f"no module {module_name!r} ({exc}); is it on PYTHONPATH?") from exc
    except Exception as exc:  # the user's module failed as it was imported: say how
        raise PluginError(f"importing {module_name!r} raised {type(exc).__name__}: {exc}") from exc
    obj: Any = module
    for part in attr.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            raise PluginError(f"module {module_name!r} has no {attr!r}")
    if not isinstance(obj, type):
        raise PluginError(f"{ref!r} is a {type(obj).__name__}, not a class")
    return obj


def build(kind: str, ref: str) -> Any:
    """A new instance of the plug-in ``ref`` of ``kind`` (a key of ``protocols.KINDS``),
    checked: its class builds without arguments and has the protocol's method, taking the
    protocol's arguments. Raises :class:`PluginError` saying what is missing."""
    _, method, params = KINDS[kind]
    cls = _import(ref)
    call = f"{method}({', '.join(params)})"
    where = f"the {kind} protocol, top_app/plugins/protocols.py"
    if not callable(getattr(cls, method, None)):
        raise PluginError(f"{cls.__name__} has no method {call} ({where})")
    try:
        plugin = cls()
    except Exception as exc:
        raise PluginError(
            f"{cls.__name__}() raised {type(exc).__name__}: {exc} "
            f"(a plug-in's constructor takes no arguments)"
        ) from exc
    try:
        inspect.signature(getattr(plugin, method)).bind(*params)
    except TypeError as exc:
        raise PluginError(
            f"{cls.__name__}.{method} cannot be called as {call}: {exc} ({where})"
        ) from exc
    except ValueError:  # no signature to read (a builtin): trust it
        pass
    return plugin


def check(kind: str, ref: str) -> str:
    """``ref`` if it is the built-in or a plug-in of ``kind`` that loads and fits; else a
    :class:`PluginError` that starts with ``ref`` (a mission's error names the value)."""
    if ref != BUILTIN:
        try:
            build(kind, ref)
        except PluginError as exc:
            raise PluginError(f"{ref}: {exc}") from exc.__cause__
    return ref


def instance(kind: str, ref: str) -> Any:
    """This run's instance of the plug-in (built at its first use in the run)."""
    key = (kind, ref)
    if key not in _instances:
        _instances[key] = build(kind, ref)
    return _instances[key]


def new_run() -> None:
    """Forget the last run's instances: the next run builds its own."""
    _instances.clear()
