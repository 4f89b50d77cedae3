"""Goal status and result of an action-like worker, as plain data."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Generic, TypeVar

R = TypeVar("R")


class GoalStatus(StrEnum):
    """Life of one goal: PENDING -> ACTIVE -> one of the three terminal states."""

    PENDING = "PENDING"
    ACTIVE = "ACTIVE"
    SUCCEEDED = "SUCCEEDED"
    ABORTED = "ABORTED"
    PREEMPTED = "PREEMPTED"

    @property
    def terminal(self) -> bool:
        return self in (GoalStatus.SUCCEEDED, GoalStatus.ABORTED, GoalStatus.PREEMPTED)


@dataclass(frozen=True)
class ActionResult(Generic[R]):
    """How a goal ended. ``reason`` says why it was aborted or preempted, in words.

    ``error`` keeps the exception that aborted the goal (with its traceback); ``timed_out`` is
    set by the client when it cancelled the goal because its wait ran out.
    """

    status: GoalStatus
    value: R | None = None
    reason: str | None = None
    error: BaseException | None = field(default=None, compare=False)
    timed_out: bool = False
    started_at: float = 0.0
    ended_at: float = 0.0

    @property
    def succeeded(self) -> bool:
        return self.status is GoalStatus.SUCCEEDED

    @property
    def duration(self) -> float:
        return self.ended_at - self.started_at

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary (the value only if it is plain data)."""
        value = self.value
        if not isinstance(value, (str, int, float, bool, list, dict, type(None))):
            value = repr(value)
        return {
            "status": self.status.value,
            "value": value,
            "reason": self.reason,
            "error": None if self.error is None else f"{type(self.error).__name__}: {self.error}",
            "timed_out": self.timed_out,
            "duration_s": self.duration,
        }
