"""Ctrl-C during a job: the job is asked to stop and waited for, in-process (no terminal)."""

from __future__ import annotations

import os
import signal
import threading

from top_app.menu.jobs import run_job


def test_ctrl_c_stops_the_job_and_waits_for_it():
    stop_asked = threading.Event()
    finished = threading.Event()

    def work() -> str:
        stop_asked.wait(20)
        finished.set()
        return "stopped"

    def ctrl_c_twice() -> None:
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGINT)  # a second Ctrl-C while it stops changes nothing

    before = signal.getsignal(signal.SIGINT)
    started: list[bool] = []
    timer = threading.Timer(0.2, ctrl_c_twice)
    timer.start()
    result = run_job(work, stop_asked.set, lambda: started.append(True))
    timer.join()
    assert started == [True]
    assert signal.getsignal(signal.SIGINT) is before  # Ctrl-C at the prompt quits again
    assert result.interrupted and result.stopped
    assert finished.is_set()  # the job had ended when run_job returned
    assert result.value == "stopped"


def test_a_job_that_ends_by_itself_returns_its_value_or_error():
    assert run_job(lambda: 42, lambda: None).value == 42

    def boom() -> None:
        raise RuntimeError("worker bug")

    result = run_job(boom, lambda: None)
    assert isinstance(result.error, RuntimeError) and not result.interrupted
