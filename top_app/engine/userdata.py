"""Userdata: the blackboard of a machine, and the declared-keys view a state sees of it.

The view enforces a state's contract instead of trusting it (the faults SMACH and YASMIN users
report are silent ones): reading an undeclared key raises, writing an undeclared key raises
instead of being dropped, and input-only values are fingerprinted on read and checked after the
state ran, so an in-place change of, say, a detection list that the state may only read is
detected. Remapping is resolved by the view, and since every machine copies its declared inputs
into a fresh local blackboard through its own view, remapping composes through any nesting depth.
"""

from __future__ import annotations

import hashlib
import pickle
from collections.abc import Iterable, Iterator, Mapping, MutableMapping
from typing import Any

from top_app.engine.errors import InputMutationError, UserDataError


class _Attributes:
    """``ud.key`` as a spelling of ``ud["key"]`` (SMACH users write it so)."""

    __slots__ = ()

    def __getattr__(self, key: str) -> Any:
        if key.startswith("_"):
            raise AttributeError(key)
        return self[key]  # type: ignore[index]

    def __setattr__(self, key: str, value: Any) -> None:
        self[key] = value  # type: ignore[index]


class UserData(_Attributes, MutableMapping[str, Any]):
    """A plain blackboard of named values; ``ud["key"]`` and ``ud.key`` both work."""

    def __init__(self, initial: Mapping[str, Any] | None = None, **values: Any) -> None:
        object.__setattr__(self, "_data", {})
        if initial:
            self._data.update(initial)
        self._data.update(values)

    def __getitem__(self, key: str) -> Any:
        try:
            return self._data[key]
        except KeyError:
            raise UserDataError(
                f"userdata has no key {key!r} (keys: {sorted(self._data)})"
            ) from None

    def __setitem__(self, key: str, value: Any) -> None:
        self._data[key] = value

    def __delitem__(self, key: str) -> None:
        del self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"UserData({self._data!r})"


def fingerprint(value: Any) -> bytes | None:
    """A digest of a value's full content, or None if it cannot be serialised.

    Pickle is used only to hash (nothing is stored or sent); it covers nested containers and
    numpy arrays. Unpicklable values (locks, hardware handles) cannot be checked for mutation.
    """
    try:
        return hashlib.blake2b(pickle.dumps(value, protocol=5), digest_size=16).digest()
    except Exception:
        return None


class StateView(_Attributes):
    """What one state sees of its parent's blackboard: declared keys only, remapped."""

    __slots__ = ("_owner", "_read", "_remap", "_seen", "_store", "_write")

    def __init__(
        self,
        store: MutableMapping[str, Any],
        owner: str,
        input_keys: Iterable[str],
        output_keys: Iterable[str],
        remapping: Mapping[str, str] | None = None,
    ) -> None:
        object.__setattr__(self, "_store", store)
        object.__setattr__(self, "_owner", owner)
        object.__setattr__(self, "_read", frozenset(input_keys))
        object.__setattr__(self, "_write", frozenset(output_keys))
        object.__setattr__(self, "_remap", dict(remapping or {}))
        object.__setattr__(self, "_seen", {})

    def _where(self, key: str) -> str:
        target = self._remap.get(key, key)
        return repr(key) if target == key else f"{key!r} (remapped to {target!r})"

    def __getitem__(self, key: str) -> Any:
        if key not in self._read:
            raise UserDataError(
                f"state {self._owner!r} reads {key!r}, which is not among its input keys "
                f"({', '.join(sorted(self._read)) or 'none'})"
            )
        try:
            value = self._store[self._remap.get(key, key)]
        except KeyError:
            raise UserDataError(
                f"state {self._owner!r} reads {self._where(key)}, but nothing has written it yet"
            ) from None
        if key not in self._write and key not in self._seen:
            self._seen[key] = (value, fingerprint(value))
        return value

    def __setitem__(self, key: str, value: Any) -> None:
        if key not in self._write:
            why = "an input-only key" if key in self._read else "not among its output keys"
            raise UserDataError(
                f"state {self._owner!r} writes {key!r}, which is {why} "
                f"(output keys: {', '.join(sorted(self._write)) or 'none'})"
            )
        self._store[self._remap.get(key, key)] = value

    def __contains__(self, key: object) -> bool:
        """True when ``key`` is declared readable and has a value."""
        return key in self._read and self._remap.get(key, key) in self._store  # type: ignore[arg-type]

    def get(self, key: str, default: Any = None) -> Any:
        """Read a declared input key, or ``default`` when nothing has written it yet."""
        return self[key] if key in self else default  # noqa: SIM401 - self.get is this

    def check_inputs(self) -> None:
        """Raise if an input-only value read through this view was changed since it was read."""
        for key, (value, digest) in self._seen.items():
            if digest is not None and fingerprint(value) != digest:
                raise InputMutationError(
                    f"state {self._owner!r} changed {self._where(key)}, an input-only key; "
                    f"declare it as an output key to modify it"
                )

    def __repr__(self) -> str:
        return f"StateView({self._owner!r}, in={sorted(self._read)}, out={sorted(self._write)})"
