"""TOP's hierarchical state-machine engine: no ROS, no simulator, just Python and threads.

The names below are a contract that outside code imports.
"""

from top_app.engine.cb_state import CBState, cb_state
from top_app.engine.clock import Clock, ManualClock, SystemClock
from top_app.engine.concurrence import Concurrence
from top_app.engine.container import Container
from top_app.engine.errors import (
    EngineError,
    InputMutationError,
    InvalidOutcomeError,
    Problem,
    UserDataError,
    ValidationError,
)
from top_app.engine.events import EventLog, MachineEvent
from top_app.engine.export import to_dot, to_mermaid
from top_app.engine.iterator import Iterator
from top_app.engine.state import PREEMPTED, State
from top_app.engine.state_machine import StateMachine
from top_app.engine.userdata import StateView, UserData

__all__ = [
    "PREEMPTED",
    "CBState",
    "Clock",
    "Concurrence",
    "Container",
    "EngineError",
    "EventLog",
    "InputMutationError",
    "InvalidOutcomeError",
    "Iterator",
    "MachineEvent",
    "ManualClock",
    "Problem",
    "State",
    "StateMachine",
    "StateView",
    "SystemClock",
    "UserData",
    "UserDataError",
    "ValidationError",
    "cb_state",
    "to_dot",
    "to_mermaid",
]
