"""Tries per hour: the same experiment tries on the local backend and on Ray, side by side.

Both run the thesis's experiment 1 (eight tries; four with ``quick``) on two workers, one
after the other on this machine: the local backend as a pool of two processes, Ray on a local
instance of two CPUs. A run pays fixed costs once, whatever its size: Ray's start
(``ray.init``, timed apart) and each worker's first import of TOP (torch, pybullet, the
detector). A sweep of thousands of tries does not notice them; a bench of eight does. So the
rate compared is the steady one: the tries finished after each worker's first, over the time
they took (from the moment the first ``WORKERS`` results were in to the last). The target
(issue 22) is on that rate: Ray's within 10 % of the local backend's. The two backends' results
must be the same, field for field, less the wall clock.
"""

from __future__ import annotations

import time
from typing import Any

WORKERS = 2
TARGET_OVERHEAD = 0.10  # Ray's steady rate at most this much below the local backend's


def _timed(tries: list, backend: str) -> tuple[list[dict], float, float]:
    """The results, the run's wall time and its steady rate in tries per hour."""
    from top_app.experiments.runner import run_tries

    arrivals: list[float] = []
    started = time.perf_counter()
    results = run_tries(tries, WORKERS, progress=False, backend=backend,
                        on_result=lambda _: arrivals.append(time.perf_counter()))  # fmt: skip
    wall = time.perf_counter() - started
    steady = len(arrivals) - WORKERS
    span = arrivals[-1] - arrivals[WORKERS - 1]
    return results, wall, 3600 * steady / span if steady > 0 and span > 0 else float("nan")


def measure(quick: bool = False) -> dict[str, Any]:
    import ray

    from top_app.experiments.catalog import build_tries
    from top_app.experiments.ray_backend import start_local
    from top_app.mission_run.compare import first_difference

    tries = (build_tries(["exp1_card"], trials=2))[: 4 if quick else 8]
    local, local_s, local_rate = _timed(tries, "local")
    started = time.perf_counter()
    start_local(WORKERS)
    init_s = time.perf_counter() - started
    try:
        on_ray, ray_s, ray_rate = _timed(tries, "ray")
    finally:
        ray.shutdown()
    differences = [d for a, b in zip(local, on_ray, strict=True) if (d := first_difference(a, b))]
    overhead = local_rate / ray_rate - 1
    return {
        "tries": len(tries),
        "workers": WORKERS,
        "local_s": round(local_s, 2),
        "ray_init_s": round(init_s, 2),
        "ray_s": round(ray_s, 2),
        "local_tries_per_hour": round(local_rate, 1),
        "ray_tries_per_hour": round(ray_rate, 1),
        "local_tries_per_hour_whole_run": round(3600 * len(tries) / local_s, 1),
        "ray_tries_per_hour_whole_run": round(3600 * len(tries) / (ray_s + init_s), 1),
        "ray_overhead": round(overhead, 3),
        "same_results": not differences,
        "first_difference": differences[0] if differences else None,
        "target_overhead": TARGET_OVERHEAD,
        "meets_target": overhead <= TARGET_OVERHEAD and not differences,
    }


def markdown(m: dict[str, Any]) -> list[str]:
    verdict = "meets" if m["meets_target"] else "MISSES"
    same = "yes" if m["same_results"] else f"NO: {m['first_difference']}"
    return [
        f"## Experiments: tries per hour, local backend and Ray (target: {verdict})",
        "",
        "| backend | tries per hour, steady | wall time (s) | tries per hour, whole run |",
        "|---|---:|---:|---:|",
        f"| local, a pool of {m['workers']} processes | {m['local_tries_per_hour']} "
        f"| {m['local_s']} | {m['local_tries_per_hour_whole_run']} |",
        f"| Ray, a local instance of {m['workers']} CPUs | {m['ray_tries_per_hour']} "
        f"| {m['ray_s']} + {m['ray_init_s']} to start | {m['ray_tries_per_hour_whole_run']} |",
        "",
        f"{m['tries']} tries of exp1_card. Steady: the tries after each worker's first, over "
        f"their time. Ray's overhead on the steady rate: {100 * m['ray_overhead']:+.1f} % "
        f"(target <= {100 * m['target_overhead']:.0f} %); the same results: {same}.",
        "",
    ]
