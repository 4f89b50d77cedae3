"""Tries per hour: the same experiment tries on the local backend and on Ray, side by side.

Both run the thesis's experiment 1 (one try per pattern position; two with ``quick``) on two
workers, one after the other on this machine: the local backend as a pool of two processes,
Ray on a local instance of two CPUs. Ray's own start (``ray.init``) is timed apart from the
tries, because a run pays it once, whatever its size: a sweep of thousands of tries does not
notice it, a bench of five does. The target (issue 22) is on the tries: Ray within 10 % of the
local backend. The results of the two must be the same, field for field, less the wall clock.
"""

from __future__ import annotations

import logging
import time
from typing import Any

WORKERS = 2
TARGET_OVERHEAD = 0.10  # Ray's tries at most this much slower than the local backend's


def measure(quick: bool = False) -> dict[str, Any]:
    import ray

    from top_app.experiments.catalog import build_tries
    from top_app.experiments.runner import run_tries
    from top_app.mission_run.compare import first_difference

    tries = build_tries(["exp1_card"], trials=1)[: 2 if quick else 5]
    started = time.perf_counter()
    local = run_tries(tries, WORKERS, progress=False)
    local_s = time.perf_counter() - started
    started = time.perf_counter()
    ray.init(num_cpus=WORKERS, include_dashboard=False, log_to_driver=False,
             logging_level=logging.WARNING)  # fmt: skip
    init_s = time.perf_counter() - started
    try:
        started = time.perf_counter()
        on_ray = run_tries(tries, WORKERS, progress=False, backend="ray")
        ray_s = time.perf_counter() - started
    finally:
        ray.shutdown()
    differences = [d for a, b in zip(local, on_ray, strict=True) if (d := first_difference(a, b))]
    overhead = ray_s / local_s - 1
    return {
        "tries": len(tries),
        "workers": WORKERS,
        "local_s": round(local_s, 2),
        "ray_init_s": round(init_s, 2),
        "ray_s": round(ray_s, 2),
        "local_tries_per_hour": round(3600 * len(tries) / local_s, 1),
        "ray_tries_per_hour": round(3600 * len(tries) / ray_s, 1),
        "ray_tries_per_hour_with_init": round(3600 * len(tries) / (ray_s + init_s), 1),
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
        "| backend | wall time (s) | tries per hour |",
        "|---|---:|---:|",
        f"| local, a pool of {m['workers']} processes | {m['local_s']} "
        f"| {m['local_tries_per_hour']} |",
        f"| Ray, a local instance of {m['workers']} CPUs | {m['ray_s']} "
        f"| {m['ray_tries_per_hour']} |",
        f"| Ray, its start included ({m['ray_init_s']} s) | {m['ray_s'] + m['ray_init_s']:.2f} "
        f"| {m['ray_tries_per_hour_with_init']} |",
        "",
        f"{m['tries']} tries of exp1_card. Ray's overhead on the tries: "
        f"{100 * m['ray_overhead']:+.1f} % (target <= {100 * m['target_overhead']:.0f} %); "
        f"the same results: {same}.",
        "",
    ]
