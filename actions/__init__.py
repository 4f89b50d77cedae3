"""Action-like workers (goal, feedback, result, cancel), their client and the state adapter."""

from actions.client import ActionClient, run_worker
from actions.state_adapter import WorkerState
from actions.status import ActionResult, GoalStatus
from actions.worker import Aborted, Canceled, GoalContext, GoalHandle, Worker, WorkerBusyError

__all__ = [
    "Aborted",
    "ActionClient",
    "ActionResult",
    "Canceled",
    "GoalContext",
    "GoalHandle",
    "GoalStatus",
    "Worker",
    "WorkerBusyError",
    "WorkerState",
    "run_worker",
]
