"""Run one body state once per item of a userdata list ("pick every card on the table")."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from top_app.engine.container import Container
from top_app.engine.errors import Problem
from top_app.engine.state import PREEMPTED, State
from top_app.engine.userdata import UserData


class Iterator(Container):
    """For each item in ``ud[items_key]``: set ``item_key`` (and ``index_key``), run the body.

    A body outcome in ``loop_outcomes`` goes on to the next item; one in ``break_outcomes``
    ends the iterator with the mapped outcome; after the last item it returns
    ``exhausted_outcome``. ``items_key`` is an input key of the iterator by construction.
    """

    def __init__(
        self,
        body: State,
        *,
        items_key: str,
        item_key: str,
        outcomes: Iterable[str],
        exhausted_outcome: str,
        loop_outcomes: Iterable[str],
        break_outcomes: Mapping[str, str] | None = None,
        remapping: Mapping[str, str] | None = None,
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
        index_key: str | None = None,
        body_label: str = "BODY",
        name: str = "ITERATOR",
        clock: Any = None,
    ) -> None:
        inputs = tuple(input_keys)
        if items_key not in inputs:
            inputs = (*inputs, items_key)
        super().__init__(outcomes, inputs, output_keys, name=name, clock=clock)
        self._items_key = items_key
        self._item_key = item_key
        self._index_key = index_key
        self._exhausted = exhausted_outcome
        self._loop = frozenset(loop_outcomes)
        self._break = dict(break_outcomes or {})
        self._body_label = body_label
        self._adopt(body_label, body, remapping)

    def _execute_children(self, local: UserData) -> str:
        clock = self.clock
        label = self._body_label
        items = list(local[self._items_key])
        for index, item in enumerate(items):
            local[self._item_key] = item
            if self._index_key is not None:
                local[self._index_key] = index
            outcome = self._step(label, local)
            if outcome == PREEMPTED:
                return PREEMPTED
            if outcome in self._loop:
                last = index == len(items) - 1
                self._emit(
                    "transition", clock.now(), label, outcome, self._exhausted if last else label
                )
                continue
            target = self._break[outcome]
            self._emit("transition", clock.now(), label, outcome, target)
            return target
        return self._exhausted

    def _own_problems(self) -> list[Problem]:
        body = self._children[self._body_label]
        problems: list[Problem] = []
        if self._exhausted not in self._outcomes:
            problems.append(
                Problem(
                    "unknown_outcome",
                    self.path,
                    f"exhausted outcome {self._exhausted!r} is not declared",
                )
            )
        for outcome in body.outcomes:
            if outcome == PREEMPTED:
                continue
            if outcome not in self._loop and outcome not in self._break:
                problems.append(
                    Problem(
                        "unmapped_outcome",
                        body.path,
                        f"outcome {outcome!r} is neither a loop nor a break outcome",
                    )
                )
        for outcome, target in self._break.items():
            if outcome not in body.outcomes:
                problems.append(
                    Problem(
                        "unknown_outcome",
                        body.path,
                        f"break outcome {outcome!r} is not declared by the body",
                    )
                )
            if target not in self._outcomes:
                problems.append(
                    Problem(
                        "unknown_target",
                        body.path,
                        f"break outcome {outcome!r} maps to {target!r}, which "
                        f"is not an outcome of {self.path!r}",
                    )
                )
        for outcome in self._loop - set(body.outcomes):
            problems.append(
                Problem(
                    "unknown_outcome",
                    body.path,
                    f"loop outcome {outcome!r} is not declared by the body",
                )
            )
        reached = {self._exhausted, *self._break.values()}
        problems += [
            Problem("unreached_outcome", self.path, f"outcome {o!r} is reached by no path")
            for o in self._outcomes
            if o != PREEMPTED and o not in reached
        ]
        available = set(self.input_keys) | {self._item_key}
        if self._index_key is not None:
            available.add(self._index_key)
        for key in sorted(self._reads(self._body_label) - available):
            problems.append(
                Problem(
                    "unwritten_input",
                    body.path,
                    f"reads {key!r}, which is neither the item key {self._item_key!r} nor an input "
                    f"key of the iterator {self.path!r}",
                )
            )
        problems.extend(self._unwritten_outputs())
        return problems

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data.update(
            items_key=self._items_key,
            item_key=self._item_key,
            index_key=self._index_key,
            exhausted_outcome=self._exhausted,
            loop_outcomes=sorted(self._loop),
            break_outcomes=dict(self._break),
        )
        return data
