"""What the sub-commands share: the bad-input error, the seed check and the machines they can
build."""

from __future__ import annotations

from collections.abc import Callable

from top_app.engine import StateMachine


class BadInput(Exception):
    """Input the user must fix; ``top`` prints it and exits with code 2."""


def check_seed(seed: int | None) -> None:
    """``--seed`` within what every library takes (the schema's limit on ``seed``)."""
    from top_app.missions.schema import MAX_SEED

    if seed is not None and not 0 <= seed <= MAX_SEED:
        raise BadInput(f"--seed must be an integer from 0 to {MAX_SEED}, got {seed}")


def _tour() -> StateMachine:
    from top_app.engine_tour import build_tour

    return build_tour()


def _top_context():
    """A context for drawing the machines: no robot, only the structure (the states keep it
    and touch it only when they run)."""
    from states.context import RobotMap, TopContext

    return TopContext(tools=None, map=RobotMap({}, ()))  # type: ignore[arg-type]


def _top() -> StateMachine:
    from states.top_machine import build_top_machine

    return build_top_machine(_top_context())


def _bin() -> StateMachine:
    from states.bin_machine import build_bin_machine

    return build_bin_machine(_top_context())


def _two_stage() -> StateMachine:
    from states.two_stage_machine import build_two_stage_machine

    return build_two_stage_machine(_top_context())


def _mission() -> StateMachine:
    from states.top_machine import build_mission_machine

    return build_mission_machine(_top_context())


MACHINES: dict[str, Callable[[], StateMachine]] = {
    "mission": _mission,
    "top": _top,
    "bin": _bin,
    "two_stage": _two_stage,
    "tour": _tour,
}
