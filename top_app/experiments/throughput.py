"""Mean picks per hour per experiment, beside the thesis's pick time and Dex-Net 4.0's rate.

Picks per hour are counted as Dex-Net counts them: successful picks (the Picked category) per
hour of the robot's time, here its whole time in the tries (finding, thinking, picking,
carrying, placing). The robot's time includes its thinking (detection, localisation, planning,
IK: charged from the work done at stated rates), as the thesis's pick time included its
planning. The pick alone (the PICK_OBJECT state, its planning included) is given too, as the
figure comparable with the thesis's 16 s pick.
"""

from __future__ import annotations

from collections.abc import Sequence

from top_app.experiments.series import Series
from top_app.mission_run.timing import thinking_rates

#: the thesis's pick took about 16 s, about 10 s of it planning (RRT*, 10 s budget)
THESIS_PICK_S, THESIS_PLANNING_S = 16.0, 10.0
#: Dex-Net 4.0 (Mahler et al., Science Robotics 2019): over 300 mean picks per hour
DEXNET4_MPPH = 300


def per_hour(picks: int, seconds: float) -> float | None:
    """Picks per hour of ``seconds`` of robot time (None without time)."""
    return 3600.0 * picks / seconds if seconds > 0 else None


def _fmt(value: float | None, digits: int = 0) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def throughput_row(s: Series) -> list[str]:
    rs = s.results
    n = len(rs)
    picks = sum(int(r.get("picks", 0)) for r in rs)
    total = sum(float(r["sim_time_s"]) for r in rs)
    thinking = sum(float(r.get("thinking_s", 0.0)) for r in rs)
    pick_s = sum(float(r.get("pick_state_s", 0.0)) for r in rs)
    pick_thinking = sum(float(r.get("pick_state_thinking_s", 0.0)) for r in rs)
    share = f"{100 * thinking / total:.0f} %" if total > 0 else "-"
    pick_mean = f"{pick_s / picks:.1f} ({pick_thinking / picks:.1f})" if picks else "-"
    return [
        s.experiment,
        s.series,
        str(n),
        str(picks),
        f"{(total - thinking) / n:.1f} + {thinking / n:.1f} = {total / n:.1f}" if n else "-",
        share,
        pick_mean,
        _fmt(per_hour(picks, pick_s)),
        _fmt(per_hour(picks, total)),
    ]


HEAD = (
    "Experiment",
    "Series",
    "Tries",
    "Picks",
    "Robot time per try, motion + thinking (s)",
    "Thinking",
    "Pick state per pick (of it thinking, s)",
    "Picks per hour, pick alone",
    "Mean picks per hour",
)


def rates_text() -> str:
    """The rates thinking is charged at, in words."""
    rates = thinking_rates()
    per_call = ", ".join(
        f"{kind.replace('_', ' ')} {1000 * s:.0f} ms"
        for kind, s in rates["perception_s_per_call"].items()
    )
    return (
        f"Thinking is charged at {rates['collision_checks_per_s']:,} collision checks and "
        f"{rates['ik_iterations_per_s']:,} IK iterations a second, and per perception call "
        f"(the detector per frame): {per_call}."
    )


def throughput_text() -> str:
    thesis_rate = per_hour(1, THESIS_PICK_S)
    return (
        "Mean picks per hour as Dex-Net counts them: successful picks (Picked) per hour of "
        "robot time, here the whole of each try (finding, picking, carrying, placing). The "
        "robot's time includes its thinking, charged from the work done (the same on any "
        "machine), so it compares with the thesis, "
        f"whose {THESIS_PICK_S:.0f} s pick included about {THESIS_PLANNING_S:.0f} s of "
        f"planning (at most {_fmt(thesis_rate)} picks per hour for the pick alone), and with "
        f"Dex-Net 4.0's over {DEXNET4_MPPH} mean picks per hour (bin picking with a fixed "
        "arm: no driving, no finding). The pick alone is the PICK_OBJECT state per successful "
        "pick, its planning, close look and descent included. " + rates_text()
    )


def throughput_rows(groups: Sequence[Series]) -> list[list[str]]:
    """One row per experiment and series, then the thesis's and Dex-Net 4.0's figures."""
    thesis_rate = per_hour(1, THESIS_PICK_S)
    rows = [throughput_row(g) for g in groups]
    share = f"~{100 * THESIS_PLANNING_S / THESIS_PICK_S:.0f} %"
    rows.append(
        ["**thesis**", "its picks", "-", "-", "-", share,
         f"{THESIS_PICK_S:.0f} ({THESIS_PLANNING_S:.0f})", _fmt(thesis_rate), "-"]
    )  # fmt: skip
    rows.append(["**Dex-Net 4.0**", "bin picking", "-", "-", "-", "-", "-", "-",
                 f"> {DEXNET4_MPPH}"])  # fmt: skip
    return rows
