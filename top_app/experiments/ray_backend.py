"""Ray as the experiments' engine: each try a Ray task, on a local instance or a cluster.

A try is a whole mission (ten seconds to half an hour of work), four orders of magnitude over
Ray's per-task overhead of about a millisecond, so a task is one try: the finest grain for
the scheduler and for retries. The try travels as data (its mission dict and seed, as the
pool's do) and runs through the same runner, so the results are the local backend's.

A worker that dies mid-try (killed, out of memory, its node lost) is Ray's system failure:
the task is retried up to ``MAX_RETRIES`` times; a try that raises is a result with its
error, as locally, and is not retried. Results are handed on as they arrive. Ctrl-C (a
KeyboardInterrupt here) cancels the queued and running tasks and keeps what finished.

A local instance is started with ``workers`` CPUs and shut down after the run; with an
``address`` (``auto`` or ``HOST:PORT``) the run joins that cluster and leaves it running.
Every node needs TOP installed as the driver has it (``make setup``: the package, its pinned
dependencies and the shipped detector weights under ``models/``).
"""

from __future__ import annotations

import logging
import socket
from collections.abc import Callable, Sequence
from typing import Any

Result = dict[str, Any]
MAX_RETRIES = 3  # a try's task re-run after its worker died, at most this many times
WAIT_S = 0.5  # how often the driver looks up from waiting (Ctrl-C is seen between waits)


#: how long the head node's port may take to answer before the run gives up (Ray itself
#: retries an unreachable address for minutes, printing warnings)
CONNECT_TIMEOUT_S = 10.0


class RayUnavailable(RuntimeError):
    """Ray could not start or reach the cluster: a setup problem, said plainly."""


def check_reachable(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """Raise :class:`RayUnavailable` unless ``HOST:PORT`` accepts a connection within
    ``timeout_s`` (``auto`` and ``ray://`` addresses are left to Ray, which fails fast)."""
    if address == "auto" or "://" in address:
        return
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise RayUnavailable(f"ray: --address {address!r} is not auto or HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise RayUnavailable(
            f"ray: no Ray head answers at {address!r} within {timeout_s:.0f} s ({exc}); "
            "start one there with `ray start --head --port PORT`, or check the address"
        ) from exc


def start_local(workers: int) -> None:
    """A local Ray instance of ``workers`` CPUs whose workers run at the machine's normal
    priority: Ray starts them at nice 15 by default, and beside any other load on the machine
    (a second run, the test suite) they then got far less than their share of the cores: two
    tries of experiment 1 ran 39 % slower than in the local pool beside one busy process."""
    import ray

    ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
             logging_level=logging.WARNING, _system_config={"worker_niceness": 0})  # fmt: skip


def _run_one(runner: Callable[[Any], Result], t: Any) -> Result:
    return runner(t)


def run_on_ray(
    tries: Sequence[Any],
    runner: Callable[[Any], Result],
    finished: Callable[[Result], None],
    workers: int,
    address: str | None = None,
    lost: Callable[[Any, BaseException], Result] | None = None,
) -> None:
    """Run every try as a Ray task and hand each result to ``finished`` as it arrives; a try
    whose worker died more than ``MAX_RETRIES`` times is handed on as ``lost(try, error)``
    (re-raised without ``lost``)."""
    import ray
    from ray.exceptions import RayError

    if address is not None:
        check_reachable(address)
    started_here = not ray.is_initialized()
    if started_here:
        try:
            if address is None:
                start_local(workers)
            else:
                ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            where = "a local instance" if address is None else f"the cluster at {address!r}"
            raise RayUnavailable(f"ray: could not start or reach {where}: {exc}") from exc
    task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES, retry_exceptions=False)(_run_one)
    pending = {task.remote(runner, t): t for t in tries}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=WAIT_S)
            for ref in ready:
                t = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except RayError as exc:
                    if lost is None:
                        raise
                    result = lost(t, exc)
                finished(result)
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started_here:
            ray.shutdown()
