"""The report's variant section: each variant beside the run's own tries, try by try.

A variant's try and its base share layout and seed (:mod:`top_app.experiments.variants`), so
the pairs are what to compare, not two rates: a two-point difference in success over a few
hundred tries is noise as rates, and may be significant as pairs, because most pairs agree.
The test is McNemar's exact one: of the pairs whose outcomes differ, how many the variant
won, against a fair coin (an exact two-sided binomial test, ``scipy.stats.binomtest``).
Success is the try ending without a failure (the report's own per-try rule: every category
scored, or the two-stage and bin tasks' exact count).
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

from scipy.stats import binomtest

from top_app.experiments.tally import Total

Result = dict[str, Any]
Pair = tuple[Result, Result]
SIGNIFICANCE = 0.05
HEAD = ("experiment", "variant", "pairs", "succeeded (95 % Wilson)", "base on the same tries",
        "won", "lost", "p (McNemar, exact)", "verdict", "robot time change",
        "cup to centre, median mm (base / variant)")  # fmt: skip


def _key(r: Result) -> tuple[str, str, int]:
    return (r["experiment"], r["series"], r["index"])


def _ok(r: Result) -> bool:
    return r["failure"] is None


def _rate(n_ok: int, n: int) -> str:
    ci = Total(n_ok, n).interval()
    return f"{n_ok}/{n} [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]" if ci else "-"


def mcnemar_p(won: int, lost: int) -> float:
    """The exact McNemar test's two-sided p: ``won`` of the ``won + lost`` discordant pairs
    against a fair coin (1 with no discordant pair: nothing tells the two apart)."""
    return float(binomtest(won, won + lost, 0.5).pvalue) if won + lost else 1.0


def pair_up(results: Sequence[Result], variant: str, experiment: str) -> list[Pair]:
    """(base, variant) results of the same try."""
    base = {_key(r): r for r in results if not r.get("variant")}
    mine = [r for r in results if r.get("variant") == variant and r["experiment"] == experiment]
    return [(base[_key(r)], r) for r in mine if _key(r) in base]


def cup_mm(results: Sequence[Result]) -> str:
    """The median distance of the cup from the object's centre at the grasp (scoring's)."""
    mm = [1000 * r["truth"]["cup_offset_m"] for r in results
          if (r.get("truth") or {}).get("cup_offset_m") is not None]  # fmt: skip
    return f"{statistics.median(mm):.1f}" if mm else "-"


def variant_row(pairs: Sequence[Pair], experiment: str, variant: str) -> list[str]:
    won = sum(_ok(v) and not _ok(b) for b, v in pairs)
    lost = sum(_ok(b) and not _ok(v) for b, v in pairs)
    p = mcnemar_p(won, lost)
    if won + lost == 0:
        verdict = "no pair differs"
    elif p < SIGNIFICANCE:
        verdict = f"{'better' if won > lost else 'worse'} (p < {SIGNIFICANCE})"
    else:
        verdict = "no significant difference"
    both = [(b["sim_time_s"], v["sim_time_s"]) for b, v in pairs if _ok(b) and _ok(v)]
    change = f"{statistics.median(v - b for b, v in both):+.1f} s" if both else "-"
    n = len(pairs)
    cup = f"{cup_mm([b for b, _ in pairs])} / {cup_mm([v for _, v in pairs])}"
    return [experiment, variant, str(n), _rate(sum(_ok(v) for _, v in pairs), n),
            _rate(sum(_ok(b) for b, _ in pairs), n), str(won), str(lost), f"{p:.3g}", verdict,
            change, cup]  # fmt: skip


def variant_rows(results: Sequence[Result]) -> list[list[str]]:
    variants = list(dict.fromkeys(r["variant"] for r in results if r.get("variant")))
    experiments = list(dict.fromkeys(r["experiment"] for r in results))
    rows = []
    for v in variants:
        for e in experiments:
            pairs = pair_up(results, v, e)
            if pairs:
                rows.append(variant_row(pairs, e, v))
    return rows


def variant_section(results: Sequence[Result], files: dict[str, str] | None = None) -> list[str]:
    """The variants' table; nothing without variant tries. ``files``: variant -> its file."""
    rows = variant_rows(results)
    if not rows:
        return []
    lines = [
        "## Variants",
        "",
        "Each variant ran the same tries (layouts and seeds) with its settings over theirs; "
        "each row pairs its tries with the base's. Won: the variant succeeded where the base "
        "failed; lost: the reverse. p: McNemar's exact test on those discordant pairs "
        f"(two-sided; significant below {SIGNIFICANCE}). Robot time: the median per-try change "
        "over the pairs where both succeeded.",
        "",
    ]
    for name, file in (files or {}).items():
        lines.append(f"- {name}: {file}")
    if files:
        lines.append("")
    lines += ["| " + " | ".join(HEAD) + " |", "|" + " --- |" * len(HEAD)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return [*lines, ""]
