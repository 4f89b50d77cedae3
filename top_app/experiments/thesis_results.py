"""The thesis's own results (chapter 5, Tables 5.1 to 5.6), as the thesis reports them.

Kept as data so the report and the chart can put TOP's numbers beside them. Per try: Found,
Planned, Picked, Stable, Collision as 1, 0 or None ("-" in the thesis: not reached after an
earlier failure; Collision is also None where the thesis did not rate it, without obstacles).

The failure notes come from the thesis's prose (section 5.2): in the text extraction of the
tables the failure column is shifted against the score columns, so the prose decides which
attempt a failure belongs to.
"""

from __future__ import annotations

from dataclasses import dataclass

Row = tuple[int | None, int | None, int | None, int | None, int | None, str]


@dataclass(frozen=True)
class ThesisTable:
    table: str  # "Table 5.2"
    caption: str
    rows: tuple[Row, ...]  # one per attempt: found, planned, picked, stable, collision, failure
    collision_rated: bool

    def per_try(self) -> list[dict[str, int | None]]:
        keys = ("found", "planned", "picked", "stable", "collision")
        return [dict(zip(keys, row[:5], strict=True)) for row in self.rows]


def _position(picked: int, failure: str = "") -> tuple[Row, ...]:
    """Table 5.1 gives only x/5 per position: five attempts, the failed picks first."""
    failed = 5 - picked
    return tuple(
        (1, 1, 0, None, None, failure) if i < failed else (1, 1, 1, 1, None, "") for i in range(5)
    )


#: Table 5.1: 25 tries, five per pattern position (positions 1 to 5 in order).
EXP1_POSITIONS: tuple[tuple[Row, ...], ...] = (
    _position(4, "Card displaced"),
    _position(5),
    _position(5),
    _position(4, "Controller failed"),
    _position(5),
)

THESIS: dict[str, ThesisTable] = {
    "exp1_card": ThesisTable(
        "Table 5.1",
        "Results of the 1. experiment - card only",
        tuple(row for position in EXP1_POSITIONS for row in position),
        collision_rated=False,
    ),
    "exp2_obstacles": ThesisTable(
        "Table 5.2",
        "Results of the 2. experiment - card with mustard and spam aside",
        (
            (1, 1, 1, 1, 0, "Spam touched"),
            (1, 1, 1, 1, 1, ""),
            (1, 1, 0, None, None, "Controller failed"),
            (1, 1, 1, 1, 1, ""),
            (1, 1, 0, None, None, "Spam collision, motion stopped"),
        ),
        collision_rated=True,
    ),
    "exp3_spam_front": ThesisTable(
        "Table 5.3",
        "Results of the 3. experiment - card with mustard aside and spam in front of card",
        (
            (1, 1, 1, 1, 0, "Table collision"),
            (0, None, None, None, None, "Card not found"),
            (1, 1, 1, 1, 1, ""),
            (0, None, None, None, None, "Card not found"),
            (0, None, None, None, None, "Card not found"),
        ),
        collision_rated=True,
    ),
    "exp4_box": ThesisTable(
        "Table 5.4",
        "Results of the 4. experiment - box with mustard and spam aside",
        (
            (1, 1, 1, 1, 1, ""),
            (1, 1, 1, 1, 0, "Collision with box"),
            (0, None, None, None, None, "Card found instead"),
            (1, 1, 1, 1, 1, ""),
            (1, 1, 0, None, None, "Box displaced"),
        ),
        collision_rated=True,
    ),
    "exp5_tilted": ThesisTable(
        "Table 5.5",
        "Results of the 5. experiment - card and table tilted by 10 degrees",
        (
            (1, 1, 0, None, None, "Card displaced"),
            (1, 1, 0, None, None, "Card displaced"),
            (1, 1, 1, 1, None, ""),
            (1, 1, 0, None, None, "Card displaced"),
            (1, 1, 0, None, None, "Card displaced"),
        ),
        collision_rated=False,
    ),
}

#: Table 5.6: experiment 5 repeated with a larger z-offset above the card; Figure 5.5 uses it.
EXP5_REPEAT = ThesisTable(
    "Table 5.6",
    "Repeat of the 5. experiment with increased z-offset",
    (
        (1, 1, 1, 1, None, ""),
        (1, 1, 1, 1, None, ""),
        (1, 1, 1, 1, None, ""),
        (1, 1, 0, None, None, "Controller failed"),
        (1, 1, 1, 0, None, "Card dropped"),
    ),
    collision_rated=False,
)


def figure_5_5_tables() -> dict[str, ThesisTable]:
    """The tables behind the thesis's Figure 5.5: experiments 1 to 4 and the repeat of 5."""
    return {**THESIS, "exp5_tilted": EXP5_REPEAT}
