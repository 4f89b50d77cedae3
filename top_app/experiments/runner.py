"""Running the tries: one after another in this process, or in a pool of processes.

Each try is a mission file of its own with its own seed, run by the same ``MissionRun`` as
``top run``; nothing is shared between tries but the process, so the results do not depend
on the number of workers (the tests check it). Results come back in any order and are handed
on ordered by try id after every finished try, so a caller can write them as they come and
an interrupted run keeps what finished.

Ctrl-C: in this process ``MissionRun`` preempts the robot and the run stops after that try.
Pool workers ignore SIGINT, SIGTERM and SIGHUP (otherwise each would print a traceback from
wherever it waits, or die before the main process writes what finished); the main process
cancels the queued tries and kills the workers instead.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import yaml

from top_app.experiments.catalog import EXPERIMENTS, Try, realise
from top_app.experiments.outcome import result_of
from top_app.interrupts import STOPPING

Result = dict[str, Any]
OnResult = Callable[[list[Result]], None]


def categories(experiment: str) -> tuple[str, ...]:
    return EXPERIMENTS[experiment].categories


def run_try(t: Try) -> Result:
    """Write the try's mission to a temporary file and run it; never raises for a failed
    try (a crash is a result with ``error``), only for Ctrl-C."""
    from top_app.mission_run.runner import MissionRun, RunOptions
    from top_app.missions.loader import load_mission

    wall0 = time.perf_counter()
    try:
        t = realise(t)
    except Exception as exc:  # a layout that cannot be drawn is a result too, with its error
        return result_of(t, None, categories(t.experiment), time.perf_counter() - wall0, exc)
    assert t.mission is not None
    with tempfile.TemporaryDirectory(prefix="top-experiment-") as tmp:
        path = Path(tmp) / f"{t.mission['name']}.yaml"
        path.write_text(yaml.safe_dump(t.mission, sort_keys=False), encoding="utf-8")
        try:
            options = RunOptions(seed=t.seed, quiet=True, report=None)
            report = MissionRun(load_mission(path), options, recorder=None).run()
        except Exception as exc:  # one broken try must not end the whole series
            return result_of(t, None, categories(t.experiment), time.perf_counter() - wall0, exc)
    if report.get("error") == "interrupted":
        raise KeyboardInterrupt
    return result_of(t, report, categories(t.experiment), time.perf_counter() - wall0)


def _ignore_stopping_signals() -> None:
    """Pool workers leave Ctrl-C, SIGTERM and SIGHUP to the main process, which ends them."""
    for sig in STOPPING:
        signal.signal(sig, signal.SIG_IGN)


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, file=sys.stderr, unit="try", desc="experiments", disable=not enabled)


BACKENDS = ("local", "ray")


def run_tries(
    tries: Sequence[Try],
    workers: int = 1,
    on_result: OnResult | None = None,
    progress: bool = True,
    runner: Callable[[Try], Result] | None = None,
    backend: str = "local",
    address: str | None = None,
) -> list[Result]:
    """Run ``tries``; the results ordered by try id. ``on_result`` gets all results so far
    (ordered) after each try. On Ctrl-C it raises KeyboardInterrupt after handing on what
    finished. ``runner`` (default :func:`run_try`) must be picklable for ``workers > 1`` and
    for Ray. ``backend``: ``local`` (this process, or a pool of ``workers``) or ``ray``
    (:mod:`top_app.experiments.ray_backend`: a local instance of ``workers`` CPUs, or the
    cluster at ``address``)."""
    runner = runner or run_try
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    done: dict[int, Result] = {}
    bar = _progress(len(tries), progress)

    def finished(result: Result) -> None:
        done[result["id"]] = result
        failed = sum(r["failure"] is not None for r in done.values())  # errors among them
        last = f"{result['key']}: {result['failure'] or 'ok'}"
        bar.set_postfix_str(f"{failed} failed; {last}", refresh=False)
        bar.update()
        if on_result is not None:
            on_result([done[i] for i in sorted(done)])

    try:
        if backend == "ray":
            from top_app.experiments.ray_backend import run_on_ray

            run_on_ray(tries, runner, finished, workers, address, lost=_lost)
        elif workers == 1 or len(tries) <= 1:
            for t in tries:
                finished(runner(t))
        else:
            _run_pool(tries, min(workers, len(tries)), runner, finished)
    finally:
        bar.close()
    return [done[i] for i in sorted(done)]


def _lost(t: Try, exc: BaseException) -> Result:
    """A try whose worker kept dying: a result with the error, as a crashed try's."""
    return result_of(t, None, categories(t.experiment), 0.0, exc)


def _run_pool(tries, workers: int, runner, finished: Callable[[Result], None]) -> None:
    ctx = mp.get_context("spawn")  # a fresh interpreter: no pybullet or torch state forked
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_ignore_stopping_signals
    )
    pending: set[Future] = set()
    try:
        pending = {pool.submit(runner, t) for t in tries}
        while pending:
            ready, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in ready:
                finished(fut.result())
    except BaseException:
        _stop(pool, pending)
        raise
    pool.shutdown(wait=True)


def _stop(pool: ProcessPoolExecutor, pending: set[Future]) -> None:
    """Cancel what has not started and end the workers that run a try now: their tries are
    lost, the finished ones are kept. ProcessPoolExecutor has no public way to end running
    calls before Python 3.14 (``terminate_workers``), hence ``_processes``."""
    for fut in pending:
        fut.cancel()
    for proc in list(getattr(pool, "_processes", {}).values()):
        if proc.is_alive():
            proc.kill()  # they ignore SIGTERM
    pool.shutdown(wait=True, cancel_futures=True)
