"""Engine throughput: trivial-state transitions per second through a three-level machine.

Side by side: the engine with a hook on the root (the target, at least 50,000/s), the same
machine without hooks, and a plain Python dispatch loop over the same transition table, the
floor that no engine can beat, so the cost of the engine's guarantees is visible.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

from top_app.engine import MachineEvent, State, StateMachine

TARGET_PER_S = 50_000


class _Trivial(State):
    def __init__(self) -> None:
        super().__init__(["next"])

    def execute(self, ud: Any) -> str:
        return "next"


def build_three_level(mids: int = 5, leaves: int = 5, states: int = 40) -> StateMachine:
    """TOP -> MID_i (machines) -> LEAF_j (machines) -> ``states`` trivial states in a chain."""
    top = StateMachine(["done"], name="TOP")
    for i in range(mids):
        mid = StateMachine(["done"], name=f"MID_{i}")
        for j in range(leaves):
            leaf = StateMachine(["done"], name=f"LEAF_{j}")
            for k in range(states):
                nxt = f"S{k + 1}" if k + 1 < states else "done"
                leaf.add(f"S{k}", _Trivial(), {"next": nxt})
            mid.add(f"LEAF_{j}", leaf, {"done": f"LEAF_{j + 1}" if j + 1 < leaves else "done"})
        top.add(f"MID_{i}", mid, {"done": f"MID_{i + 1}" if i + 1 < mids else "done"})
    return top


def _rate(run, seconds: float, repeats: int) -> float:
    rates = []
    for _ in range(repeats):
        count = 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds / repeats:
            count += run()
        rates.append(count / (time.perf_counter() - start))
    return statistics.median(rates)


def measure(quick: bool = False) -> dict[str, Any]:
    """Median rate over five slices of the run; ``quick`` runs a quarter as long."""
    seconds = 1.0 if quick else 4.0
    hooked, plain = build_three_level(), build_three_level()
    transitions = [0]

    def count(event: MachineEvent) -> None:
        if event.kind == "transition":
            transitions[0] += 1

    hooked.add_hook(count)
    hooked.execute()
    per_execute = transitions[0]  # counted by the hook, not assumed from the structure

    def run_hooked() -> int:
        before = transitions[0]
        hooked.execute()
        return transitions[0] - before

    def run_plain() -> int:
        plain.execute()
        return per_execute

    table = [k + 1 for k in range(per_execute)]

    def run_floor() -> int:
        state, n = 0, 0
        while state < per_execute:
            state = table[state]
            n += 1
        return n

    rate_hooked = _rate(run_hooked, seconds, 5)
    rate_plain = _rate(run_plain, seconds, 5)
    rate_floor = _rate(run_floor, seconds / 4, 5)
    return {
        "transitions_per_s": round(rate_hooked),
        "transitions_per_s_no_hooks": round(rate_plain),
        "plain_python_loop_per_s": round(rate_floor),
        "transitions_per_execute": per_execute,
        "target_per_s": TARGET_PER_S,
        "meets_target": rate_hooked >= TARGET_PER_S,
    }
