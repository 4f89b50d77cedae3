"""Static dataflow check: is every input key written on every path that reaches its reader?

A forward "must be written" analysis over the machine's transition graph: the keys available on
entry to a state are those available at the start plus those written on *every* path to it
(the intersection over predecessors). A read outside that set is reported with one concrete
path on which the key is not written, so the user sees how the gap arises.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping

Edge = tuple[str, str, str]  # (source label, outcome, target label)


def must_written(
    initial: str,
    edges: list[Edge],
    writes: Mapping[str, set[str]],
    start_keys: set[str],
) -> dict[str, set[str]]:
    """Keys guaranteed written on entry to each state reachable from ``initial``."""
    preds: dict[str, list[str]] = {label: [] for label in writes}
    for src, _, dst in edges:
        preds.setdefault(dst, []).append(src)
    universe = set(start_keys).union(*writes.values()) if writes else set(start_keys)
    avail = {label: set(universe) for label in writes}
    avail[initial] = set(start_keys)
    changed = True
    while changed:
        changed = False
        for label in writes:
            incoming = [avail[p] | writes[p] for p in preds.get(label, []) if p in avail]
            if label == initial:
                new = set(start_keys).intersection(*incoming) if incoming else set(start_keys)
            elif incoming:
                new = set.intersection(*incoming)
            else:
                new = set(universe)  # unreachable: reported elsewhere, never blamed here
            if new != avail[label]:
                avail[label] = new
                changed = True
    return avail


def witness_path(
    initial: str, target: str, key: str, edges: list[Edge], writes: Mapping[str, set[str]]
) -> list[Edge]:
    """A path from ``initial`` into ``target`` on which no state writes ``key`` before it."""
    if initial == target:
        return []
    out: dict[str, list[Edge]] = {}
    for edge in edges:
        out.setdefault(edge[0], []).append(edge)
    came: dict[str, Edge | None] = {initial: None}
    queue = deque([initial])
    while queue:
        node = queue.popleft()
        if key in writes.get(node, set()):
            continue
        for edge in out.get(node, []):
            nxt = edge[2]
            if nxt in came:
                continue
            came[nxt] = edge
            if nxt == target:
                path: list[Edge] = []
                cur: Edge | None = edge
                while cur is not None:
                    path.append(cur)
                    cur = came[cur[0]]
                return path[::-1]
            queue.append(nxt)
    return []


def describe_path(initial: str, path: list[Edge]) -> str:
    if not path:
        return f"{initial} (the initial state)"
    return initial + "".join(f" -{outcome}-> {dst}" for _, outcome, dst in path)
