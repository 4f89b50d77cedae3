"""Category totals as the thesis counts them, and their 95 % confidence intervals.

Each try scores a category 1, 0 or ``None`` (not reached: an earlier category failed). The
thesis reduces a category's maximum by the earlier failures, so ``None`` counts towards
neither the score nor the maximum: the relative score of a category says how often it
succeeded when it was tried. Small counts make these rates noisy; the Wilson interval says
how noisy (it stays inside [0, 1] and behaves at 0/n and n/n, unlike the normal one).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from scipy.stats import binomtest

THESIS_CATEGORIES = ("found", "planned", "picked", "stable", "collision")
CATEGORIES = (*THESIS_CATEGORIES, "placed")

Score = Mapping[str, int | None]


@dataclass(frozen=True)
class Total:
    """One category over several tries: ``score`` out of ``maximum``."""

    score: int
    maximum: int

    @property
    def rate(self) -> float | None:
        return self.score / self.maximum if self.maximum else None

    def interval(self, confidence: float = 0.95) -> tuple[float, float] | None:
        """The Wilson score interval of the rate; None without a single rated try."""
        if not self.maximum:
            return None
        ci = binomtest(self.score, self.maximum).proportion_ci(
            confidence_level=confidence, method="wilson"
        )
        return float(ci.low), float(ci.high)

    def fraction(self) -> str:
        return f"{self.score}/{self.maximum}"


def categories_for(placed: bool, collision: bool = True) -> tuple[str, ...]:
    """The rated categories: Placed only for tries that lay the object down or hand it over;
    Collision in every TOP experiment (the thesis rated it only with obstacles in the scene:
    ``collision=False`` for its tables without)."""
    return tuple(
        c for c in CATEGORIES if (c != "collision" or collision) and (c != "placed" or placed)
    )


def tally(scores: Iterable[Score], categories: Sequence[str] = CATEGORIES) -> dict[str, Total]:
    """Score and reduced maximum per category; a value other than 0, 1 or None is an error."""
    counts = {c: [0, 0] for c in categories}
    for score in scores:
        for c in categories:
            value = score.get(c)
            if value is None:
                continue
            if value not in (0, 1):
                raise ValueError(f"{c} must be 1, 0 or None, got {value!r}")
            counts[c][0] += int(value)
            counts[c][1] += 1
    return {c: Total(s, m) for c, (s, m) in counts.items()}


def no_deduction(scores: Iterable[Score], categories: Sequence[str]) -> Total:
    """Tries where every rated category scored 1 (the thesis's "without any point deduction");
    a category not reached counts as a deduction, since an earlier one failed."""
    scores = list(scores)
    full = sum(all(s.get(c) == 1 for c in categories) for s in scores)
    return Total(full, len(scores))


def merge(totals: Iterable[Mapping[str, Total]]) -> dict[str, Total]:
    """Sum several experiments' totals category by category (like the thesis's Figure 5.5)."""
    out: dict[str, list[int]] = {}
    for one in totals:
        for c, t in one.items():
            acc = out.setdefault(c, [0, 0])
            acc[0] += t.score
            acc[1] += t.maximum
    return {c: Total(s, m) for c, (s, m) in out.items()}
