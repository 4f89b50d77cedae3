"""Parsing what the user types: every bad value is a :class:`BadValue` with a message that
names the value and what would be accepted, so the menu prints it and asks again."""

from __future__ import annotations

import math
from collections.abc import Sequence


class BadValue(ValueError):
    """Input the menu refuses; the message says what was wrong and what is allowed."""


def parse_float(
    text: str,
    what: str,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> float:
    """A finite number in [low, high] (``low_open``: low itself excluded)."""
    try:
        value = float(text)
    except ValueError:
        raise BadValue(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise BadValue(f"{what}: {text!r} is not a finite number")
    _check_range(value, what, low, high, low_open)
    return value


def parse_int(text: str, what: str, low: int | None = None, high: int | None = None) -> int:
    try:
        value = int(text)
    except ValueError:
        raise BadValue(f"{what}: {text!r} is not a whole number") from None
    _check_range(value, what, low, high, False)
    return value


def _check_range(value: float, what: str, low, high, low_open: bool) -> None:
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and value > high
    if too_low or too_high:
        lo = "" if low is None else (f"> {low}" if low_open else f">= {low}")
        hi = "" if high is None else f"<= {high}"
        raise BadValue(
            f"{what}: {value:g} is out of range (must be {' and '.join(filter(None, (lo, hi)))})"
        )


def parse_choice(text: str, what: str, choices: Sequence[str]) -> str:
    if text not in choices:
        raise BadValue(f"{what}: {text!r} is not one of {', '.join(choices)}")
    return text


def parse_point(text: str, what: str = "point") -> tuple[float, float, float]:
    """Three finite numbers ``x y z`` (commas allowed)."""
    parts = text.replace(",", " ").split()
    if len(parts) != 3:
        raise BadValue(f"{what}: give three numbers x y z, got {text!r}")
    x, y, z = (parse_float(p, what) for p in parts)
    return (x, y, z)
