"""What the sub-commands share: the bad-input error and the machines they can build."""

from __future__ import annotations

from collections.abc import Callable

from top_app.engine import StateMachine


class BadInput(Exception):
    """Input the user must fix; ``top`` prints it and exits with code 2."""


def _tour() -> StateMachine:
    from top_app.engine_tour import build_tour

    return build_tour()


MACHINES: dict[str, Callable[[], StateMachine]] = {"tour": _tour}
