"""Variants: the same tries run again under other robot settings, to be compared try by try.

``top experiments --variant NAME=FILE.yaml`` (several at once) adds, for every try of the run,
a copy with the same layout and seed whose mission's settings are overridden by the file's
``settings:`` (the keys a mission's ``settings:`` takes, validated the same way). A variant's
try differs from its base's in nothing else, so each pair of outcomes is a paired
observation: :mod:`top_app.experiments.variant_report` compares them.

A file::

    # what the run's tries get over their own settings
    settings:
      close_look_below_m: 0.12
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import Field

from top_app.experiments.catalog import BUILTIN_VARIANTS, Try, variant_copy
from top_app.missions.errors import MissionError
from top_app.missions.loader import load_yaml, validate
from top_app.missions.schema import SettingsSpec, Spec

NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]{0,39}$")


class VariantSpec(Spec):
    settings: SettingsSpec = Field(default_factory=SettingsSpec)


@dataclass(frozen=True)
class Variant:
    name: str
    settings: dict[str, Any]  # only the keys the file sets
    path: Path


class BadVariant(ValueError):
    """A ``--variant`` argument that names no usable variant (the CLI's exit 2)."""


def parse_variant(arg: str) -> Variant:
    """``NAME=FILE.yaml`` as a variant; a bad file raises MissionError naming file and key."""
    name, sep, file = arg.partition("=")
    if not sep or not file:
        raise BadVariant(f"--variant {arg!r}: expected NAME=FILE.yaml")
    if not NAME.match(name):
        raise BadVariant(
            f"--variant {arg!r}: the name {name!r} must start with a letter and hold only "
            "letters, digits, _ and - (at most 40)"
        )
    if name == "base":
        raise BadVariant(f"--variant {arg!r}: 'base' is the run's own tries")
    if name in BUILTIN_VARIANTS:
        raise BadVariant(f"--variant {arg!r}: {name!r} is a built-in variant's name")
    path = Path(file)
    spec = validate(load_yaml(path), VariantSpec, path)
    overrides = spec.settings.model_dump(exclude_unset=True)
    if not overrides:
        raise MissionError(path, "a variant must set at least one setting", "settings")
    return Variant(name, overrides, path)


def parse_variants(args: Sequence[str]) -> list[Variant]:
    variants = [parse_variant(a) for a in args]
    names = [v.name for v in variants]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise BadVariant(f"--variant: the name(s) {', '.join(twice)} given more than once")
    return variants


def with_variants(tries: Sequence[Try], variants: Sequence[Variant]) -> list[Try]:
    """The run's tries, then each variant's copy of its own tries (not of the built-in
    variants' copies; ids after the rest, in order)."""
    out = list(tries)
    for v in variants:
        for t in [t for t in tries if not t.variant]:
            out.append(variant_copy(t, len(out), v.name, v.settings))
    return out
